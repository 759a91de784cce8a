"""The lab-data tools and simulations from Python against the `sinew` CLI on the same shipped
inputs: inverse kinematics (Leg39 swing setup), scale (Gait2354 setup), the IMU Placer and IMU IK
(OpenSense tutorial, a 0.1 s window), forward (Tug_of_War_Millard), metabolics (its Umberger
probe from crates/sinew-simulation/tests/data/metabolics/) and hybrid (the strapped thigh
exoskeleton of crates/sinew-simulation/tests/data/hybrid/). Where the CLI has `--precision`, it
writes the exact doubles (conftest.EXACT_PRECISION) and the results must be equal bit for bit;
the IK files have OpenSim's fixed 8 decimals, so Python's values printed the same way must equal
them exactly. Bad inputs raise sinew.SinewError naming the file and element."""

import shutil

import numpy as np
import pytest

import sinew
from conftest import EXACT_PRECISION, ROOT, assert_bitwise, read_sto, run_cli

MODELS = ROOT / "testdata" / "opensim-models"
SIM_DATA = ROOT / "crates" / "sinew-simulation" / "tests" / "data"
HYBRID = SIM_DATA / "hybrid"
FREE = ["exo_rx", "exo_ry", "exo_rz", "exo_tx", "exo_ty", "exo_tz"]


def printed8(values):
    """Values as the IK files print them (Rust `{:.8}`, exact decimal rounding, as Python's)."""
    return np.vectorize(lambda v: float(f"{v:.8f}"), otypes=[float])(np.asarray(values, dtype=float))


def printed16(values):
    """Values as the OpenSense files print them (%.16g)."""
    return np.vectorize(lambda v: float(f"{v:.16g}"), otypes=[float])(np.asarray(values, dtype=float))


# ---------------------------------------------------------------- inverse kinematics


def stage_leg39(d):
    p = MODELS / "Pipelines" / "Leg39"
    shutil.copy(p / "leg39_swing_IK_Setup.xml", d / "setup.xml")
    shutil.copy(p / "leg39_swing.trc", d / "leg39_swing.trc")
    shutil.copy(MODELS / "Models" / "Leg39" / "leg39.osim", d / "leg39.osim")
    return d / "setup.xml"


def test_inverse_kinematics_equals_cli(tmp_path, monkeypatch):
    setup = stage_leg39(tmp_path)
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "cli"
    run_cli("inverse-kinematics", "--setup", setup, "--out", out, "--report-marker-locations")
    res = sinew.inverse_kinematics(setup=setup, report_marker_locations=True)
    labels, t, values = read_sto(out / "leg39_swing_ik.sto")
    q = res.coordinates
    assert labels == q.names and len(labels) == 14
    deg = np.where(res.rotational, q.values * (180.0 / np.pi), q.values)
    assert_bitwise("IK time (8 decimals)", printed8(q.time), t)
    assert_bitwise("IK coordinates (8 decimals, degrees)", printed8(deg), values)
    labels, t, values = read_sto(out / "leg39_IKTool_ik_marker_errors.sto")
    assert labels == res.marker_errors.names
    assert_bitwise("IK marker errors (8 decimals)", printed8(res.marker_errors.values), values)
    labels, t, values = read_sto(out / "leg39_IKTool_ik_model_marker_locations.sto")
    assert labels == res.marker_locations.names and len(labels) == 3 * len(res.marker_names)
    assert_bitwise("IK marker locations (8 decimals)", printed8(res.marker_locations.values), values)
    # The model as an object and the markers as a path give the same numbers.
    again = sinew.inverse_kinematics(sinew.Model.load(tmp_path / "leg39.osim"), tmp_path / "leg39_swing.trc", setup=setup)
    assert np.array_equal(again.coordinates.values, q.values)
    assert again.marker_locations is None


