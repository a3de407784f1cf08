# Shared fixtures: the CLI (to make inputs and to compare against) and a small rigged avatar.
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli_path():
    p = os.environ.get("SPLATRIG_CLI") or str(ROOT / "build" / "bin" / "splatrig")
    if not os.path.exists(p):
        pytest.skip(f"the splatrig CLI is not built ({p}); set SPLATRIG_CLI")
    return p


def run_cli(*args):
    r = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, f"splatrig {' '.join(map(str, args))}: {r.stderr}"
    return r


@pytest.fixture(scope="session")
def human(tmp_path_factory):
    """A 6000-Gaussian synthetic humanoid (SH degree 2), its exact skeleton and a rig of it."""
    d = tmp_path_factory.mktemp("human")
    run_cli("synth", "-o", d / "avatar.ply", "--gaussians", 6000, "--sh-degree", 2,
            "--skeleton", d / "skeleton.json")
    run_cli("bind", d / "avatar.ply", d / "skeleton.json", "-o", d / "rig", "--no-align",
            "--seg-size", 64)
    return d


def models_present():
    home = pathlib.Path(os.environ.get("SPLATRIG_MODEL_DIR", "")) if os.environ.get(
        "SPLATRIG_MODEL_DIR") else pathlib.Path.home() / ".cache" / "splatrig" / "models"
    return (home / "pose_detection.tflite").exists()
