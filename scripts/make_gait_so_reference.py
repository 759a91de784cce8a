"""OpenSim 4.6 static optimization and joint reactions on gait trials with ground reactions and
residual/reserve actuators, as references for sinew's SO and JointReaction on gait.

Writes into crates/sinew-analyses/tests/data/gait_so/:

  <case>_setup.xml                     the AnalyzeTool setup that OpenSim ran (and sinew's tests run):
                                       the opensim-models setup with paths into testdata/, a shorter
                                       time range (to keep the reference small) and, where OpenSim can
                                       converge, optimizer_convergence_criterion 1e-10;
  <case>_StaticOptimization_activation.sto / _force.sto   OpenSim's SO outputs;
  <case>_opensim_frames.sto                               per SO frame: OpenSim's logged objective,
                                                          constraint violation, and whether IPOPT failed;
  <case>_jr_JointReaction_ReactionLoads.sto               OpenSim's JointReaction on that force file.

Cases:
  jrl      Tutorials/Estimating_Joint_Reaction_Loads: the 92-muscle gait2392 model
           (subject01_simbody_adjusted_StaticOp.osim: the setup names subject01_simbody_adjusted.osim,
           which the tutorial folder does not contain, so OpenSim cannot run the setup as shipped), GRF,
           weak pelvis residuals (PointActuator, TorqueActuator), 1 kHz states, step_interval 10.
           OpenSim does not converge at 1e-10 on this model (every frame fails after ~460 s), so the
           criterion stays at the setup's default 1e-4.
  g10      Pipelines/Gait10dof18musc: subject01.osim, its IK motion (6 Hz filter), GRF and
           gait10dof_Reserve_Actuators.xml (PointActuator FX, FY, TorqueActuator MZ, CoordinateActuator
           reserves); the pipeline has no SO setup, so this one is written here; criterion 1e-10.
  g2354    Pipelines/Gait2354_Simbody: subject01_Setup_Analyze.xml's model, force set
           (gait2354_CMC_Actuators.xml), external loads and time range, with its analyses replaced by
           StaticOptimization (the shipped Analyze setups run Kinematics/Actuation/BodyKinematics on CMC
           states) and the IK coordinates as input; criterion 1e-10.
  g10_tol4, g2354_tol4: the same SO setups at OpenSim's default criterion 1e-4.
  g10_nophys: g10 at 1e-4 with use_muscle_physiology = false (muscle force = activation * Fmax).

Run with `pip install opensim==4.6`:  python3 scripts/make_gait_so_reference.py [jrl] [g10] [g2354]
"""
import os
import re
import shutil
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
out_dir = os.path.join(repo, "crates", "sinew-analyses", "tests", "data", "gait_so")
models = os.path.join(repo, "testdata", "opensim-models")
# Paths inside the written setups are relative to out_dir, so OpenSim (which resolves them against the
# setup's folder) and sinew read the same files.
REL = os.path.relpath(models, out_dir)


def rel(*parts):
    return os.path.join(REL, *parts)


def set_tag(xml, tag, value, count=1):
    new, n = re.subn(r"<%s>[^<]*</%s>|<%s\s*/>" % (tag, tag, tag), "<%s>%s</%s>" % (tag, value, tag), xml)
    if n != count:
        raise SystemExit("expected %d <%s> elements, found %d" % (count, tag, n))
    return new


def so_block(step_interval, tol, physiology="true"):
    return """<StaticOptimization name="StaticOptimization">
					<on>true</on>
					<start_time>-Inf</start_time>
					<end_time>Inf</end_time>
					<step_interval>%d</step_interval>
					<in_degrees>true</in_degrees>
					<use_model_force_set>true</use_model_force_set>
					<activation_exponent>2</activation_exponent>
					<use_muscle_physiology>%s</use_muscle_physiology>
					<optimizer_convergence_criterion>%g</optimizer_convergence_criterion>
					<optimizer_max_iterations>3000</optimizer_max_iterations>
				</StaticOptimization>""" % (step_interval, physiology, tol)


def jr_block(step_interval, forces_file):
    return """<JointReaction name="JointReaction">
					<on>true</on>
					<start_time>-Inf</start_time>
					<end_time>Inf</end_time>
					<step_interval>%d</step_interval>
					<in_degrees>true</in_degrees>
					<forces_file>%s</forces_file>
					<joint_names>ALL</joint_names>
					<apply_on_bodies>child</apply_on_bodies>
					<express_in_frame>ground</express_in_frame>
				</JointReaction>""" % (step_interval, forces_file)


def analyze_setup(name, model, force_sets, loads, coords, lowpass, t0, t1, analysis):
    return """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<AnalyzeTool name="%s">
		<model_file>%s</model_file>
		<replace_force_set>false</replace_force_set>
		<force_set_files>%s</force_set_files>
		<results_directory>out</results_directory>
		<output_precision>12</output_precision>
		<initial_time>%r</initial_time>
		<final_time>%r</final_time>
		<solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
		<AnalysisSet name="Analyses">
			<objects>
				%s
			</objects>
			<groups />
		</AnalysisSet>
		<ControllerSet name="Controllers">
			<objects />
			<groups />
		</ControllerSet>
		<external_loads_file>%s</external_loads_file>
		<states_file />
		<coordinates_file>%s</coordinates_file>
		<speeds_file />
		<lowpass_cutoff_frequency_for_coordinates>%r</lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
""" % (name, model, force_sets, t0, t1, analysis, loads, coords, lowpass)


