"""OpenSim 4.6 metabolic probes on the Design_to_Reduce_Metabolic_Cost tutorial's CMC states,
for crates/sinew-simulation/tests/conformance_metabolics.rs.

Cases (model in Models/Gait10dof18musc, states and controls in
Tutorials/Design_to_Reduce_Metabolic_Cost/CMC/<results>/walk_subject_{states,controls}.sto):
- none:          subject01_metabolics.osim,               ResultsCMC
- ankle_spring:  subject01_metabolics_spring.osim,        ResultsCMC_AnkleSpring
- path_spring:   subject01_metabolics_path_spring.osim,   ResultsCMC_PathSpring
- path_actuator: subject01_metabolics_path_actuator.osim, ResultsCMC_PathActuator

For each state row: every state variable of the model is set from its column (coordinates
`<coord>` and `<coord>_u`, muscles `<muscle>.activation` and `<muscle>.fiber_length`; a model
state without a column is an error), the system is realized to Velocity, the controls row with
the same time (the controls file has the same times as the states file) is set with
Model.setControls, the system is realized to Report and every enabled probe's
getProbeOutputs is read, labelled by getProbeOutputLabels as ProbeReporter does.

Case rigid_none: subject01_metabolics.osim with ignore_tendon_compliance = true on every muscle
(static optimization's rigid tendon: fibre velocity from the path's lengthening speed), the
ResultsCMC states' coordinates, speeds and activations, and each muscle's excitation set to its
activation (SO's assumption); other actuators' controls from the controls file.

Case bhargava_none: the no-device case with two Bhargava2004MuscleMetabolicsProbes added through
the API (see add_bhargava_probes) after the model's Umberger probe; the model's <ProbeSet> as
OpenSim prints it is written to bhargava_probeset.xml (the test splices it into the model text).

Case smoothed_none: the no-device case with three Bhargava2004SmoothedMuscleMetabolics
components added (SMOOTHED: tanh smoothing; huber smoothing with the force-dependent shortening
constant and no negative work; no smoothing); their XML as OpenSim prints it is written to
smoothed_components.xml. Columns: <name>_TOTAL (getTotalMetabolicRate) and <name>_<muscle>
(getMuscleMetabolicRate), sinew's labels for the component's outputs.

Writes crates/sinew-simulation/tests/data/metabolics/<case>_probes.sto (every STRIDE-th row,
values at 12 significant digits; time, then the probe labels) and <case>_fiber_velocity.sto
(each muscle's getFiberVelocity, m/s, same rows, for diagnosis; not for the Bhargava cases,
whose states are case none's), and summary.txt with each
case's mean TOTAL over all rows and over the written rows.
Run with `pip install opensim==4.6`:  python3 scripts/make_metabolics_reference.py
"""
import os
import opensim as osim

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
models = os.path.join(repo, "testdata", "opensim-models", "Models", "Gait10dof18musc")
cmc = os.path.join(repo, "testdata", "opensim-models", "Tutorials", "Design_to_Reduce_Metabolic_Cost", "CMC")
out_dir = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "metabolics")
STRIDE = 4

CASES = [
    ("none", "subject01_metabolics.osim", "ResultsCMC"),
    ("ankle_spring", "subject01_metabolics_spring.osim", "ResultsCMC_AnkleSpring"),
    ("path_spring", "subject01_metabolics_path_spring.osim", "ResultsCMC_PathSpring"),
    ("path_actuator", "subject01_metabolics_path_actuator.osim", "ResultsCMC_PathActuator"),
]


def downcast(p):
    for cls in ("Umberger2010MuscleMetabolicsProbe", "Bhargava2004MuscleMetabolicsProbe"):
        d = getattr(osim, cls).safeDownCast(p)
        if d is not None:
            return d
    raise RuntimeError("probe %s of class %s not handled" % (p.getName(), p.getConcreteClassName()))


def read_sto(path):
    with open(path) as f:
        lines = f.read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    labels = lines[k + 1].split("\t")
    rows = [[float(v) for v in l.split()] for l in lines[k + 2:] if l.strip()]
    return labels, rows


def fmt(v):
    return "%.12g" % v


