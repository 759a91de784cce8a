"""The analyses from Python against the `sinew` CLI on the same inputs: static optimization,
inverse dynamics, muscle analysis and joint reactions on OpenSim's arm26 (testdata/) and the
project's elbow model give the CLI's numbers bit for bit (the CLI writes them exactly, see
conftest.EXACT_PRECISION); bad inputs raise sinew.SinewError naming the file and line."""

import json
import threading
import time

import numpy as np
import pytest

import sinew
from conftest import ARM26, ELBOW, EXACT_PRECISION, assert_bitwise, read_sto, run_cli

IK = ARM26 / "arm26_InverseKinematics.mot"
ARM26_CLI = ["--model", ARM26 / "arm26.osim", "--muscle-type", "Thelen2003Muscle_Deprecated", "--ignore-extra-columns"]
STATES = ARM26 / "results" / "so_setup_deprecated" / "arm26_states_used.sto"


@pytest.mark.parametrize(
    "motion, window",
    [
        # The IK coordinates, filtered at 6 Hz as arm26's OpenSim setup does.
        (IK, dict(lowpass_hz=6.0)),
        # OpenSim's states file of that setup, over its time window 0.25-0.75 s.
        (STATES, dict(start=0.25, end=0.75)),
    ],
    ids=["ik_6hz", "states_window"],
)
def test_static_optimization_arm26_equals_cli(tmp_path, arm26, motion, window):
    flags = [f"--{k.replace('_', '-')}={v}" for k, v in window.items()]
    run_cli("static-optimization", *ARM26_CLI, "--motion", motion, *flags, "--precision", EXACT_PRECISION, "--out", tmp_path)
    res = sinew.static_optimization(arm26, motion, ignore_extra_columns=True, **window)
    for kind, ours in [("activation", res.activation), ("force", res.force)]:
        labels, t, values = read_sto(tmp_path / f"arm26_StaticOptimization_{kind}.sto")
        assert labels == res.names
        assert_bitwise("time", res.time, t)
        assert_bitwise(kind, ours, values)
    summary = json.loads((tmp_path / "arm26_StaticOptimization_summary.json").read_text())
    assert res.effort_integral == summary["effort_integral"]
    assert res.failed_frames == summary["failed_frames"] == 0
    assert res.status == ["solved"] * len(res.time)
    assert res.activation.shape == (len(res.time), 6)


def test_motion_arrays_equal_motion_file(arm26):
    m = sinew.Motion.load(IK)
    assert m.in_degrees and m.labels[:2] == ["r_shoulder_elev", "r_elbow_flex"]
    from_file = sinew.static_optimization(arm26, IK, lowpass_hz=6, ignore_extra_columns=True)
    # Only the two coordinate columns, as a plain tuple of arrays.
    tup = (m.time, m.values[:, :2], m.labels[:2], True)
    from_arrays = sinew.static_optimization(arm26, tup, lowpass_hz=6)
    assert np.array_equal(from_file.activation, from_arrays.activation)
    from_motion = sinew.static_optimization(arm26, sinew.Motion(m.time, m.values[:, :2], m.labels[:2], in_degrees=True), lowpass_hz=6)
    assert np.array_equal(from_file.force, from_motion.force)


def test_inverse_dynamics_equals_cli(tmp_path, arm26):
    out = tmp_path / "id.sto"
    run_cli("inverse-dynamics", *ARM26_CLI, "--motion", IK, "--lowpass-hz", 6, "--precision", EXACT_PRECISION, "--out", out)
    res = sinew.inverse_dynamics(arm26, IK, lowpass_hz=6, ignore_extra_columns=True)
    labels, t, values = read_sto(out)
    assert labels == res.names == ["r_shoulder_elev_moment", "r_elbow_flex_moment"]
    assert_bitwise("time", res.time, t)
    assert_bitwise("inverse dynamics", res.values, values)
    assert np.array_equal(res.column("r_elbow_flex_moment"), values[:, 1])


def test_inverse_dynamics_elbow_window_equals_cli(tmp_path):
    model = sinew.Model.load(ELBOW / "elbow.osim")
    out = tmp_path / "id.sto"
    run_cli("inverse-dynamics", "--model", ELBOW / "elbow.osim", "--motion", ELBOW / "elbow_flexion.mot", "--start", 0.5, "--end", 1.5, "--precision", EXACT_PRECISION, "--out", out)
    res = sinew.inverse_dynamics(model, ELBOW / "elbow_flexion.mot", start=0.5, end=1.5)
    labels, t, values = read_sto(out)
    assert labels == res.names
    assert_bitwise("time", res.time, t)
    assert_bitwise("inverse dynamics (elbow)", res.values, values)


def test_muscle_analysis_equals_cli(tmp_path, arm26):
    run_cli("muscle-analysis", *ARM26_CLI, "--motion", IK, "--precision", EXACT_PRECISION, "--out", tmp_path)
    res = sinew.muscle_analysis(arm26, IK, ignore_extra_columns=True)
    labels, t, length = read_sto(tmp_path / "arm26_MuscleAnalysis_Length.sto")
    assert labels == res.names == arm26.muscle_names
    assert_bitwise("time", res.time, t)
    assert_bitwise("length", res.length, length)
    assert res.coordinates == arm26.coordinate_names
    for ci, c in enumerate(res.coordinates):
        _, _, arm = read_sto(tmp_path / f"arm26_MuscleAnalysis_MomentArm_{c}.sto")
        assert_bitwise(f"moment arm {c}", res.moment_arm[ci], arm)


