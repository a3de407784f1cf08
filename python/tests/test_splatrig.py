# The Python module against the library's own behaviour: arrays without copies, files in every
# format, errors as exceptions with the CLI's messages, transforms, rendering, BlazePose, and
# posing byte-identical to `splatrig pose`.
import threading
import time

import numpy as np
import pytest

import splatrig
from conftest import ROOT, models_present, run_cli


def small_cloud(n=500, degree=1, seed=0):
    rng = np.random.default_rng(seed)
    k = {0: 0, 1: 3, 2: 8, 3: 15}[degree]
    q = rng.normal(size=(n, 4)).astype(np.float32)
    return splatrig.Cloud.from_arrays(
        pos=rng.normal(size=(n, 3)).astype(np.float32),
        log_scale=rng.uniform(-5, -2, size=(n, 3)).astype(np.float32),
        quat_wxyz=q / np.linalg.norm(q, axis=1, keepdims=True),
        opacity_logit=rng.normal(size=n).astype(np.float32),
        sh_dc=rng.normal(size=(n, 3)).astype(np.float32),
        sh_rest=rng.normal(size=(n, k, 3)).astype(np.float32) * 0.1 if k else None)


def test_arrays_are_views_of_the_cloud(tmp_path):
    c = small_cloud()
    assert len(c) == 500 and c.sh_degree == 1
    assert c.pos.shape == (500, 3) and c.pos.dtype == np.float32
    assert c.sh_rest.shape == (500, 3, 3) and c.quat_wxyz.shape == (500, 4)
    assert np.shares_memory(c.pos, c.pos)  # the same memory on every access
    a = c.pos
    a[0] = (1.5, -2.0, 3.25)  # writes go to the cloud
    assert tuple(c.pos[0]) == (1.5, -2.0, 3.25)
    splatrig.write(c, tmp_path / "c.ply")
    assert tuple(splatrig.read(tmp_path / "c.ply").pos[0]) == (1.5, -2.0, 3.25)
    del c  # the view keeps the cloud alive
    assert a[0, 2] == 3.25


@pytest.mark.parametrize("ext", ["ply", "splat", "spz", "sog", "glb", "compressed.ply"])
def test_every_format_round_trips(tmp_path, ext):
    c = small_cloud(300, 3 if ext in ("ply", "spz", "glb", "sog") else 0, seed=1)
    path = tmp_path / f"c.{ext}"
    splatrig.write(c, str(path))
    back = splatrig.read(str(path))
    assert len(back) == 300
    if ext in ("ply", "glb"):  # lossless
        order = slice(None)
        np.testing.assert_array_equal(back.pos, c.pos[order])
        np.testing.assert_allclose(back.sh_rest, c.sh_rest, atol=1e-6)
    elif ext != "sog":  # quantised, same order
        np.testing.assert_allclose(back.pos, c.pos, atol=0.02)


def test_python_writes_what_the_cli_reads(tmp_path):
    c = small_cloud(200, 2)
    splatrig.write(c, tmp_path / "p.ply")
    out = run_cli("info", tmp_path / "p.ply").stdout
    assert "200" in out


def test_errors_are_exceptions_with_the_cli_messages(tmp_path):
    with pytest.raises(splatrig.UnreadableError, match="missing.ply: cannot open"):
        splatrig.read(str(tmp_path / "missing.ply"))
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\n"
                    b"end_header\n\x00\x00")
    with pytest.raises(splatrig.FormatError) as e:
        splatrig.read(str(bad))
    assert "bad.ply" in str(e.value)
    assert issubclass(splatrig.FormatError, splatrig.Error)
    assert issubclass(splatrig.UsageError, ValueError)
    with pytest.raises(splatrig.UsageError, match="scale"):
        splatrig.transform(small_cloud(), scale=-1)
    with pytest.raises(splatrig.UsageError):
        splatrig.Cloud.from_arrays(np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((2, 4)),
                                   np.zeros(3), np.zeros((3, 3)))
    with pytest.raises(splatrig.WriteError):
        splatrig.write(small_cloud(), str(tmp_path / "no" / "such" / "dir.ply"))
    assert not (tmp_path / "no").exists()


def test_transform_moves_positions_and_turns_orientations():
    c = small_cloud(100, 1)
    before = c.pos.copy()
    r = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], dtype=float)  # 90 degrees about +y
    splatrig.transform(c, scale=2.0, rotation=r, translation=[0.0, 1.0, 0.0])
    np.testing.assert_allclose(c.pos, 2.0 * before @ r.T + [0, 1, 0], atol=1e-5)
    np.testing.assert_allclose(np.linalg.norm(c.quat_wxyz, axis=1), 1, atol=1e-5)