def add_bhargava_probes(model, model_path):
    """Two Bhargava2004MuscleMetabolicsProbes over the Umberger probe's muscles and ratios:
    `bhargava` (4.6 defaults, per-muscle outputs) and `bhargava_force` (force-dependent
    shortening constant, no negative work, no basal rate, total only, heat constants
    45/130/70/115 W/kg)."""
    import xml.etree.ElementTree as ET
    params = [(e.get("name"), float(e.find("ratio_slow_twitch_fibers").text))
              for e in ET.parse(model_path).iter("Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter")]
    for name, kw in (("bhargava", {}), ("bhargava_force", {"force": True})):
        b = osim.Bhargava2004MuscleMetabolicsProbe(True, True, True, not kw, True)
        b.setName(name)
        b.set_report_total_metabolics_only(bool(kw))
        if kw:
            b.set_use_force_dependent_shortening_prop_constant(True)
            b.set_include_negative_mechanical_work(False)
        for name_m, ratio in params:
            if kw:
                b.addMuscle(name_m, ratio, 45.0, 130.0, 70.0, 115.0)
            else:
                b.addMuscle(name_m, ratio, 40.0, 133.0, 74.0, 111.0)
        model.addProbe(b)


SMOOTHED = [
    # name, use_smoothing, smoothing_type, force-dependent shortening, include negative work
    ("smoothed_tanh", True, "tanh", False, True),
    ("smoothed_huber", True, "huber", True, False),
    ("sharp", False, "tanh", False, True),
]


def add_smoothed_components(model, model_path):
    """Bhargava2004SmoothedMuscleMetabolics components (SMOOTHED) over the Umberger probe's
    muscles and slow-twitch ratios."""
    import xml.etree.ElementTree as ET
    params = [(e.get("name"), float(e.find("ratio_slow_twitch_fibers").text))
              for e in ET.parse(model_path).iter("Umberger2010MuscleMetabolicsProbe_MetabolicMuscleParameter")]
    comps = []
    for name, smooth, kind, force_dep, neg in SMOOTHED:
        c = osim.Bhargava2004SmoothedMuscleMetabolics()
        c.setName(name)
        c.set_use_smoothing(smooth)
        c.set_smoothing_type(kind)
        c.set_use_force_dependent_shortening_prop_constant(force_dep)
        c.set_include_negative_mechanical_work(neg)
        for m, ratio in params:
            c.addMuscle(m, model.getMuscles().get(m), ratio, 0.25e6)
        model.addComponent(c)
        comps.append(c)
    return [(n, params) for n, *_ in SMOOTHED]