def test_joint_reaction_with_so_forces_equals_cli(tmp_path, arm26):
    # The CLI's chain: SO writes forces (exactly), joint-reaction reads them back.
    run_cli("static-optimization", *ARM26_CLI, "--motion", IK, "--lowpass-hz", 6, "--precision", EXACT_PRECISION, "--out", tmp_path)
    forces = tmp_path / "arm26_StaticOptimization_force.sto"
    run_cli("joint-reaction", *ARM26_CLI, "--motion", IK, "--lowpass-hz", 6, "--forces", forces, "--precision", EXACT_PRECISION, "--out", tmp_path)
    labels, t, values = read_sto(tmp_path / "arm26_JointReaction_ReactionLoads.sto")
    so = sinew.static_optimization(arm26, IK, lowpass_hz=6, ignore_extra_columns=True)
    for f in (so, forces):  # the SO result object, or the CLI's file
        res = sinew.joint_reaction(arm26, IK, forces=f, lowpass_hz=6, ignore_extra_columns=True)
        assert labels == res.names
        assert_bitwise("time", res.time, t)
        assert_bitwise("joint reactions", res.values, values)


def test_inspect(arm26):
    d = arm26.inspect()
    assert d["name"] == "arm26"
    assert d["counts"]["muscles"] == 6 and d["counts"]["coordinates"] == 2
    assert [c["name"] for c in d["coordinates"]] == arm26.coordinate_names
    elbow = d["coordinates"][1]
    assert elbow["motion_type"] == "rotational" and not elbow["locked"]
    lo, hi = elbow["range"]
    assert lo < hi
    assert {m["name"] for m in d["muscles"]} == set(arm26.muscle_names)
    assert [j["name"] for j in d["joints"]] == arm26.joint_names


def test_model_from_xml_equals_load():
    text = (ELBOW / "elbow.osim").read_text()
    a = sinew.Model.from_xml(text, name="elbow.osim")
    b = sinew.Model.load(ELBOW / "elbow.osim")
    assert a.inspect()["counts"] == b.inspect()["counts"]
    ra = sinew.static_optimization(a, ELBOW / "elbow_flexion.mot")
    rb = sinew.static_optimization(b, ELBOW / "elbow_flexion.mot")
    assert np.array_equal(ra.activation, rb.activation)


def test_bad_model_names_file_and_line(tmp_path):
    text = (ELBOW / "elbow.osim").read_text()
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "<mass>" in l)
    bad = tmp_path / "bad.osim"
    bad.write_text(text.replace("<mass>", "<mass>heavy", 1))
    with pytest.raises(sinew.SinewError) as e:
        sinew.Model.load(bad)
    print(e.value)
    assert str(e.value).startswith(f"{bad}:{line}: <mass>:"), str(e.value)
    assert "heavy" in str(e.value)
    assert isinstance(e.value, Exception)
    with pytest.raises(sinew.SinewError, match=rf"^my_model.osim:{line}: <mass>"):
        sinew.Model.from_xml(text.replace("<mass>", "<mass>heavy", 1), name="my_model.osim")
    with pytest.raises(sinew.SinewError, match="cannot read file"):
        sinew.Model.load(tmp_path / "missing.osim")


def test_bad_motion_names_file_and_line(tmp_path, arm26):
    lines = IK.read_text().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    row = end + 5  # 0-based index of a data row
    cells = lines[row].split()
    cells[2] = "nan"
    lines[row] = "\t".join(cells)
    bad = tmp_path / "bad.mot"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(sinew.SinewError) as e:
        sinew.static_optimization(arm26, bad, ignore_extra_columns=True)
    print(e.value)
    assert str(e.value).startswith(f"{bad}:{row + 1}:"), str(e.value)
    # Arrays: the row and column are named.
    m = sinew.Motion.load(IK)
    v = m.values[:, :2].copy()
    v[3, 1] = np.inf
    with pytest.raises(sinew.SinewError, match=r"<array>: row 4 .*column `r_elbow_flex`"):
        sinew.static_optimization(arm26, (m.time, v, m.labels[:2]))
    with pytest.raises(sinew.SinewError, match="name no coordinate"):
        sinew.static_optimization(arm26, IK)
    with pytest.raises(sinew.SinewError, match="exponent"):
        sinew.static_optimization(arm26, IK, exponent=0.5, ignore_extra_columns=True)


def test_work_runs_without_the_gil():
    """Another Python thread keeps running while sinew works: the longest pause of a counting
    loop in the main thread stays far below the duration of one call (a 225-design study
    here, long enough to tell a held GIL from scheduling noise)."""
    from conftest import STUDIES

    text = (STUDIES / "elbow_cable_grid.toml").read_text().replace("steps = 5", "steps = 15")
    study = sinew.Study.from_toml(text, base_dir=STUDIES)  # 225 designs
    t0 = time.perf_counter()
    study.run()
    single = time.perf_counter() - t0

    worker = threading.Thread(target=study.run)
    last, longest, ticks = time.perf_counter(), 0.0, 0
    worker.start()
    while worker.is_alive():
        now = time.perf_counter()
        longest, last, ticks = max(longest, now - last), now, ticks + 1
    worker.join()
    print(f"one study run {single * 1e3:.0f} ms; main thread meanwhile: {ticks} ticks, longest pause {longest * 1e3:.1f} ms")
    assert longest < 0.5 * single, (longest, single)
