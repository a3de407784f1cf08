#!/usr/bin/python3
"""What the true-weights floor of `eval --skinning` is made of, on one shared GT avatar.

The floor poses the avatar's own (true) weights on our rig: whatever error is left comes from
motion our rig cannot express. Two kinds are told apart here by rewriting the GT poses'
skinning matrices (posed_<k>.json) into variant folders and evaluating each:

  as_is        the GT poses unchanged (the floor `eval --skinning` reports);
  rotation     every model joint turns about its rest position only: the source animation's
               own joint translations (bones that stretch or slide, CesiumMan's walk has
               0.05-0.34 cm of them) are removed, its rotations kept;
  no_toes      as_is, but joints named like a toe (toe, or CesiumMan's leg_joint_*_5) follow
               their parent's rotation (our rig has no toe joint);
  rotation_no_toes  both.

A floor of 0 in rotation_no_toes shows the rest of the rig reproduces the source exactly; what
as_is adds over no_toes is the source's translations, which no rotation-only rig can follow.

usage: bench/floor_sources.py [AVATAR_DIR] [SPLATRIG_BINARY]
  (defaults: ../shared/data/avatars/cesiumman, build/bin/splatrig; needs python3-numpy)
"""
import glob
import json
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
avatar = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    root, "..", "shared", "data", "avatars", "cesiumman")
binary = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "build", "bin", "splatrig")
if not os.path.isfile(os.path.join(avatar, "gt.json")):
    sys.exit(f"floor_sources.py: {avatar}: no gt.json (a shared GT avatar folder)")
if not os.access(binary, os.X_OK):
    sys.exit(f"floor_sources.py: {binary}: not built (./run build)")

bones = json.load(open(os.path.join(avatar, "gt.json")))["bones"]
toe = [bool(re.search(r"toe|leg_joint_[LR]_5$", b["name"], re.IGNORECASE)) for b in bones]


def rewrite(skinning, rotation_only, freeze_toes):
    """New skinning matrices; bones are listed parents first (gt.json)."""
    s = [np.array(m, dtype=float) for m in skinning]
    out = [None] * len(s)
    for m, b in enumerate(bones):
        rest = np.array(b["rest_position"], dtype=float)
        parent = b["parent"]
        rot = s[m][:3, :3].copy()
        origin = s[m][:3, :3] @ rest + s[m][:3, 3]  # where the joint itself goes
        if parent >= 0:
            p = out[parent]
            if freeze_toes and toe[m]:
                rot = p[:3, :3].copy()
            if rotation_only:
                origin = p[:3, :3] @ rest + p[:3, 3]
        x = np.eye(4)
        x[:3, :3] = rot
        x[:3, 3] = origin - rot @ rest
        out[m] = x
    return [x.tolist() for x in out]


variants = {"as_is": (False, False), "rotation": (True, False), "no_toes": (False, True),
            "rotation_no_toes": (True, True)}
with tempfile.TemporaryDirectory(prefix="splatrig_floor_") as tmp:
    folders = []
    for name, (rotation_only, freeze_toes) in variants.items():
        folder = os.path.join(tmp, name)
        os.makedirs(folder)
        for f in os.listdir(avatar):
            if not f.startswith("posed_"):
                os.symlink(os.path.abspath(os.path.join(avatar, f)), os.path.join(folder, f))
        for f in sorted(glob.glob(os.path.join(avatar, "posed_*.json"))):
            pose = json.load(open(f))
            pose["skinning_matrices_4x4"] = rewrite(pose["skinning_matrices_4x4"],
                                                    rotation_only, freeze_toes)
            json.dump(pose, open(os.path.join(folder, os.path.basename(f)), "w"))
        folders.append(folder)
    run = subprocess.run([binary, "eval", "--json", "--skinning", *folders],
                         capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"floor_sources.py: eval failed: {run.stderr.strip()}")
    report = json.loads(run.stdout)

print(f"{os.path.basename(os.path.normpath(avatar))}: true-weights floor (LBS on our rig)")
print(f"{'variant':<18} {'pose':<16} {'mean cm':>8} {'open %':>7}")
for name, ev in zip(variants, report["avatars"]):
    for p in ev["poses"]:
        t = p["true_weights_lbs"]
        print(f"{name:<18} {p['name']:<16} {t['mean_cm']:8.3f} {t['gap_percent']:7.2f}")
