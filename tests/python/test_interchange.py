"""DexGraspNet's grasps into a grasps file (geomatch.import_dexgraspnet) on a small .npy the test
writes: the palm where DexGraspNet's base says, its joints under the URDF's names, scaled objects
as scaled mesh copies, q kept through the joint-name export and import, and one-line errors."""
import json
import os
import subprocess

import numpy as np
import pytest

import geomatch

CLI = os.environ.get("GEOMATCH_CLI", "geomatch")
DATA = os.environ.get("GEOMATCH_DATA")
needs_data = pytest.mark.skipif(not DATA, reason="GEOMATCH_DATA is not set (the data set's shadowhand)")

FINGERS = {"FF": 4, "MF": 4, "RF": 4, "LF": 5, "TH": 5}


def euler_sxyz(rx, ry, rz):
    """transforms3d's euler2mat(rx, ry, rz, 'sxyz'): Rz @ Ry @ Rx."""
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    rot_x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    rot_y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rot_z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rot_z @ rot_y @ rot_x


def qpos(seed):
    rng = np.random.default_rng(seed)
    q = {"WRJTx": 0.02, "WRJTy": -0.01, "WRJTz": 0.12, "WRJRx": 0.4, "WRJRy": -0.3, "WRJRz": 1.2}
    for finger, n in FINGERS.items():
        for j in range(n):
            q[f"robot0:{finger}J{j}"] = float(rng.uniform(0.05, 0.3))
    return q


def write_npy(path, entries):
    np.save(path, np.array(entries, dtype=object), allow_pickle=True)


def run(*args, cwd):
    return subprocess.run([CLI, *args], cwd=cwd, capture_output=True, text=True)


@needs_data
def test_dexgraspnet_grasps_become_a_grasps_file_that_keeps_q_through_the_joint_names(tmp_path):
    entries = [{"qpos": qpos(0), "scale": 1.0}, {"qpos": qpos(1), "scale": 0.08}, {"qpos": qpos(2), "scale": 0.08}]
    write_npy(tmp_path / "box.npy", entries)
    out = tmp_path / "grasps.json"
    result = geomatch.import_dexgraspnet(str(tmp_path / "box.npy"), "box", str(out))
    assert result["grasps"] == 3
    assert len(result["meshes"]) == 1, "one scaled copy for the two grasps of scale 0.08"
    grasps = json.loads(out.read_text())["grasps"]
    assert grasps[0]["object"] == "box" and grasps[0]["hand"] == "shadowhand"
    assert grasps[1]["object"] == grasps[2]["object"] == result["meshes"][0]
    box, scaled = geomatch.Object("box"), geomatch.Object(result["meshes"][0])
    np.testing.assert_allclose(scaled.vertices, 0.08 * box.vertices, atol=1e-6)

    hand = geomatch.Hand("shadowhand")
    names = hand.joint_names
    for entry, grasp in zip(entries, grasps):
        q = np.array(grasp["q"])
        palm = hand.fk(q)[hand.link_names.index("palm")]
        d = entry["qpos"]
        np.testing.assert_allclose(palm[:3, 3], [d["WRJTx"], d["WRJTy"], d["WRJTz"]], atol=1e-12)
        np.testing.assert_allclose(palm[:3, :3], euler_sxyz(d["WRJRx"], d["WRJRy"], d["WRJRz"]), atol=1e-12)
        joints = dict(zip(names, q[9:]))
        assert joints["WRJ2"] == 0 and joints["WRJ1"] == 0
        assert joints["FFJ4"] == pytest.approx(-d["robot0:FFJ3"])  # axis flipped
        assert joints["FFJ1"] == pytest.approx(d["robot0:FFJ0"])
        assert joints["LFJ5"] == pytest.approx(d["robot0:LFJ4"])
        assert joints["THJ1"] == pytest.approx(-d["robot0:THJ0"])  # axis flipped

    # Out by joint name and back in: the same q.
    exported = run("grasps", "export", "--joints", "--grasps", str(out), "-o", "joints.json", cwd=tmp_path)
    assert exported.returncode == 0, exported.stderr
    imported = run("grasps", "import", "--joints", "joints.json", "-o", "back.json", cwd=tmp_path)
    assert imported.returncode == 0, imported.stderr
    back = json.loads((tmp_path / "back.json").read_text())["grasps"]
    for a, b in zip(grasps, back):
        assert np.abs(np.array(a["q"]) - np.array(b["q"])).max() < 1e-9
        assert a["object"] == b["object"]


@needs_data
def test_a_bad_grasp_is_a_one_line_error_naming_the_file_and_the_grasp_and_writes_nothing(tmp_path):
    missing = qpos(1)
    del missing["robot0:THJ0"]
    write_npy(tmp_path / "bad.npy", [{"qpos": qpos(0), "scale": 0.1}, {"qpos": missing, "scale": 0.1}])
    with pytest.raises(geomatch.Error) as e:
        geomatch.import_dexgraspnet(str(tmp_path / "bad.npy"), "box", str(tmp_path / "g.json"))
    assert "bad.npy: grasp 1: qpos has no 'robot0:THJ0'" in str(e.value)
    assert "\n" not in str(e.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.npy"], "a scaled mesh or grasps file was written"

    write_npy(tmp_path / "scale.npy", [{"qpos": qpos(0), "scale": -1.0}])
    with pytest.raises(geomatch.Error, match="grasp 0: 'scale' must be a finite number above 0"):
        geomatch.import_dexgraspnet(str(tmp_path / "scale.npy"), "box", str(tmp_path / "g.json"))


def test_only_the_shadow_hand_and_only_numpy_files(tmp_path):
    (tmp_path / "text.npy").write_text("not numpy")
    with pytest.raises(geomatch.Error, match="hand must be the data set's 'shadowhand', not 'allegro'"):
        geomatch.import_dexgraspnet(str(tmp_path / "text.npy"), "box", str(tmp_path / "g.json"), hand="allegro")
    if DATA:
        with pytest.raises(geomatch.Error, match="text.npy: is not a NumPy file of grasps"):
            geomatch.import_dexgraspnet(str(tmp_path / "text.npy"), "box", str(tmp_path / "g.json"))