def test_render_gives_an_image(human):
    c = splatrig.read(str(human / "avatar.ply"))
    im = splatrig.render(c, width=96, height=128)
    assert im.shape == (128, 96, 3) and im.dtype == np.uint8
    lit = (im.max(axis=2) > 0).mean()
    assert 0.05 < lit < 0.9, lit
    splatrig.write_image(im, str(human / "front.png"))
    np.testing.assert_array_equal(splatrig.read_image(str(human / "front.png")), im)
    # Deterministic whatever the thread count.
    np.testing.assert_array_equal(splatrig.render(c, width=96, height=128, threads=1), im)


def commands():
    return ["right_hip:x:-75", {"joint": 26, "axis": "x", "angle": 45},
            {"joint": "left_shoulder", "axis": [0, 1, 0.2], "angle": 30}]


@pytest.mark.parametrize("skinning", ["hard", "dqs"])
def test_pose_is_byte_identical_to_the_cli(human, tmp_path, skinning):
    r = splatrig.read_rig(str(human / "rig"))
    assert r.bone_count > 0 and r.joints.shape == (41, 3) and r.has_weights
    posed = r.pose(commands(), skinning=skinning)
    splatrig.write(posed, str(tmp_path / "py.ply"))
    run_cli("pose", human / "rig", "--rotate", "right_hip:x:-75", "--rotate", "26:x:45",
            "--rotate", "left_shoulder:0,1,0.2:30", "--skinning", skinning, "-o", tmp_path / "cli.ply")
    assert (tmp_path / "py.ply").read_bytes() == (tmp_path / "cli.ply").read_bytes()
    # The rest avatar is untouched and the rig's avatar is a view, not a copy.
    assert not np.array_equal(posed.pos, r.avatar.pos)
    assert np.shares_memory(r.avatar.pos, r.avatar.pos)


def test_bad_commands_raise(human):
    r = splatrig.read_rig(str(human / "rig"))
    with pytest.raises(splatrig.UsageError, match="joint"):
        r.pose(["no_such_joint:x:10"])
    with pytest.raises(splatrig.UsageError):
        r.pose(["24:x:-75"], skinning="wobbly")


def test_long_calls_release_the_gil(human):
    r = splatrig.read_rig(str(human / "rig"))
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    time.sleep(0.01)
    start = len(ticks)
    c = splatrig.read(str(human / "avatar.ply"))
    for _ in range(20):
        splatrig.render(c, width=256, height=256, threads=1)
    stop.set()
    t.join()
    assert len(ticks) - start > 5  # the other thread ran while rendering


@pytest.mark.skipif(not models_present(), reason="BlazePose models missing (scripts/fetch_models.sh)")
def test_detect_and_auto_rig(human, tmp_path):
    c = splatrig.read(str(human / "avatar.ply"))
    found = splatrig.detect(splatrig.render(c, width=256, height=384))
    assert found is not None
    lm = found["landmarks"]
    assert lm.shape == (33, 5)
    assert lm[0, 1] < lm[23, 1] < lm[27, 1]  # nose above hip above ankle (image y down)
    assert splatrig.detect(np.zeros((128, 128, 3), np.uint8)) is None
    r = splatrig.auto_rig(c, name="avatar.ply")
    assert r.has_weights and len(r.avatar) == len(c)
    assert abs(r.joints[33, 1] - 0.9) < 0.2  # pelvis about 0.9 m up in the rig frame
    r.write(str(tmp_path / "rig"))
    assert (tmp_path / "rig" / "rig.json").exists()
    posed = r.pose(["right_hip:x:-75"])
    assert len(posed) == len(c)


def same_files(a, b):
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    for n in names:
        if (a / n).is_file():
            assert (a / n).read_bytes() == (b / n).read_bytes(), n
    return names


def test_bind_writes_the_rig_the_cli_writes(human, tmp_path):
    c = splatrig.read(str(human / "avatar.ply"))
    r = splatrig.bind(c, human / "skeleton.json", align=False, threads=2)
    assert r.has_weights and r.bone_count == 30 and len(r.avatar) == 6000
    r.write(tmp_path / "rig")
    for name in ("rig.json", "skeleton.json", "binding.bin", "weights.bin", "avatar.ply"):
        assert (tmp_path / "rig" / name).read_bytes() == (human / "rig" / name).read_bytes(), name
    with pytest.raises(splatrig.UsageError, match="bone set"):
        splatrig.bind(c, human / "skeleton.json", bones="wings")
    with pytest.raises(splatrig.UnreadableError, match="none.json"):
        splatrig.bind(c, tmp_path / "none.json")


