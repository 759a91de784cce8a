#!/usr/bin/env python3
"""OpenSim 4.6 InverseKinematicsTool runs of the pipelines' IK setups, for conformance_ik.rs.

The cases are listed in `crates/sinew-analyses/tests/data/ik/cases.tsv` (shared with the test):
the setup, the model staged under the setup's `model_file` name (the Hamner setup names
`subject01_registered.osim`, which opensim-models does not ship; the registered model of the
subject whose running trial it reads, `outputReference/subject02_registered.osim`, is staged in
its place), and the stride of the rows kept. The setup, its marker file and the model are copied
into a temporary folder and the tool is run from there twice:

* `own`: the setup's own accuracy;
* `tight`: accuracy 1e-8 (the accuracy the issue's must-show names);
* `converged`: accuracy 1e-12. OpenSim's LBFGS at 1e-8 still stops early along flat directions
  (leg39's knee: 8e-5 rad from the limit OpenSim reaches at 1e-12 and 1e-14), so this run is
  the converged reference.

Only `results_directory` (created first: 4.6 writes the motion before creating it) and
`output_motion_file` are changed, plus `report_errors` and `report_marker_locations` set true.
Written to `crates/sinew-analyses/tests/data/ik/`: `<case>_<run>.mot`, `<case>_<run>_ik_marker_errors.sto`,
`<case>_<run>_ik_model_marker_locations.sto` (converged only), rows subsampled by the stride and
numbers written with 10 significant digits. `facts.tsv` records what the quirk checks found.

Usage: python3 scripts/make_ik_reference.py   (needs `pip install opensim==4.6`)
"""
import os
import shutil
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import opensim

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "testdata" / "opensim-models"
OUT = ROOT / "crates" / "sinew-analyses" / "tests" / "data" / "ik"


def read_cases():
    cases = []
    for line in (OUT / "cases.tsv").read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        case, setup, model, stride = line.split("\t")
        cases.append((case, setup, model, int(stride)))
    return cases


def rewrite(src: Path, dst: Path, stride: int, max_cols=None):
    """Copies an OpenSim .mot/.sto keeping every `stride`-th data row, 10 significant digits."""
    lines = src.read_text().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
    header = lines[: end + 1]
    labels = lines[end + 1]
    rows = [l for l in lines[end + 2 :] if l.strip()]
    kept = rows[::stride]
    out = []
    for h in header:
        if h.startswith("nRows="):
            h = f"nRows={len(kept)}"
        out.append(h)
    out.append(labels)
    for r in kept:
        out.append("\t".join(f"{float(v):.10g}" for v in r.split()))
    dst.write_text("\n".join(out) + "\n")


def run(case, setup_rel, model_rel, stride, run_name, accuracy):
    setup_src = MODELS / setup_rel
    root = ET.parse(setup_src).getroot()
    tool_el = root.find("InverseKinematicsTool")
    model_name = tool_el.findtext("model_file").strip()
    marker_name = tool_el.findtext("marker_file").strip()
    name = tool_el.get("name")
    with tempfile.TemporaryDirectory() as d:
        stage = Path(d)
        shutil.copyfile(setup_src, stage / "setup.xml")
        shutil.copyfile(MODELS / model_rel, stage / model_name)
        shutil.copyfile(setup_src.parent / marker_name, stage / marker_name)
        (stage / "results").mkdir()
        cwd = os.getcwd()
        os.chdir(stage)
        try:
            tool = opensim.InverseKinematicsTool(str(stage / "setup.xml"))
            tool.setResultsDir("results")
            tool.setOutputMotionFileName(str(stage / "results" / "out.mot"))
            if accuracy is not None:
                tool.set_accuracy(accuracy)
            tool.set_report_errors(True)
            tool.set_report_marker_locations(run_name == "converged")
            t0 = time.perf_counter()
            if not tool.run():
                sys.exit(f"{case}: InverseKinematicsTool failed")
            dt = time.perf_counter() - t0
        finally:
            os.chdir(cwd)
        rewrite(stage / "results" / "out.mot", OUT / f"{case}_{run_name}.mot", stride)
        rewrite(stage / "results" / f"{name}_ik_marker_errors.sto", OUT / f"{case}_{run_name}_ik_marker_errors.sto", stride)
        if run_name == "converged":
            rewrite(stage / "results" / f"{name}_ik_model_marker_locations.sto", OUT / f"{case}_{run_name}_ik_model_marker_locations.sto", stride)
        print(f"{case} {run_name}: {dt:.2f} s")


def empty_time_range_check():
    """Leg39's setup has an empty <time_range/>: which times does 4.6 solve?"""
    out = []
    setup_src = MODELS / "Pipelines/Leg39/leg39_swing_IK_Setup.xml"
    with tempfile.TemporaryDirectory() as d:
        stage = Path(d)
        shutil.copyfile(setup_src, stage / "setup.xml")
        shutil.copyfile(MODELS / "Models/Leg39/leg39.osim", stage / "leg39.osim")
        shutil.copyfile(setup_src.parent / "leg39_swing.trc", stage / "leg39_swing.trc")
        (stage / "results").mkdir()
        cwd = os.getcwd()
        os.chdir(stage)
        try:
            tool = opensim.InverseKinematicsTool(str(stage / "setup.xml"))
            out.append(("empty_time_range_start", tool.get_time_range(0)))
            out.append(("empty_time_range_end", tool.get_time_range(1)))
            tool.setResultsDir("results")
            tool.setOutputMotionFileName(str(stage / "results" / "out.mot"))
            tool.run()
            t = opensim.TimeSeriesTable(str(stage / "results" / "out.mot"))
            times = t.getIndependentColumn()
            out.append(("leg39_first_time_solved", times[0]))
            out.append(("leg39_last_time_solved", times[len(times) - 1]))
            trc = opensim.TimeSeriesTableVec3(str(stage / "leg39_swing.trc"))
            tt = trc.getIndependentColumn()
            out.append(("leg39_trial_last_time", tt[len(tt) - 1]))
        finally:
            os.chdir(cwd)
    (OUT / "facts.tsv").write_text("".join(f"{k}\t{v!r}\n" for k, v in out))
    print(out)


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    # Storage files print 8 decimals by default; 12 keep the references' 10 significant digits.
    opensim.IO.SetPrecision(12)
    only = sys.argv[1:]
    for case, setup, model, stride in read_cases():
        if only and case not in only:
            continue
        run(case, setup, model, stride, "own", None)
        run(case, setup, model, stride, "tight", 1e-8)
        run(case, setup, model, stride, "converged", 1e-12)
    if not only:
        empty_time_range_check()


if __name__ == "__main__":
    main()