def test_inverse_kinematics_accuracy_equals_cli(tmp_path):
    """Without a setup (every trial marker the model has, weight 1) at accuracy 1e-4."""
    setup = stage_leg39(tmp_path)
    out = tmp_path / "cli"
    run_cli("inverse-kinematics", "--model", tmp_path / "leg39.osim", "--markers", tmp_path / "leg39_swing.trc", "--accuracy", "1e-4", "--out", out)
    # The trial's markers that leg39 lacks are warned about, as the CLI prints them.
    with pytest.warns(UserWarning, match=r"leg39_swing\.trc: marker\(s\) the model does not have, ignored: 'L\.Thigh\.Upper'"):
        res = sinew.inverse_kinematics(tmp_path / "leg39.osim", tmp_path / "leg39_swing.trc", accuracy=1e-4)
    assert any("L.Thigh.Upper" in w for w in res.warnings)
    labels, t, values = read_sto(out / "leg39_swing_ik.mot")
    deg = np.where(res.rotational, res.coordinates.values * (180.0 / np.pi), res.coordinates.values)
    assert_bitwise("IK coordinates at 1e-4 (8 decimals, degrees)", printed8(deg), values)
    assert setup.exists()


def read_trc_m(path):
    """(time, positions frames x markers x 3 in m with NaN where unseen, names) of a .trc in mm."""
    lines = path.read_text().splitlines()
    assert lines[2].split("\t")[4] == "mm"
    names = [n for n in lines[3].split("\t")[2:] if n.strip()]
    rows = [l.split("\t") for l in lines[5:] if l.strip()]
    time = np.array([float(r[1]) for r in rows])
    pos = np.full((len(rows), len(names), 3), np.nan)
    for f, r in enumerate(rows):
        for m in range(len(names)):
            xyz = r[2 + 3 * m : 5 + 3 * m]
            if len(xyz) == 3 and all(v.strip() for v in xyz):
                pos[f, m] = [float(v) for v in xyz]
    return time, pos * 1e-3, names


def test_inverse_kinematics_marker_arrays_equal_file(tmp_path):
    """Markers as numpy arrays (m) give the numbers of the .trc file read by the library."""
    setup = stage_leg39(tmp_path)
    from_file = sinew.inverse_kinematics(setup=setup)
    from_arrays = sinew.inverse_kinematics(tmp_path / "leg39.osim", read_trc_m(tmp_path / "leg39_swing.trc"), setup=setup)
    assert_bitwise("IK coordinates, arrays vs file", from_arrays.coordinates.values, from_file.coordinates.values)
    assert_bitwise("IK marker errors, arrays vs file", from_arrays.marker_errors.values, from_file.marker_errors.values)


def test_inverse_kinematics_bad_inputs_name_the_file(tmp_path):
    setup = stage_leg39(tmp_path)
    with pytest.raises(sinew.SinewError, match=r"nothere\.trc") as e:
        sinew.inverse_kinematics(tmp_path / "leg39.osim", tmp_path / "nothere.trc")
    assert "No such file" in str(e.value)
    # A setup of another tool.
    scale_setup = MODELS / "Pipelines" / "Gait2354_Simbody" / "subject01_Setup_Scale.xml"
    with pytest.raises(sinew.SinewError, match=r"subject01_Setup_Scale\.xml: not an <InverseKinematicsTool> setup"):
        sinew.inverse_kinematics(setup=scale_setup)
    # Marker arrays with time going backwards: the row is named.
    with pytest.raises(sinew.SinewError, match=r"<array>: row 3: time 0\.1 does not follow 0\.2"):
        sinew.inverse_kinematics(tmp_path / "leg39.osim", (np.array([0.0, 0.2, 0.1]), np.zeros((3, 1, 3)), ["R.ASIS"]), setup=setup)
    with pytest.raises(sinew.SinewError, match=r"shape \(3, 1, 2\)"):
        sinew.inverse_kinematics(tmp_path / "leg39.osim", (np.array([0.0, 0.1, 0.2]), np.zeros((3, 1, 2)), ["R.ASIS"]))


# ---------------------------------------------------------------- scale


def stage_gait2354(d, with_static=True):
    p = MODELS / "Pipelines" / "Gait2354_Simbody"
    files = ["subject01_Setup_Scale.xml", "gait2354_Scale_MarkerSet.xml"] + (["subject01_static.trc"] if with_static else [])
    for f in files:
        shutil.copy(p / f, d / f)
    shutil.copy(MODELS / "Models" / "Gait2354_Simbody" / "gait2354_simbody.osim", d / "gait2354_simbody.osim")
    return d / "subject01_Setup_Scale.xml"


