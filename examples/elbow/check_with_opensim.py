#!/usr/bin/env python3
"""Checks elbow.osim with OpenSim itself (needs ``pip install opensim==4.6``).

    python3 examples/elbow/check_with_opensim.py

1. loads the model and sweeps elbow_flexion over 0..150 deg in 1 deg steps,
   printing (every 10 deg) each
   muscle's MTU length, L - lts, OpenSim's fibre length (both normalised by l0)
   and moment arm (computeMomentArm);
2. runs StaticOptimization through an AnalyzeTool on elbow_flexion.mot and
   reports the largest activation and any frame whose optimisation failed.

Everything OpenSim writes (setup file, results, opensim.log) goes to a fresh
temporary folder, never into the repository.
"""

import math
import os
import re
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
# OpenSim opens opensim.log in the working folder on import: work in a temp folder.
TMP = tempfile.mkdtemp(prefix="sinew_elbow_check_")
os.chdir(TMP)
import opensim as osim  # noqa: E402

# ... and opens it lazily, possibly while loading a model, when OpenSim has
# changed into the model's folder: pin the log file to the temp folder now.
osim.Logger.removeFileSink()
osim.Logger.addFileSink(os.path.join(TMP, "opensim.log"))

MODEL = os.path.join(HERE, "elbow.osim")
MOTION = os.path.join(HERE, "elbow_flexion.mot")
COORD = "elbow_flexion"
FLEXORS = ("BIClong", "BICshort", "BRA", "BRD")


def sweep(step_deg=1, print_every_deg=10):
    model = osim.Model(MODEL)
    state = model.initSystem()
    coord = model.getCoordinateSet().get(COORD)
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    names = [m.getName() for m in muscles]
    table = {n: [] for n in names}
    angles = list(range(0, 151, step_deg))
    worst_fd = [0.0]
    for deg in angles:
        coord.setValue(state, math.radians(deg))
        model.realizePosition(state)
        model.equilibrateMuscles(state)
        model.realizePosition(state)
        for m in muscles:
            L = m.getLength(state)
            l0 = m.getOptimalFiberLength()
            lts = m.getTendonSlackLength()
            lf = m.getFiberLength(state)
            r = m.computeMomentArm(state, coord)
            table[m.getName()].append((deg, L, (L - lts) / l0, lf / l0, r))
        # moment arm = -dL/dq: compare with a central difference of the length
        # (one-sided at the ends of the range: the coordinate is clamped)
        q, h = math.radians(deg), 1e-5
        qs = (min(q + h, coord.getRangeMax()), max(q - h, coord.getRangeMin()))
        lens = []
        for qq in qs:
            coord.setValue(state, qq)
            model.realizePosition(state)
            lens.append([m.getLength(state) for m in muscles])
        for k, m in enumerate(muscles):
            fd = -(lens[0][k] - lens[1][k]) / (qs[0] - qs[1])
            worst_fd[0] = max(worst_fd[0], abs(fd - table[m.getName()][-1][4]))
    print(f"largest |computeMomentArm + dL/dq| over the sweep: {worst_fd[0]:.2e} m")
    ok = worst_fd[0] < 1e-5
    print("angle  " + "  ".join(f"{n:>24}" for n in names))
    print("[deg]  " + "  ".join(f"{'L[m] lf/l0 r[cm]':>24}" for _ in names))
    for i, deg in enumerate(angles):
        if deg % print_every_deg:
            continue
        cells = []
        for n in names:
            _, L, _, lfn, r = table[n][i]
            cells.append(f"{L:8.4f} {lfn:6.3f} {100 * r:7.3f}")
        print(f"{deg:5d}  " + "  ".join(f"{c:>24}" for c in cells))
    print("\nper muscle over 0..150 deg: moment arm [cm] min..max, (L-lts)/l0 and lf/l0 min..max")
    for n in names:
        rs = [row[4] for row in table[n]]
        dl = [row[2] for row in table[n]]
        lf = [row[3] for row in table[n]]
        sign_ok = all(r > 0 for r in rs) if n in FLEXORS else all(r < 0 for r in rs)
        range_ok = min(lf) >= 0.5 and max(lf) <= 1.6
        ok &= sign_ok and range_ok
        print(
            f"  {n:<9} r {100 * min(rs):6.2f} .. {100 * max(rs):6.2f}   (L-lts)/l0 {min(dl):5.3f} .. {max(dl):5.3f}"
            f"   lf/l0 {min(lf):5.3f} .. {max(lf):5.3f}   sign {'ok' if sign_ok else 'WRONG'}  length {'ok' if range_ok else 'OUT OF 0.5..1.6'}"
        )
    return ok


