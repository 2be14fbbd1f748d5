"""The geomatch Python module against the C++ command line: the same shake-test verdicts, FK and
IK, a rendered picture that is not blank, and one-line exceptions for bad input."""
import json
import os
import subprocess

import numpy as np
import pytest

import geomatch

CLI = os.environ.get("GEOMATCH_CLI", "geomatch")


def cli(*args, cwd):
    subprocess.run([CLI, *args], cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def grasps(tmp_path_factory):
    """Two approach-and-close grasps of gripper2 on the bundled box, and the CLI's shake test of them."""
    d = tmp_path_factory.mktemp("grasps")
    cli("baseline", "--method", "approach", "--hand", "gripper2", "--object", "box", "--count", "2", "--seed", "4",
        "-o", "g.json", cwd=d)
    cli("eval", "--grasps", "g.json", "-j", "1", "-o", "report.json", cwd=d)
    qs = np.array([g["q"] for g in json.loads((d / "g.json").read_text())["grasps"]])
    report = json.loads((d / "report.json").read_text())
    return d, qs, report["grasps"]


def test_shake_test_matches_geomatch_eval(grasps):
    _, qs, outcomes = grasps
    hand, box = geomatch.Hand("gripper2"), geomatch.Object("box")
    assert any("quality" in o for o in outcomes)
    for q, outcome in zip(qs, outcomes):
        r = geomatch.shake_test(hand, box, q)
        assert r["success"] == outcome["success"]
        assert r["failure"] == outcome["failure"]
        np.testing.assert_array_equal(r["displacement"], np.array(outcome["displacement_m"], dtype=float))
        assert r["initial_penetration"] == outcome["initial_penetration_m"]
        if "quality" in outcome:  # the same epsilon and volume as the report's
            assert r["epsilon"] == pytest.approx(outcome["quality"]["epsilon"], rel=1e-9, abs=1e-12)
            assert r["volume"] == pytest.approx(outcome["quality"]["volume"], rel=1e-9, abs=1e-15)


def test_gravity_protocol_matches_geomatch_eval(grasps, tmp_path):
    folder, qs, _ = grasps
    cli("eval", "--grasps", str(folder / "g.json"), "--protocol", "gravity", "-j", "1", "-o", "g.json", cwd=tmp_path)
    report = json.loads((tmp_path / "g.json").read_text())
    assert report["shake_test_protocol"] == "gravity"
    hand, box = geomatch.Hand("gripper2"), geomatch.Object("box")
    for q, outcome in zip(qs, report["grasps"]):
        r = geomatch.shake_test(hand, box, q, protocol="gravity")
        assert r["success"] == outcome["success"]
        assert len(r["trial_contacts"]) == 6
        if r["success"]:
            assert all(c > 0 for c in r["trial_contacts"])


def test_batch_equals_one_at_a_time_whatever_the_workers(grasps):
    _, qs, _ = grasps
    hand, box = geomatch.Hand("gripper2"), geomatch.Object("box")
    many = np.vstack([qs, qs[:1]])
    batch = geomatch.shake_test_batch(hand, box, many, jobs=2)
    assert len(batch) == len(many)
    for q, b in zip(many, batch):
        one = geomatch.shake_test(hand, box, q)
        assert b["success"] == one["success"]
        np.testing.assert_array_equal(b["displacement"], one["displacement"])
        np.testing.assert_array_equal(b["refined_q"], one["refined_q"])


def test_fk_and_keypoints_match_the_command_line(tmp_path):
    cli("contacts", "--hand", "gripper3", "--object", "sphere", "--direction", "1", "0", "0", "-o", "c.json", cwd=tmp_path)
    cli("ik", "--hand", "gripper3", "--object", "sphere", "--contacts", "c.json", "-o", "q.json", cwd=tmp_path)
    solved = json.loads((tmp_path / "q.json").read_text())
    hand = geomatch.Hand("gripper3")
    q = np.array(solved["q"])
    np.testing.assert_allclose(hand.keypoint_positions(q), np.array(solved["ik"]["keypoints"]), atol=1e-12)
    T = hand.fk(q)
    assert T.shape == (len(hand.link_names), 4, 4)
    np.testing.assert_allclose(T[0][:3, 3], q[:3], atol=1e-12)  # the root sits at the pose's translation
    np.testing.assert_allclose(T[:, 3, :], np.tile([0, 0, 0, 1], (len(T), 1)))
    np.testing.assert_allclose(T[:, :3, :3] @ T[:, :3, :3].transpose(0, 2, 1), np.tile(np.eye(3), (len(T), 1, 1)),
                               atol=1e-12)
    lower, upper = hand.limits
    assert hand.dof == len(hand.joint_names) == len(lower) == len(upper)
    points, normals = hand.surface_points(q, n=300)
    assert points.shape == normals.shape == (300, 3)


def test_ik_matches_geomatch_ik(tmp_path):
    cli("contacts", "--hand", "gripper3", "--object", "sphere", "--direction", "0", "0", "1", "-o", "c.json", cwd=tmp_path)
    cli("ik", "--hand", "gripper3", "--object", "sphere", "--contacts", "c.json", "--penetration", "-o", "q.json", cwd=tmp_path)
    contacts = json.loads((tmp_path / "c.json").read_text())
    want = json.loads((tmp_path / "q.json").read_text())
    r = geomatch.ik(geomatch.Hand("gripper3"), geomatch.Object("sphere"), np.array(contacts["contacts"]),
                    normals=np.array(contacts["normals"]), weights=np.array(contacts["weights"]), penetration=True)
    np.testing.assert_allclose(r["q"], want["q"], atol=1e-9)
    assert r["max_error"] == pytest.approx(want["ik"]["max_error_m"], abs=1e-9)


def test_ik_from_a_given_start_is_one_solve_that_keeps_a_pose_already_there():
    hand = geomatch.Hand("gripper3")
    q = hand.rest_pose()
    q[:3] = [0.01, -0.02, 0.03]
    targets = hand.keypoint_positions(q)
    r = geomatch.ik(hand, None, targets, penetration=False, start=q)
    assert r["starts"] == 1 and r["max_error"] < 1e-6
    np.testing.assert_allclose(r["q"], q, atol=1e-6)
    with pytest.raises(geomatch.Error, match="start has shape"):
        geomatch.ik(hand, None, targets, penetration=False, start=np.zeros(3))


def test_render_has_the_size_asked_for_and_is_not_blank():
    hand = geomatch.Hand("gripper2")
    image = geomatch.render(hand, geomatch.Object("box"), hand.rest_pose(), view="front", size=(200, 120))
    assert image.shape == (120, 200, 3) and image.dtype == np.uint8
    assert image.reshape(-1, 3).std(axis=0).max() > 10  # more than a flat background
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50


def test_object_samples_and_data_set_reader(tmp_path):
    points, normals = geomatch.Object("sphere").sample(500, seed=3)
    assert points.shape == (500, 3)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-9)
    np.testing.assert_array_equal(points, geomatch.Object("sphere").sample(500, seed=3)[0])
    cli("synth", "--hand", "gripper2", "--objects", "box", "--per-object", "2", "-j", "1", "-o", "ds", cwd=tmp_path)
    ds = geomatch.Dataset(str(tmp_path / "ds"))
    assert ds.hands == ["gripper2"] and ds.objects == ["box"]
    arrays = ds.arrays("gripper2")
    records = ds.records(hand="gripper2")
    assert arrays["q"].shape == (len(records), geomatch.Hand("gripper2").pose_size)
    np.testing.assert_array_equal(arrays["q"][0], records[0]["q"])
    assert all(r["kept"] for r in records)