def test_scale_equals_cli(tmp_path):
    setup = stage_gait2354(tmp_path)
    run_cli("scale", setup, "--out", tmp_path / "cli")
    res = sinew.scale(setup, out=tmp_path / "py")
    names = ["subject01_scaledOnly.osim", "subject01_scaleSet_applied.xml", "subject01_simbody.osim", "subject01_static_output.mot"]
    assert sorted(p.name for p in res.written) == sorted(names)
    for f in names:
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert res.scaled_xml == (tmp_path / "cli" / "subject01_scaledOnly.osim").read_text()
    assert res.placed_xml == (tmp_path / "cli" / "subject01_simbody.osim").read_text()
    # The objects are the models the files hold.
    total = sum(b["mass_kg"] for b in res.scaled_model.inspect()["bodies"])
    assert abs(total - 72.6) < 1e-12, total
    reread = sinew.Model.load(tmp_path / "cli" / "subject01_simbody.osim")
    assert res.model.body_names == reread.body_names and res.model.inspect()["counts"] == reread.inspect()["counts"]
    for ours, theirs in zip(res.model.inspect()["bodies"], reread.inspect()["bodies"]):
        assert abs(ours["mass_kg"] - theirs["mass_kg"]) <= 1e-12 * max(1.0, theirs["mass_kg"]), ours["name"]
    assert set(res.scale_factors) == set(res.model.body_names)
    assert set(res.static_pose) == set(res.model.coordinate_names)
    assert res.marker_squared_errors and all(v >= 0 for v in res.marker_squared_errors.values())
    # Without out/write nothing is written.
    dry = sinew.scale(setup)
    assert dry.written == [] and dry.placed_xml == res.placed_xml


def test_scale_bad_inputs_name_the_file(tmp_path):
    setup = stage_gait2354(tmp_path, with_static=False)
    with pytest.raises(sinew.SinewError, match=r"subject01_static\.trc"):
        sinew.scale(setup)
    with pytest.raises(sinew.SinewError, match=r"nothere\.xml"):
        sinew.scale(tmp_path / "nothere.xml")


# ---------------------------------------------------------------- IMU placer and IMU IK


def stage_opensense(d, window="10.5 10.6"):
    src = MODELS / "Tutorials" / "Inverese_Kinematics_with_IMUs"
    for f in src.iterdir():
        shutil.copy(f, d / f.name)
    # A short window of the walking trial (the whole trial is 650 frames).
    s = (d / "imuInverseKinematics_Setup.xml").read_text().replace("<time_range>10.5 17</time_range>", f"<time_range>{window}</time_range>")
    s = s.replace("<report_errors>false", "<report_errors>true")
    (d / "ik_short.xml").write_text(s)
    return d


OPENSENSE_MODEL = MODELS / "Models" / "Rajagopal_OpenSense" / "Rajagopal2015_opensense.osim"