SETUP = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <AnalyzeTool name="elbow_so">
    <model_file>{model}</model_file>
    <replace_force_set>false</replace_force_set>
    <force_set_files />
    <results_directory>{results}</results_directory>
    <output_precision>10</output_precision>
    <initial_time>{t0}</initial_time>
    <final_time>{t1}</final_time>
    <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
    <AnalysisSet name="Analyses">
      <objects>
        <StaticOptimization name="StaticOptimization">
          <on>true</on>
          <start_time>{t0}</start_time>
          <end_time>{t1}</end_time>
          <step_interval>1</step_interval>
          <in_degrees>true</in_degrees>
          <use_model_force_set>true</use_model_force_set>
          <activation_exponent>2</activation_exponent>
          <use_muscle_physiology>true</use_muscle_physiology>
          <optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
          <optimizer_max_iterations>100</optimizer_max_iterations>
        </StaticOptimization>
      </objects>
      <groups />
    </AnalysisSet>
    <ControllerSet name="Controllers"><objects /><groups /></ControllerSet>
    <external_loads_file />
    <states_file />
    <coordinates_file>{motion}</coordinates_file>
    <speeds_file />
    <lowpass_cutoff_frequency_for_coordinates>-1</lowpass_cutoff_frequency_for_coordinates>
  </AnalyzeTool>
</OpenSimDocument>
"""


def static_optimization():
    tmp = TMP
    results = os.path.join(tmp, "results")
    os.makedirs(results)
    mot = osim.Storage(MOTION)
    t0, t1 = mot.getFirstTime(), mot.getLastTime()
    setup = os.path.join(tmp, "so_setup.xml")
    with open(setup, "w") as f:
        f.write(SETUP.format(model=MODEL, results=results, motion=MOTION, t0=t0, t1=t1))
    # OpenSim prints one line per frame; send the C++ stdout to a file meanwhile.
    console = os.path.join(tmp, "so_console.log")
    sys.stdout.flush()
    saved = os.dup(1)
    with open(console, "w") as f:
        os.dup2(f.fileno(), 1)
        try:
            tool = osim.AnalyzeTool(setup)
            tool.run()
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
    act_file = [f for f in os.listdir(results) if f.endswith("_activation.sto")][0]
    act = osim.TimeSeriesTable(os.path.join(results, act_file))
    labels = list(act.getColumnLabels())
    muscles = [l for l in labels if not l.endswith("reserve")]
    nrows = act.getNumRows()
    max_a, max_at = 0.0, None
    per_muscle = {}
    for j, l in enumerate(labels):
        col = act.getDependentColumnAtIndex(j)
        vals = [col[i] for i in range(nrows)]
        per_muscle[l] = max(vals)
        if l in muscles and max(vals) > max_a:
            max_a = max(vals)
            max_at = l
    log = ""
    for name in ("so_console.log", "opensim.log"):
        p = os.path.join(tmp, name)
        if os.path.exists(p):
            with open(p) as f:
                log += f.read()
    failed_lines = sorted({ln for ln in log.splitlines() if re.search(r"(?i)fail|converge|could not|too weak|error", ln)})
    with open(console) as f:
        violations = [float(v) for v in re.findall(r"Constraint violation = (\S+)", f.read())]
    print(f"\nStaticOptimization on {os.path.basename(MOTION)}: {nrows} frames ({t0:g}..{t1:g} s), results in {results}")
    print("  max activation per muscle: " + ", ".join(f"{l} {per_muscle[l]:.4f}" for l in labels))
    print(f"  overall max activation {max_a:.4f} ({max_at})")
    if violations:
        print(f"  frames reported by the optimizer: {len(violations)}; largest constraint violation {max(violations):.2e} N m")
    failed_times = sorted({float(t) for t in re.findall(r"could not find a solution at time = ([-+0-9.eE]+?)\.?\s*$", log, re.M)})
    print(f"  frames where the optimizer failed: {len(failed_times)}" + (f" (t = {failed_times[0]:g} .. {failed_times[-1]:g} s)" if failed_times else ""))
    print(f"  log lines mentioning failure/convergence/errors: {len(failed_lines)}")
    for ln in failed_lines[:10]:
        print("    " + ln)
    return nrows, max_a, max(len(failed_times), len(failed_lines))


def main():
    ok = sweep()
    nrows, max_a, nfail = static_optimization()
    expected = sum(1 for line in open(MOTION) if re.match(r"^\d", line))
    print(f"\nframes in the activation file {nrows} of {expected}; failures reported {nfail}")
    ok &= nrows == expected and nfail == 0 and max_a < 1.0
    print("CHECK", "PASSED" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
