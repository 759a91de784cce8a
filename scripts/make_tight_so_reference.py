"""OpenSim 4.6 static optimization run to a tight IPOPT tolerance, as a reference for the exact optimum.

The shipped references (testdata/opensim-reference) were made with OpenSim's default
optimizer_convergence_criterion 1e-4, where IPOPT stops a few 1e-3 of activation away from the optimum.
This script reruns the same setups with the criterion at 1e-10 (and up to 3000 iterations), everything
else unchanged, and writes the activations and forces to crates/sinew-analyses/tests/data/so_tight/:

  arm26_<variant>_<run>_activation.sto / _force.sto   variant: deprecated, thelen2003, millard
                                                     run: setup (0.25-0.75 s), full (0-1 s), bounds
  tsm_nodevice_activation.sto / _force.sto            thorax-locked thoracoscapular flexion, 0-4 s

The arm26 variants rename Thelen2003Muscle as OpenSim's testStaticOptimization does (one subprocess per
variant, since renameType cannot be undone); thelen2003 uses the minimum-activation-0.01 copies of the
models, as the reference scripts do.  Run with `pip install opensim==4.6`:
    python3 scripts/make_tight_so_reference.py [arm26|tsm]
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
shared = os.path.join(repo, "testdata")  # the repository's test data (testdata/PROVENANCE.tsv)
ref = os.path.join(shared, "opensim-reference")
out_dir = os.path.join(repo, "crates", "sinew-analyses", "tests", "data", "so_tight")
TOL = 1e-10
MAX_ITER = 3000
VARIANT_CLASS = {"deprecated": "Thelen2003Muscle_Deprecated", "thelen2003": "Thelen2003Muscle",
                 "millard": "Millard2012EquilibriumMuscle"}


def minact_copy(src, dst_dir):
    """arm26 with minimum_activation and min_control raised to 0.01 (OpenSim 4.6's Thelen2003Muscle)."""
    txt = open(src).read()
    txt = re.sub(r"<minimum_activation>\s*[-0-9.eE+]+\s*</minimum_activation>",
                 "<minimum_activation>0.01</minimum_activation>", txt)
    txt = re.sub(r"<min_control>\s*([-0-9.eE+]+)\s*</min_control>",
                 lambda m: "<min_control>%r</min_control>" % max(float(m.group(1)), 0.01), txt)
    dst = os.path.join(dst_dir, os.path.basename(src))
    open(dst, "w").write(txt)
    return dst


def run_tool(osim, setup, model_file, ti, tf, work, name):
    tool = osim.AnalyzeTool(setup, False)
    model = osim.Model(model_file)
    aset = tool.updAnalysisSet()
    for i in range(aset.getSize()):
        a = aset.get(i)
        a.setOn(a.getName() == "StaticOptimization")
        if a.getName() == "StaticOptimization":
            so = osim.StaticOptimization.safeDownCast(a)
            so.setConvergenceCriterion(TOL)
            so.setMaxIterations(MAX_ITER)
    tool.setModel(model)
    tool.setLoadModelAndInput(True)
    tool.setResultsDir(work)
    tool.setName(name)
    if ti is not None:
        tool.setInitialTime(ti)
        tool.setFinalTime(tf)
    tool.run()
    for kind in ("activation", "force"):
        shutil.copy(os.path.join(work, name + "_StaticOptimization_%s.sto" % kind),
                    os.path.join(out_dir, "%s_%s.sto" % (name, kind)))


def arm26_variant(v):
    import opensim as osim
    osim.Logger.setLevelString("error")
    if v != "thelen2003":
        osim.OpenSimObject.renameType("Thelen2003Muscle", VARIANT_CLASS[v])
    d = os.path.join(ref, "arm26")
    with tempfile.TemporaryDirectory() as work:
        runs = [("setup", "arm26_Setup_StaticOptimization.xml", "arm26.osim", None, None),
                ("full", "arm26_Setup_StaticOptimization.xml", "arm26.osim", 0.0, 1.0),
                ("bounds", "arm26_bounds_Setup_StaticOptimization.xml", "arm26_bounds.osim", None, None)]
        for run, setup, model, ti, tf in runs:
            mf = os.path.join(d, model)
            if v == "thelen2003":
                mf = minact_copy(mf, work)
            run_tool(osim, os.path.join(d, setup), mf, ti, tf, work, "arm26_%s_%s" % (v, run))


def tsm():
    import opensim as osim
    osim.Logger.setLevelString("error")
    d = os.path.join(ref, "thoracoscapular")
    with tempfile.TemporaryDirectory() as work:
        run_tool(osim, os.path.join(d, "setups", "so_nodevice_Setup_SO.xml"),
                 os.path.join(d, "tsm_thoraxlocked.osim"), None, None, work, "tsm_nodevice")


def main():
    os.makedirs(out_dir, exist_ok=True)
    if len(sys.argv) > 2 and sys.argv[1] == "--variant":
        arm26_variant(sys.argv[2])
        return
    what = sys.argv[1:] or ["arm26", "tsm"]
    if "arm26" in what:
        for v in VARIANT_CLASS:
            subprocess.run([sys.executable, os.path.abspath(__file__), "--variant", v], check=True)
    if "tsm" in what:
        tsm()


if __name__ == "__main__":
    main()