def test_imu_placer_and_ik_equal_cli(tmp_path):
    d = stage_opensense(tmp_path)
    run_cli("imu-placer", d / "imuPlacer_Setup.xml", "--model", OPENSENSE_MODEL, "--output-model", d / "cal_cli.osim")
    placed = sinew.imu_placer(d / "imuPlacer_Setup.xml", model=OPENSENSE_MODEL, output_model=d / "cal_py.osim")
    assert (d / "cal_py.osim").read_bytes() == (d / "cal_cli.osim").read_bytes()
    assert placed["output_model_file"] == d / "cal_py.osim"
    assert placed["frames"] and set(placed["frames"].values()) <= {"added", "updated"}
    assert isinstance(placed["model"], sinew.Model) and placed["model"].coordinate_names

    run_cli("imu-ik", d / "ik_short.xml", "--model", d / "cal_cli.osim", "--out", d / "cli")
    res = sinew.imu_inverse_kinematics(d / "ik_short.xml", model=d / "cal_py.osim", out=d / "py")
    assert [p.name for p in res.written] == ["walking_motion.sto", "walking_motion.sto_orientationErrors.sto"]
    for p in res.written:
        assert p.read_bytes() == (d / "cli" / p.name).read_bytes(), p.name
    assert len(res.coordinates.time) == 10 and res.coordinates.values.shape[1] == len(placed["model"].coordinate_names)
    assert res.orientation_errors.names == res.sensor_names and res.orientation_errors.values.shape == (10, len(res.sensor_names))
    # The returned arrays are the numbers in the files (OpenSim's %.16g; rotations in degrees
    # there, columns in the model's component order).
    labels, t, values = read_sto(d / "cli" / "walking_motion.sto")
    assert sorted(labels) == sorted(res.coordinates.names)
    assert_bitwise("IMU IK time (%.16g)", printed16(res.coordinates.time), t)
    model = sinew.Model.load(d / "cal_py.osim")
    rot = np.array([c["motion_type"] == "rotational" for c in model.inspect()["coordinates"]])
    ours = np.where(rot, res.coordinates.values * (180.0 / np.pi), res.coordinates.values)
    order = [res.coordinates.names.index(l) for l in labels]
    assert_bitwise("IMU IK coordinates (%.16g, degrees)", printed16(ours[:, order]), values)
    labels, t, values = read_sto(d / "cli" / "walking_motion.sto_orientationErrors.sto")
    assert labels == res.orientation_errors.names
    assert_bitwise("IMU IK orientation errors (%.16g)", printed16(res.orientation_errors.values), values)


def test_imu_bad_inputs_name_the_file(tmp_path):
    d = stage_opensense(tmp_path)
    with pytest.raises(sinew.SinewError, match=r"imuPlacer_Setup\.xml.*no model_file"):
        sinew.imu_placer(d / "imuPlacer_Setup.xml")
    (d / "placement_orientations.sto").write_text("")
    with pytest.raises(sinew.SinewError, match=r"placement_orientations\.sto:1:.*empty"):
        sinew.imu_placer(d / "imuPlacer_Setup.xml", model=OPENSENSE_MODEL)
    with pytest.raises(sinew.SinewError, match=r"walking_orientations\.sto.*run the IMU Placer first"):
        sinew.imu_inverse_kinematics(d / "ik_short.xml", model=OPENSENSE_MODEL, out=d / "o")


# ---------------------------------------------------------------- forward and metabolics

TUG = MODELS / "Models" / "Tug_of_War" / "Tug_of_War_Millard.osim"
TUG_STATES = SIM_DATA / "forward_sim" / "tug_of_war_millard_states.sto"


def constant_controls(d):
    c = "controls\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\ntime\tLeftMuscle\tRightMuscle\n0\t0.8\t0.2\n10\t0.8\t0.2\n"
    (d / "controls.sto").write_text(c)
    return d / "controls.sto"


@pytest.mark.parametrize("with_inputs", [False, True], ids=["defaults", "controls_and_states"])
def test_forward_equals_cli(tmp_path, with_inputs):
    args, kw = [], {}
    if with_inputs:
        controls = constant_controls(tmp_path)
        args = ["--controls", controls, "--initial-states", TUG_STATES, "--t-initial", 0.1, "--accuracy", 1e-7]
        kw = dict(controls=controls, initial_states=TUG_STATES, t_initial=0.1, accuracy=1e-7)
    run_cli("forward", "--model", TUG, "--t-final", 0.3, *args, "--out", tmp_path, "--precision", EXACT_PRECISION)
    res = sinew.forward(sinew.Model.load(TUG), 0.3, **kw)
    labels, t, values = read_sto(tmp_path / "Tug_of_War_Millard_states.sto")
    assert labels == res.names and "/forceset/LeftMuscle/fiber_length" in labels
    assert_bitwise("forward time", res.time, t)
    assert_bitwise("forward states", res.values, values)
    assert res.time[0] == (0.1 if with_inputs else 0.0) and res.time[-1] == 0.3


