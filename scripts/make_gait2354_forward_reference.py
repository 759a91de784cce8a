"""OpenSim 4.6 ForwardTool on gait2354's shipped setup (Pipelines/Gait2354_Simbody/subject01_Setup_Forward.xml),
staged unmodified in a temporary folder as 4.6 needs it: the setup, its model under the name the setup
gives (`.osubject01_simbody_adjusted.osim`, a typo of OutputReference/subject01_simbody_adjusted.osim),
gait2354_CMC_Actuators.xml (force_set_files), subject01_walk1_grf.xml and .mot (external_loads_file),
OutputReference/ResultsCMC/subject01_walk1_states.sto and subject01_walk1_controls.xml (states_file and
the ControlSetController's controls_file).

Runs (written to crates/sinew-simulation/tests/data/gait2354_forward/):
- setup_accuracy: the setup as shipped (accuracy 5e-5, minimum step 1e-5 s), final_time FINAL_TIME;
- tight: the same with integrator_error_tolerance 1e-9 and minimum step 1e-12 s;
- tighter: 1e-11, minimum step 1e-14 s, up to 300000 steps. At 5e-5 OpenSim's own states end 9% of
  a range away from the converged ones (the setup's minimum step accepts inaccurate steps), at
  1e-9 about 1e-6: the 1e-11 run is what sinew's conformance test compares with.
Each writes <run>_states.sto (the ForwardTool's states at about MAX_ROWS of its accepted steps, 12
significant digits; the header gives the final time and OpenSim's wall time). The whole setup
(0.83 to 1.08 s) takes OpenSim a few seconds at 1e-9, so FINAL_TIME is the setup's.

Run with `pip install opensim==4.6`:  python3 scripts/make_gait2354_forward_reference.py
"""
import os
import shutil
import sys
import tempfile
import time

import opensim as osim

osim.Logger.setLevelString("error")
osim.Logger.setLevel(osim.Logger.Level_Error)
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
pipe = os.path.join(repo, "testdata", "opensim-models", "Pipelines", "Gait2354_Simbody")
out_dir = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "gait2354_forward")
FINAL_TIME = float(sys.argv[1]) if len(sys.argv) > 1 else 1.08
# Rows kept (every accepted step is a row of the ForwardTool's output): about this many,
# evenly by index, the first and last included.
MAX_ROWS = 120


def stage(tmp):
    shutil.copy(os.path.join(pipe, "subject01_Setup_Forward.xml"), tmp)
    shutil.copy(os.path.join(pipe, "OutputReference", "subject01_simbody_adjusted.osim"), os.path.join(tmp, ".osubject01_simbody_adjusted.osim"))
    for f in ["gait2354_CMC_Actuators.xml", "subject01_walk1_grf.xml", "subject01_walk1_grf.mot"]:
        shutil.copy(os.path.join(pipe, f), tmp)
    os.makedirs(os.path.join(tmp, "ResultsCMC"))
    for f in ["subject01_walk1_states.sto", "subject01_walk1_controls.xml"]:
        shutil.copy(os.path.join(pipe, "OutputReference", "ResultsCMC", f), os.path.join(tmp, "ResultsCMC"))
    return os.path.join(tmp, "subject01_Setup_Forward.xml")


def run(name, accuracy=None, min_step=None, max_steps=None):
    tmp = tempfile.mkdtemp(prefix="gait2354_forward_")
    setup = stage(tmp)
    cwd = os.getcwd()
    os.chdir(tmp)
    try:
        tool = osim.ForwardTool(setup)
        tool.setFinalTime(FINAL_TIME)
        if accuracy is not None:
            tool.setErrorTolerance(accuracy)
        if min_step is not None:
            tool.setMinDT(min_step)
        if max_steps is not None:
            tool.setMaximumNumberOfSteps(max_steps)
        t0 = time.time()
        ok = tool.run()
        wall = time.time() - t0
    finally:
        os.chdir(cwd)
    src = os.path.join(tmp, "ResultsForward", "subject01_walk1_states.sto")
    table = osim.TimeSeriesTable(src)
    labels = list(table.getColumnLabels())
    times = list(table.getIndependentColumn())
    step = max(1, (len(times) + MAX_ROWS - 1) // MAX_ROWS)
    keep = sorted(set(list(range(0, len(times), step)) + [len(times) - 1]))
    os.makedirs(out_dir, exist_ok=True)
    out = os.path.join(out_dir, "%s_states.sto" % name)
    with open(out, "w") as f:
        f.write("%s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\nfinal_time=%g\nwall_s=%.3f\nendheader\n"
                % (name, len(keep), len(labels) + 1, FINAL_TIME, wall))
        f.write("\t".join(["time"] + labels) + "\n")
        for i in keep:
            row = table.getRowAtIndex(i)
            f.write("\t".join(["%.12g" % times[i]] + ["%.12g" % row[j] for j in range(len(labels))]) + "\n")
    print(name, "ok" if ok else "FAILED", "rows", len(times), "wall %.2f s" % wall, "->", out)
    shutil.rmtree(tmp, ignore_errors=True)


run("setup_accuracy")
run("tight", accuracy=1e-9, min_step=1e-12)
run("tighter", accuracy=1e-11, min_step=1e-14, max_steps=300000)