def run(case, model_file, results, rigid=False, bhargava=False, smoothed=False):
    model = osim.Model(os.path.join(models, model_file))
    smoothed_info = None
    if smoothed:
        smoothed_info = add_smoothed_components(model, os.path.join(models, model_file))
        model.finalizeConnections()
        tmp = os.path.join(out_dir, "tmp_smoothed.osim")
        model.printToXML(tmp)
        with open(tmp) as f:
            text = f.read()
        os.remove(tmp)
        blocks = []
        for name, *_ in SMOOTHED:
            a = text.index('<Bhargava2004SmoothedMuscleMetabolics name="%s"' % name)
            b = text.index("</Bhargava2004SmoothedMuscleMetabolics>", a) + len("</Bhargava2004SmoothedMuscleMetabolics>")
            blocks.append(text[a:b])
        with open(os.path.join(out_dir, "smoothed_components.xml"), "w") as f:
            f.write("\n".join(blocks) + "\n")
    if bhargava:
        add_bhargava_probes(model, os.path.join(models, model_file))
        model.finalizeConnections()
        tmp = os.path.join(out_dir, "tmp_bhargava.osim")
        model.printToXML(tmp)
        with open(tmp) as f:
            text = f.read()
        os.remove(tmp)
        a = text.index("<ProbeSet")
        b = text.index("</ProbeSet>") + len("</ProbeSet>")
        with open(os.path.join(out_dir, "bhargava_probeset.xml"), "w") as f:
            f.write(text[a:b] + "\n")
    if rigid:
        for i in range(model.getMuscles().getSize()):
            osim.Millard2012EquilibriumMuscle.safeDownCast(model.getMuscles().get(i)).set_ignore_tendon_compliance(True)
    s = model.initSystem()
    s_labels, s_rows = read_sto(os.path.join(cmc, results, "walk_subject_states.sto"))
    c_labels, c_rows = read_sto(os.path.join(cmc, results, "walk_subject_controls.sto"))
    assert len(s_rows) == len(c_rows)
    # Column of each model state variable (old-style state file names).
    names = model.getStateVariableNames()
    state_cols = []
    for i in range(names.getSize()):
        path = names.get(i)
        parts = path.strip("/").split("/")
        if parts[0] == "jointset":
            col = parts[2] if parts[3] == "value" else parts[2] + "_u"
        elif parts[0] == "forceset":
            col = parts[1] + "." + parts[2]
        else:
            raise RuntimeError("state %s not mapped" % path)
        state_cols.append((path, s_labels.index(col)))
    acts = model.getActuators()
    ctrl_cols = []
    for i in range(acts.getSize()):
        ctrl_cols.append(c_labels.index(acts.get(i).getName()))
    probes = model.getProbeSet()
    labels = []
    for i in range(probes.getSize()):
        p = probes.get(i)
        if p.isEnabled() and not smoothed:
            lab = downcast(p).getProbeOutputLabels()
            labels += [lab.get(j) for j in range(lab.getSize())]
    comps = []
    if smoothed:
        for name, params in smoothed_info:
            c = osim.Bhargava2004SmoothedMuscleMetabolics.safeDownCast(model.getComponent(name))
            comps.append((c, [model.getMuscles().get(m).getAbsolutePathString() for m, _ in params]))
            labels += [name + "_TOTAL"] + [name + "_" + m for m, _ in params]
    muscles = model.getMuscles()
    out_rows = []
    fv_rows = []
    totals = []
    for r, (srow, crow) in enumerate(zip(s_rows, c_rows)):
        assert abs(srow[0] - crow[0]) < 1e-12
        s.setTime(srow[0])
        for path, col in state_cols:
            model.setStateVariableValue(s, path, srow[col])
        model.realizeVelocity(s)
        controls = model.updControls(s)
        for i, col in enumerate(ctrl_cols):
            controls.set(i, crow[col])
        if rigid:
            # Static optimization's assumption: excitation = activation (the state).
            for i in range(acts.getSize()):
                m = osim.Muscle.safeDownCast(acts.get(i))
                if m is not None:
                    controls.set(i, srow[s_labels.index(m.getName() + ".activation")])
        model.setControls(s, controls)
        model.realizeReport(s)
        values = []
        for c, paths in comps:
            values.append(c.getTotalMetabolicRate(s))
            values += [c.getMuscleMetabolicRate(s, path) for path in paths]
        for i in range(probes.getSize() if not smoothed else 0):
            p = probes.get(i)
            if p.isEnabled():
                v = p.getProbeOutputs(s)
                values += [v.get(j) for j in range(v.size())]
        totals.append(values[0])
        if r % STRIDE == 0:
            out_rows.append([srow[0]] + values)
            fv_rows.append([srow[0]] + [muscles.get(m).getFiberVelocity(s) for m in range(muscles.getSize())])
    write_sto(os.path.join(out_dir, case + "_probes.sto"), case + "_probes", ["time"] + labels, out_rows)
    if not (bhargava or smoothed):  # the same states as case none: same fibre velocities
        write_sto(os.path.join(out_dir, case + "_fiber_velocity.sto"), case + "_fiber_velocity",
                  ["time"] + [muscles.get(m).getName() for m in range(muscles.getSize())], fv_rows)
    mean_all = sum(totals) / len(totals)
    mean_written = sum(r[1] for r in out_rows) / len(out_rows)
    return mean_all, mean_written, len(totals), len(out_rows)


def write_sto(path, name, labels, rows):
    with open(path, "w") as f:
        f.write("%s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\nendheader\n" % (name, len(rows), len(labels)))
        f.write("\t".join(labels) + "\n")
        for row in rows:
            f.write("\t".join(fmt(v) for v in row) + "\n")