def test_forward_bad_inputs_name_the_file_and_element(tmp_path):
    bad = tmp_path / "bad.sto"
    bad.write_text(TUG_STATES.read_text().replace("/forceset/LeftMuscle/fiber_length", "/forceset/LeftMuscle/fibre"))
    with pytest.raises(sinew.SinewError, match=r"bad\.sto: initial states lack column '/forceset/LeftMuscle/fiber_length'"):
        sinew.forward(TUG, 0.2, initial_states=bad)
    with pytest.raises(sinew.SinewError, match=r"nothere\.sto"):
        sinew.forward(TUG, 0.2, controls=tmp_path / "nothere.sto")
    unknown = constant_controls(tmp_path)
    unknown.write_text(unknown.read_text().replace("RightMuscle", "MiddleMuscle"))
    with pytest.raises(sinew.SinewError, match=r"controls\.sto: control 'MiddleMuscle' names no actuator of the model"):
        sinew.forward(TUG, 0.2, controls=unknown)


def tug_with_probe(d, edit=lambda t: t):
    text = TUG.read_text()
    probes = (SIM_DATA / "metabolics" / "tug_probeset.xml").read_text().strip()
    a, b = text.index("<ProbeSet"), text.index("</ProbeSet>") + len("</ProbeSet>")
    (d / "tug.osim").write_text(edit(text[:a] + probes + text[b:]))
    return d / "tug.osim"


def test_metabolics_equals_cli(tmp_path):
    model = tug_with_probe(tmp_path)
    controls = constant_controls(tmp_path)
    run_cli("metabolics", "--model", model, "--states", TUG_STATES, "--controls", controls, "--out", tmp_path / "cli", "--name", "tug", "--precision", EXACT_PRECISION)
    res = sinew.metabolics(sinew.Model.load(model), TUG_STATES, controls=controls)
    labels, t, values = read_sto(tmp_path / "cli" / "tug_ProbeReporter_probes.sto")
    assert labels == res.names
    assert_bitwise("metabolics time", res.time, t)
    assert_bitwise("metabolic probes", res.values, values)
    # States as a Motion: the same numbers.
    again = sinew.metabolics(model, sinew.Motion.load(TUG_STATES), controls=sinew.Motion.load(controls))
    assert np.array_equal(again.values, res.values)


def test_metabolics_bad_inputs_name_the_file_and_element(tmp_path):
    model = tug_with_probe(tmp_path, lambda t: t.replace('MetabolicMuscleParameter name="RightMuscle"', 'MetabolicMuscleParameter name="MiddleMuscle"', 1))
    with pytest.raises(sinew.SinewError, match=r"tug\.osim.*MiddleMuscle|MiddleMuscle.*tug\.osim"):
        sinew.metabolics(model, TUG_STATES)
    good = tug_with_probe(tmp_path)
    bad = tmp_path / "states.sto"
    bad.write_text(TUG_STATES.read_text().replace("/forceset/LeftMuscle/fiber_length", "/forceset/LeftMuscle/fibre"))
    with pytest.raises(sinew.SinewError, match=r"states\.sto.*/forceset/LeftMuscle/fiber_length"):
        sinew.metabolics(good, bad)
    with pytest.raises(sinew.SinewError, match=r"Tug_of_War_Millard\.osim: the model has no enabled probe"):
        sinew.metabolics(TUG, TUG_STATES)


# ---------------------------------------------------------------- hybrid


def test_hybrid_equals_cli(tmp_path):
    model, motion, exo = HYBRID / "thigh_exo_free.osim", HYBRID / "hip_swing.mot", HYBRID / "exo_straps.toml"
    run_cli("hybrid", "--model", model, "--motion", motion, "--exo", exo, "--free", ",".join(FREE), "--t-final", 0.2, "--out", tmp_path, "--precision", EXACT_PRECISION)
    res = sinew.hybrid(sinew.Model.load(model), motion, t_final=0.2, free=FREE, exo=exo)
    for kind, table in [("states", res.states), ("activation", res.activation), ("straps", res.straps), ("controller_torques", res.controller_torques)]:
        labels, t, values = read_sto(tmp_path / f"thigh_exo_free_hybrid_{kind}.sto")
        assert labels == table.names, kind
        assert_bitwise(f"hybrid {kind} time", table.time, t)
        assert_bitwise(f"hybrid {kind}", table.values, values)
    assert len(res.straps.names) == 18 and res.status == ["solved"] * len(res.states.time)
    assert res.steps > 0 and res.evaluations > res.steps