KEY_FRAMES = ('{"format": "splatrig.motion/1", "fps": 4, "frames": [{"commands": []}, '
              '{"commands": [{"joint": 11, "axis": "z", "angle": 80}, '
              '{"joint": "left_elbow", "axis": "y", "angle": 40}]}, '
              '{"commands": [{"joint": 24, "axis": "x", "angle": -60}]}]}')


def test_animate_renders_the_frames_the_cli_renders(human, tmp_path):
    (tmp_path / "m.json").write_text(KEY_FRAMES)
    r = splatrig.read_rig(str(human / "rig"))
    out = splatrig.animate(r, tmp_path / "m.json", output=str(tmp_path / "py") + "/", steps=2,
                           width=48, height=64, threads=2)
    assert out == {"frames": 5, "fps": 8.0}
    run_cli("animate", human / "rig", tmp_path / "m.json", "-o", str(tmp_path / "cli") + "/",
            "--steps", 2, "--width", 48, "--height", 64)
    names = same_files(tmp_path / "py", tmp_path / "cli")
    assert len([n for n in names if n.endswith(".png")]) == 5
    # Without an output, the same frames as one array.
    video = splatrig.animate(r, splatrig.read_motion(tmp_path / "m.json"), steps=2, width=48,
                             height=64, skinning="dqs")
    assert video.shape == (5, 64, 48, 3) and video.dtype == np.uint8
    np.testing.assert_array_equal(video[3],
                                  splatrig.read_image(str(tmp_path / "cli" / "frame_00003.png")))
    assert not np.array_equal(video[0], video[2])  # the arm moved
    with pytest.raises(splatrig.UsageError, match="interpolation"):
        splatrig.animate(r, tmp_path / "m.json", interp="cubic")


def test_transfer_follows_a_gltf_clip_as_the_cli_does(human, tmp_path):
    (tmp_path / "walk.json").write_text(KEY_FRAMES)
    run_cli("export", human / "rig", "-o", tmp_path / "clip.glb", "--motion", tmp_path / "walk.json")
    r = splatrig.read_rig(str(human / "rig"))
    t = splatrig.transfer(r, tmp_path / "clip.glb", fps=8)
    m = t["motion"]
    assert isinstance(m, splatrig.Motion) and len(m) > 2 and m.fps == 8
    assert t["limb_error"]["bones"] > 0 and t["limb_error"]["mean_deg"] < 3
    run_cli("transfer", tmp_path / "clip.glb", "--rig", human / "rig", "-o", tmp_path / "cli.json",
            "--fps", 8)
    assert m.to_json() == (tmp_path / "cli.json").read_text()
    m.write(tmp_path / "py.json")
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert splatrig.animate(r, m, width=16, height=16).shape[0] == len(m)
    with pytest.raises(splatrig.UsageError, match="glTF"):
        splatrig.transfer(r, tmp_path / "clip.bvh", animation="walk")


def test_evaluate_rig_reports_what_the_cli_reports(human):
    import json
    r = splatrig.read_rig(str(human / "rig"))
    e = splatrig.evaluate_rig(r, human / "skeleton.json")
    cli = json.loads(run_cli("eval", human / "rig", "--gt", human / "skeleton.json",
                             "--json").stdout)
    e.pop("rig", None), cli.pop("rig", None)
    assert e == cli
    assert e["format"] == "splatrig.eval/1"
    with pytest.raises(splatrig.UnreadableError, match="gt.json"):
        splatrig.evaluate_skinning(human / "rig")


SHARED_CESIUMMAN = ROOT.parent / "shared" / "data" / "avatars" / "cesiumman"


def test_evaluate_skinning_on_a_shared_avatar():
    import json
    if not (SHARED_CESIUMMAN / "weights.bin").exists():
        pytest.skip(f"../shared test material is absent ({SHARED_CESIUMMAN})")
    e = splatrig.evaluate_skinning(SHARED_CESIUMMAN, threads=2)
    cli = json.loads(run_cli("eval", "--skinning", SHARED_CESIUMMAN, "--json").stdout)
    assert e == cli
    assert e["avatars"][0]["gaussians"] == 100000