def test_predict_matches_geomatch_predict(tmp_path):
    cli("demo", "--quick", "-j", "1", "-o", "d", cwd=tmp_path)  # a small model in a few seconds
    model = str(tmp_path / "d" / "model" / "best.pt")
    cli("predict", "--model", model, "--hand", "gripper2", "--object", "box", "--topk", "0,3", "-o", "p.json", cwd=tmp_path)
    want = json.loads((tmp_path / "p.json").read_text())["grasps"]
    got = geomatch.predict(model, "gripper2", "box", ranks=[0, 3])
    assert [g["rank"] for g in got] == [w["rank"] for w in want] == [0, 3]
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g["q"], np.array(w["q"]))
        np.testing.assert_array_equal(g["contacts"], np.array(w["contacts"]))
    with pytest.raises(geomatch.Error) as e:
        geomatch.predict(str(tmp_path / "none.pt"), "gripper2", "box")
    assert "none.pt" in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize("call, message", [
    (lambda h, o: geomatch.Hand("no_such_hand"), "unknown hand 'no_such_hand'"),
    (lambda h, o: geomatch.Object("no_such_object"), "no_such_object"),
    (lambda h, o: geomatch.shake_test(h, o, np.zeros(5)), "needs (11,)"),
    (lambda h, o: geomatch.shake_test(h, o, np.full(11, np.nan)), "non-finite"),
    (lambda h, o: geomatch.shake_test(h, o, np.array(["a"] * 11)), "numeric array"),
    (lambda h, o: geomatch.shake_test(h, o, h.rest_pose(), protocol="nope"), "unknown protocol"),
    (lambda h, o: geomatch.shake_test_batch(h, o, np.zeros((2, 4))), "needs (B, 11)"),
    (lambda h, o: geomatch.ik(h, o, np.zeros((5, 3))), "needs (6, 3)"),
    (lambda h, o: geomatch.ik(h, None, np.zeros((6, 3))), "needs an object"),
    (lambda h, o: geomatch.render(h, o, view="sideways"), "sideways"),
    (lambda h, o: geomatch.render(h, o, size=(2, 2)), "16..8192"),
    (lambda h, o: geomatch.Dataset("/no/such/folder"), "/no/such/folder"),
])
def test_bad_input_is_a_one_line_geomatch_error(call, message):
    hand, box = geomatch.Hand("gripper2"), geomatch.Object("box")
    with pytest.raises(geomatch.Error) as e:
        call(hand, box)
    assert message in str(e.value)
    assert "\n" not in str(e.value)
    assert isinstance(e.value, ValueError)