def test_hybrid_bad_inputs_name_the_file_and_element(tmp_path):
    model, motion = HYBRID / "thigh_exo_free.osim", HYBRID / "hip_swing.mot"
    with pytest.raises(sinew.SinewError, match=r"free: no coordinate 'nope' in .*thigh_exo_free\.osim"):
        sinew.hybrid(model, motion, t_final=0.2, free=["nope"])
    bad = tmp_path / "badexo.toml"
    bad.write_text((HYBRID / "exo_straps.toml").read_text().replace('"thigh"', '"thighX"'))
    with pytest.raises(sinew.SinewError, match=r"badexo\.toml: strap 'upper': no body 'thighX' in the model"):
        sinew.hybrid(model, motion, t_final=0.2, free=FREE, exo=bad)


# ---------------------------------------------------------------- EMG envelopes

EMG_ANC = MODELS / "Pipelines" / "Rajagopal" / "ExpData" / "emg_walk_raw.anc"


@pytest.mark.parametrize("options", [[], ["--recipe", "rajagopal", "--delay", "0.05", "--normalize", "none"]], ids=["seed001", "rajagopal_delay"])
def test_emg_equals_cli(tmp_path, options):
    run_cli("emg", "--emg", EMG_ANC, "--channels", "TA,SOL", *options, "--out", tmp_path, "--precision", EXACT_PRECISION)
    kw = {options[i].lstrip("-"): options[i + 1] for i in range(0, len(options), 2)}
    if "delay" in kw:
        kw["delay"] = float(kw["delay"])
    res = sinew.emg(EMG_ANC, channels=["TA", "SOL"], **kw)
    labels, t, values = read_sto(tmp_path / "emg_walk_raw_envelopes.sto")
    assert labels == res.names == ["TA", "SOL"]
    assert_bitwise("EMG envelope time", res.time, t)
    assert_bitwise("EMG envelopes", res.values, values)


def test_emg_bad_inputs_name_the_file_and_channel(tmp_path):
    text = "time,A\n" + "".join(f"{k / 1000},{'NaN' if k == 41 else k % 7}\n" for k in range(100))
    (tmp_path / "nan.csv").write_text(text)
    with pytest.raises(sinew.SinewError, match=r"nan\.csv:43.*`A`"):
        sinew.emg(tmp_path / "nan.csv")
    (tmp_path / "ok.csv").write_text(text.replace("NaN", "3"))
    with pytest.raises(sinew.SinewError, match=r"ok\.csv.*`B`"):
        sinew.emg(tmp_path / "ok.csv", channels="B")
    with pytest.raises(sinew.SinewError, match=r"unknown recipe `nope`"):
        sinew.emg(tmp_path / "ok.csv", recipe="nope")


def test_emg_map_and_model_equal_cli(tmp_path):
    emg_map = ROOT / "examples" / "emg" / "rajagopal_walk_map.csv"
    model = MODELS / "Models" / "Rajagopal" / "Rajagopal2016.osim"
    run_cli("emg", "--emg", EMG_ANC, "--map", emg_map, "--model", model, "--recipe", "rajagopal", "--out", tmp_path, "--precision", EXACT_PRECISION)
    res = sinew.emg(EMG_ANC, map=emg_map, model=model, recipe="rajagopal")
    labels, t, values = read_sto(tmp_path / "emg_walk_raw_envelopes.sto")
    assert labels == res.names and len(labels) == 10
    assert_bitwise("EMG envelopes (map channels)", res.values, values)
    bad = tmp_path / "bad_map.csv"
    bad.write_text("SOL,soleus_r\nTA,tibialis_anterior\n")
    with pytest.raises(sinew.SinewError, match=r"bad_map\.csv:2.*`tibialis_anterior`") as e:
        sinew.emg(EMG_ANC, map=bad, model=model)
    assert "Rajagopal2016.osim" in str(e.value)


