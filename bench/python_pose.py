#!/usr/bin/env python3
"""Rig.pose from Python against rig::pose_avatar from C++ on the same 1M-Gaussian SH3 rig, same
commands (issue 19's bound: Python <= 1.1x C++). Makes the rig with the CLI (synth + bind +
smooth weights) in OUT_DIR, then alternates C++ (splatrig_bench --benchmark_filter=RigDirPose)
and Python timings (each warm, 2 s of calls), median of three rounds.
usage: PYTHONPATH=build/python /usr/bin/python3 bench/python_pose.py [OUT_DIR] [BUILD_DIR] [N]"""
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/splatrig_python_pose")
build = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else "build")
n = int(sys.argv[3]) if len(sys.argv) > 3 else 1_000_000
sys.path.insert(0, str(build / "python"))
import splatrig  # noqa: E402

cli, bench = build / "bin" / "splatrig", build / "bin" / "splatrig_bench"
out.mkdir(parents=True, exist_ok=True)
rig = out / f"rig_{n}"
if not (rig / "rig.json").exists():
    subprocess.run([cli, "synth", "-o", out / "avatar.ply", "--gaussians", str(n), "--sh-degree", "3",
                    "--skeleton", out / "skeleton.json"], check=True, capture_output=True)
    subprocess.run([cli, "bind", out / "avatar.ply", out / "skeleton.json", "-o", rig, "--no-align",
                    ], check=True, capture_output=True)
r = splatrig.read_rig(str(rig))
commands = ["right_hip:x:-75", "26:x:45", "left_shoulder:0,1,0.2:30"]
env = dict(os.environ, SPLATRIG_BENCH_RIG=str(rig))
# Both sides warm and timed over 2 s of back-to-back calls (means), three alternating rounds
# (medians of the rounds): a fresh process's first calls pay its page faults and the pool's start.
for mode, arg in (("hard", 0), ("dqs", 2)):
    cpp, py = [], []
    for _ in range(3):
        res = subprocess.run([bench, f"--benchmark_filter=BM_RigDirPose/{arg}/", "--benchmark_min_time=2",
                              "--benchmark_format=json"], env=env, capture_output=True, text=True, check=True)
        cpp += [b["real_time"] for b in json.loads(res.stdout)["benchmarks"]]
        times, start = [], time.perf_counter()
        while time.perf_counter() - start < 2:
            t = time.perf_counter()
            posed = r.pose(commands, skinning=mode)
            times.append((time.perf_counter() - t) * 1e3)
            del posed
        py.append(statistics.mean(times))
    c, p = statistics.median(cpp), statistics.median(py)
    print(f"{mode}: {len(r.avatar)} Gaussians, C++ {c:.1f} ms, Python {p:.1f} ms, ratio {p / c:.3f} "
          f"(rounds: C++ {', '.join(f'{x:.1f}' for x in cpp)}; Python {', '.join(f'{x:.1f}' for x in py)})")