FRAME = re.compile(r"time = (\S+) Performance = (\S+) Constraint violation = (\S+)")


def write_frame_status(case, log):
    """<case>_opensim_frames.sto: per SO frame OpenSim's logged objective ("Performance"), constraint
    violation and whether IPOPT failed there ("OPTIMIZATION FAILED": OpenSim then writes the last
    iterate)."""
    rows, failed = [], False
    for line in open(log):
        if "OPTIMIZATION FAILED" in line:
            failed = True
        m = FRAME.search(line)
        if m:
            rows.append((float(m.group(1)), float(m.group(2)), float(m.group(3)), 1 if failed else 0))
            failed = False
    with open(os.path.join(out_dir, case + "_opensim_frames.sto"), "w") as f:
        f.write("OpenSim SO frames\nversion=1\nnRows=%d\nnColumns=4\ninDegrees=no\nendheader\n" % len(rows))
        f.write("time\tperformance\tconstraint_violation\tfailed\n")
        for r in rows:
            f.write("%.12f\t%.12f\t%.6e\t%d\n" % r)
    print("  %s: %d frames, %d failed" % (case, len(rows), sum(r[3] for r in rows)))


def run(case, xml):
    """Writes <case>_setup.xml, runs it with OpenSim in a scratch results folder, keeps the outputs."""
    import opensim as osim
    setup = os.path.join(out_dir, case + "_setup.xml")
    open(setup, "w").write(xml)
    with tempfile.TemporaryDirectory() as work:
        log = os.path.join(work, "opensim.log")
        osim.Logger.setLevelString("info")
        osim.Logger.removeFileSink()
        osim.Logger.addFileSink(log)
        cwd = os.getcwd()
        os.chdir(out_dir)
        try:
            tool = osim.AnalyzeTool(os.path.basename(setup))
            tool.setResultsDir(work)
            clock = time.time()
            tool.run()
            print("%s: OpenSim %.1f s" % (case, time.time() - clock))
        finally:
            os.chdir(cwd)
            osim.Logger.removeFileSink()
        if not case.endswith("_jr"):
            write_frame_status(case, log)
        for f in sorted(os.listdir(work)):
            if f.endswith(".sto"):
                shutil.copy(os.path.join(work, f), os.path.join(out_dir, f))
                print("  wrote", f)


def case(name, base, step_interval, tol):
    """The SO run of a case, then JointReaction on OpenSim's SO forces (same setup otherwise).
    At 1e-10 IPOPT fails ("Restoration failed") on every frame of g10 and g2354 and OpenSim writes
    its last iterates, so those cases also run at OpenSim's default 1e-4 (<case>_tol4), where
    every frame converges."""
    run(name, base % so_block(step_interval, tol))
    if tol < 1e-4:
        run(name + "_tol4", (base % so_block(step_interval, 1e-4)).replace('name="%s"' % name, 'name="%s_tol4"' % name))
    jr = base % jr_block(step_interval, "%s_StaticOptimization_force.sto" % name)
    run(name + "_jr", jr.replace('name="%s"' % name, 'name="%s_jr"' % name))


def jrl():
    d = ("Tutorials", "Estimating_Joint_Reaction_Loads")
    case("jrl", analyze_setup(
        "jrl", rel(*d, "subject01_simbody_adjusted_StaticOp.osim"), rel(*d, "gait2392_SO_weak_Residual_Actuators.xml"),
        rel(*d, "foot_floor_loads.xml"), rel(*d, "subject01_walk1_Kinematics.sto"), -1.0, 0.5, 0.8, "%s"), 10, 1e-4)


def g10():
    d = ("Pipelines", "Gait10dof18musc")
    base = analyze_setup(
        "g10", rel(*d, "OutputReference", "subject01.osim"), rel(*d, "gait10dof_Reserve_Actuators.xml"),
        rel(*d, "ExperimentalData", "subject01_walk_grf.xml"), rel(*d, "OutputReference", "IK", "subject01_walk_IK.mot"),
        6.0, 0.6, 1.4, "%s")
    case("g10", base, 1, 1e-10)
    nophys = base % so_block(1, 1e-4, physiology="false")
    run("g10_nophys", nophys.replace('name="g10"', 'name="g10_nophys"'))


def g2354():
    d = ("Pipelines", "Gait2354_Simbody")
    case("g2354", analyze_setup(
        "g2354", rel(*d, "OutputReference", "subject01_simbody_adjusted.osim"), rel(*d, "gait2354_CMC_Actuators.xml"),
        rel(*d, "subject01_walk1_grf.xml"), rel(*d, "subject01_walk1_ik.mot"), 6.0, 0.8, 1.18, "%s"), 1, 1e-10)


def main():
    os.makedirs(out_dir, exist_ok=True)
    what = sys.argv[1:] or ["g10", "g2354", "jrl"]
    for w in what:
        {"jrl": jrl, "g10": g10, "g2354": g2354}[w]()
    # OpenSim's default log file, written into the folder the tool ran in.
    stray = os.path.join(out_dir, "opensim.log")
    if os.path.exists(stray):
        os.remove(stray)


if __name__ == "__main__":
    main()