def test_hybrid_exo_bodies_equals_cli(tmp_path):
    """The thigh-only model with the exoskeleton fragment merged (--exo-bodies)."""
    model, frag, motion, exo = HYBRID / "thigh_only.osim", HYBRID / "exo_fragment.osim", HYBRID / "hip_swing.mot", HYBRID / "exo_straps.toml"
    run_cli("hybrid", "--model", model, "--exo-bodies", frag, "--motion", motion, "--exo", exo, "--free", ",".join(FREE), "--t-final", 0.2, "--out", tmp_path, "--precision", EXACT_PRECISION)
    res = sinew.hybrid(model, motion, t_final=0.2, free=FREE, exo=exo, exo_bodies=frag)
    name = next(tmp_path.glob("*_hybrid_straps.sto")).name[: -len("_hybrid_straps.sto")]
    for kind, table in [("states", res.states), ("activation", res.activation), ("straps", res.straps), ("controller_torques", res.controller_torques)]:
        labels, t, values = read_sto(tmp_path / f"{name}_hybrid_{kind}.sto")
        assert labels == table.names, kind
        assert_bitwise(f"hybrid with fragment {kind}", table.values, values)
    with pytest.raises(sinew.SinewError, match=r"nothere\.osim"):
        sinew.hybrid(model, motion, t_final=0.2, free=FREE, exo=exo, exo_bodies=tmp_path / "nothere.osim")


def test_emg_comparison_equals_cli(tmp_path):
    """sinew.emg then sinew.emg_comparison give the CLI's comparison and paired-series CSVs."""
    act = tmp_path / "act.sto"
    rows = "".join(f"{t:.4f}\t{np.exp(-(((t - 1.0) / 0.1) ** 2)):.8f}\t{0.3 + 0.2 * t:.8f}\n" for t in (0.5 + i * 0.01 for i in range(101)))
    act.write_text("Static Optimization\nversion=1\nnRows=101\nnColumns=3\ninDegrees=no\nendheader\ntime\ttibant_r\tsoleus_r\n" + rows)
    emg_map = tmp_path / "map.csv"
    emg_map.write_text("channel,muscles\nTA,tibant_r\nSOL,soleus_r;tibant_r\n")
    run_cli("emg", "--emg", EMG_ANC, "--map", emg_map, "--activations", act, "--delay", 0.05, "--out", tmp_path / "cli")
    env = sinew.emg(EMG_ANC, map=emg_map, delay=0.05)
    res = sinew.emg_comparison(env, act, map=emg_map)
    f10 = lambda v: "" if v is None else f"{v:.10f}"
    lines = ["channel,muscle,frames,pearson_r,rms_difference,emg_onset_s,activation_onset_s,onset_difference_s"]
    for r in res["comparison"]:
        fields = [r["pearson_r"], r["rms_difference"], r["emg_onset_s"], r["activation_onset_s"], r["onset_difference_s"]]
        lines.append(",".join([r["channel"], r["muscle"], str(r["frames"])] + [f10(v) for v in fields]))
    assert "\n".join(lines) + "\n" == (tmp_path / "cli" / "emg_walk_raw_emg_comparison.csv").read_text()
    assert len(res["comparison"]) == 3 and res["comparison"][0]["frames"] == 101
    pairs = res["pairs"]
    f8 = lambda v: "NaN" if np.isnan(v) else f"{v:.8f}"
    text = "time" + "".join("," + n for n in pairs.names) + "\n"
    text += "".join(f"{t:.6f}" + "".join("," + f8(v) for v in row) + "\n" for t, row in zip(pairs.time, pairs.values))
    assert text == (tmp_path / "cli" / "emg_walk_raw_emg_vs_activation.csv").read_text()
    # An activation column the map names but the file lacks is skipped; a missing file is named.
    with pytest.raises(sinew.SinewError, match=r"nothere\.sto"):
        sinew.emg_comparison(env, tmp_path / "nothere.sto", map=emg_map)