def run_forward_tug(case="forward_tug_millard", model_name="Tug_of_War_Millard.osim", states_name="tug_of_war_millard_states.sto",
                    exc={"LeftMuscle": 0.8, "RightMuscle": 0.2}, probeset_file="tug_probeset.xml"):
    """Case forward_tug_millard: OpenSim's own forward simulation of Tug_of_War_Millard
    (crates/sinew-simulation/tests/data/forward_sim/tug_of_war_millard_states.sto, written by
    make_forward_sim_reference.py with constant excitations LeftMuscle 0.8, RightMuscle 0.2)
    with an Umberger2010 probe `metabolics` added (4.6 defaults, per-muscle outputs,
    ratio_slow_twitch_fibers 0.5 and 0.6); its ProbeSet as printed goes to tug_probeset.xml.
    Case forward_tug_thelen: the same on Tug_of_War.osim (two Thelen2003Muscles) and its forward
    run tug_of_war_states.sto (muscle1 0.8, muscle2 0.2), ProbeSet in tug_thelen_probeset.xml."""
    model = osim.Model(os.path.join(repo, "testdata", "opensim-models", "Models", "Tug_of_War", model_name))
    p = osim.Umberger2010MuscleMetabolicsProbe(True, True, True, True)
    p.setName("metabolics")
    p.set_report_total_metabolics_only(False)
    names_m = list(exc)
    p.addMuscle(names_m[0], 0.5)
    p.addMuscle(names_m[1], 0.6)
    model.addProbe(p)
    model.finalizeConnections()
    tmp = os.path.join(out_dir, "tmp_tug.osim")
    model.printToXML(tmp)
    with open(tmp) as f:
        text = f.read()
    os.remove(tmp)
    a = text.index("<ProbeSet")
    b = text.index("</ProbeSet>") + len("</ProbeSet>")
    with open(os.path.join(out_dir, probeset_file), "w") as f:
        f.write(text[a:b] + "\n")
    s = model.initSystem()
    labels, rows = read_sto(os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "forward_sim", states_name))
    names = [labels[i] for i in range(1, len(labels))]
    acts = model.getActuators()
    probe = osim.Umberger2010MuscleMetabolicsProbe.safeDownCast(model.getProbeSet().get("metabolics"))
    lab = probe.getProbeOutputLabels()
    out_labels = ["time"] + [lab.get(j) for j in range(lab.getSize())]
    out = []
    for row in rows:
        s.setTime(row[0])
        for i, n in enumerate(names):
            model.setStateVariableValue(s, n, row[i + 1])
        model.realizeVelocity(s)
        c = model.updControls(s)
        for i in range(acts.getSize()):
            c.set(i, exc[acts.get(i).getName()])
        model.setControls(s, c)
        model.realizeReport(s)
        v = probe.getProbeOutputs(s)
        out.append([row[0]] + [v.get(j) for j in range(v.size())])
    write_sto(os.path.join(out_dir, case + "_probes.sto"), case + "_probes", out_labels, out)
    return sum(r[1] for r in out) / len(out), len(out)


def main():
    os.makedirs(out_dir, exist_ok=True)
    lines = ["case\tmean_total_W_all_rows\tmean_total_W_written_rows\trows\twritten_rows"]
    cases = [(c, m, r, False, False, False) for c, m, r in CASES]
    cases += [("rigid_none", CASES[0][1], CASES[0][2], True, False, False), ("bhargava_none", CASES[0][1], CASES[0][2], False, True, False)]
    cases += [("smoothed_none", CASES[0][1], CASES[0][2], False, False, True)]
    for case, model_file, results, rigid, bhargava, smoothed in cases:
        m_all, m_w, n, nw = run(case, model_file, results, rigid, bhargava, smoothed)
        lines.append("%s\t%.12g\t%.12g\t%d\t%d" % (case, m_all, m_w, n, nw))
        print(lines[-1], flush=True)
    m, n = run_forward_tug()
    lines.append("forward_tug_millard\t%.12g\t%.12g\t%d\t%d" % (m, m, n, n))
    print(lines[-1])
    m, n = run_forward_tug("forward_tug_thelen", "Tug_of_War.osim", "tug_of_war_states.sto", {"muscle1": 0.8, "muscle2": 0.2}, "tug_thelen_probeset.xml")
    lines.append("forward_tug_thelen\t%.12g\t%.12g\t%d\t%d" % (m, m, n, n))
    print(lines[-1])
    with open(os.path.join(out_dir, "summary.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
