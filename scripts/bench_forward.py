"""Forward-simulation speed: OpenSim 4.6 and sinew on the same model, controls and accuracy.

arm26 (6 Thelen2003 muscles with wrapping, 2 coordinates) and Tug_of_War (2 Thelen2003
muscles without wrapping, 1 coordinate), constant excitations, muscles equilibrated at t = 0,
simulated for T_FINAL seconds with Runge-Kutta-Merson at each accuracy.
OpenSim: Manager.integrate (the ForwardTool's integration, without its file output), timed
around the integration only. sinew: `sinew forward` (release build), its own timing of the
integration (it prints it) and the whole process (model load, output file included).
Prints wall times, the ratio and the real-time factor (simulated / wall seconds).

Then gait2354's ForwardTool setup (staged as OpenSim needs it): OpenSim's ForwardTool.run() against
`sinew run-tool`, at the setup's accuracy and at 1e-9.

Then, at equal state error (`bench_equal_error`): OpenSim 4.6's Manager (Runge-Kutta-Merson at
several accuracies) against sinew's Runge-Kutta-Merson, adaptive semi-implicit ROS2 and fixed-step
ROS2, each integrated to the report times of crates/sinew-simulation/tests/data/forward_sim/
<case>_states.sto (OpenSim 4.6 at accuracy 1e-9, scripts/make_forward_sim_reference.py) and scored
by the largest state error relative to the state's range; the wall time of each at a target error
is interpolated log-log between the settings that bracket it, and the ratios printed.

OpenSim and sinew runs are interleaved (one of each per repeat) and the medians printed, with the
load average before and after, since the machine is shared; the ratio is of the medians.

Run from the repository root after
`cargo build --release -p sinew-cli && cargo build --release -p sinew-simulation --example bench_schemes`:
    python3 scripts/bench_forward.py [speed|equal-error] [--repeats N]
(`speed`: arm26, Tug_of_War and gait2354 only; no argument: all three parts.)
"""
import math
import sys
import os
import re
import subprocess
import tempfile
import time

import opensim as osim

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
models = os.path.join(repo, "testdata", "opensim-models", "Models")
# SINEW_BIN: another sinew binary (e.g. a build of an earlier commit, to compare).
sinew = os.environ.get("SINEW_BIN", os.path.join(repo, "target", "release", "sinew"))
CASES = [
    ("arm26", os.path.join(models, "Arm26", "arm26.osim"),
     {"TRIlong": 0.3, "TRIlat": 0.2, "TRImed": 0.1, "BIClong": 0.6, "BICshort": 0.5, "BRA": 0.4}, "r_elbow_flex"),
    ("Tug_of_War", os.path.join(models, "Tug_of_War", "Tug_of_War.osim"), {"muscle1": 0.8, "muscle2": 0.2}, "block_tz"),
]
T_FINAL = 1.0
REPEATS = 3
if "--repeats" in sys.argv:
    REPEATS = int(sys.argv[sys.argv.index("--repeats") + 1])
    del sys.argv[sys.argv.index("--repeats"):sys.argv.index("--repeats") + 2]


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


class quiet_stdout:
    """Sends the process's stdout (OpenSim's C++ messages) to /dev/null inside the block."""

    def __enter__(self):
        sys.stdout.flush()
        self.saved = os.dup(1)
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.close(null)

    def __exit__(self, *exc):
        sys.stdout.flush()
        os.dup2(self.saved, 1)
        os.close(self.saved)


def opensim_run(model_path, excitations, coord, accuracy):
    model = osim.Model(model_path)
    c = osim.PrescribedController()
    for name, value in excitations.items():
        c.addActuator(model.getActuators().get(name))
        c.prescribeControlForActuator(name, osim.Constant(value))
    model.addController(c)
    s = model.initSystem()
    model.equilibrateMuscles(s)
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(accuracy)
    s.setTime(0.0)
    manager.initialize(s)
    t0 = time.perf_counter()
    s = manager.integrate(T_FINAL)
    dt = time.perf_counter() - t0
    value = model.getCoordinateSet().get(coord).getValue(s)
    return dt, value


def sinew_run(model_path, coord, accuracy, controls, out):
    t0 = time.perf_counter()
    r = subprocess.run([sinew, "forward", "--model", model_path, "--controls", controls, "--t-final", str(T_FINAL),
                        "--accuracy", str(accuracy), "--out", out], capture_output=True, text=True, check=True)
    total = time.perf_counter() - t0
    m = re.search(r"([0-9.]+) s wall", r.stdout)
    steps, evals = re.search(r"\((\d+) steps, (\d+) derivative", r.stdout).groups()
    name = os.path.splitext(os.path.basename(model_path))[0]
    with open([os.path.join(out, f) for f in os.listdir(out) if f.endswith("_states.sto")][0]) as f:
        lines = f.read().strip().splitlines()
    header = lines[[i for i, l in enumerate(lines) if l.strip() == "endheader"][0] + 1].split("\t")
    last = [float(v) for v in lines[-1].split()]
    value = last[[i for i, h in enumerate(header) if h.endswith("/%s/value" % coord)][0]]
    return float(m.group(1)), total, int(steps), value, int(evals)


def main():
    print("%.1f s simulated, constant excitations, median of %d interleaved runs; load %s" % (T_FINAL, REPEATS, os.getloadavg()))
    # us/eval: wall time per derivative evaluation, OpenSim's with sinew's count (the two take
    # the same steps: same Runge-Kutta-Merson and error control; OpenSim records as many rows).
    print("%-11s %-9s %11s %9s %12s %7s %11s %9s %12s %7s %7s %8s %8s" % (
        "model", "accuracy", "OpenSim s", "sinew s", "sinew proc s", "ratio", "OpenSim RTF", "sinew RTF", "final q diff", "steps", "evals",
        "OS us/ev", "s us/ev"))
    for case, model_path, excitations, coord in CASES:
        tmp = tempfile.mkdtemp(prefix="sinew_bench_forward_")
        controls = os.path.join(tmp, "controls.sto")
        names = list(excitations)
        with open(controls, "w") as f:
            f.write("controls\nversion=1\nnRows=2\nnColumns=%d\ninDegrees=no\nendheader\n" % (len(names) + 1))
            f.write("\t".join(["time"] + names) + "\n")
            for t in (0.0, T_FINAL):
                f.write("\t".join([str(t)] + [str(excitations[n]) for n in names]) + "\n")
        out = os.path.join(tmp, "out")
        for acc in (1e-5, 1e-7, 1e-9):
            os_runs, s_runs = [], []
            for _ in range(REPEATS):
                os_runs.append(opensim_run(model_path, excitations, coord, acc))
                s_runs.append(sinew_run(model_path, coord, acc, controls, out))
            o_t = median([r[0] for r in os_runs])
            s_t = median([r[0] for r in s_runs])
            s_p = median([r[1] for r in s_runs])
            ev = s_runs[0][4]
            print("%-11s %-9g %11.4f %9.4f %12.4f %7.1f %11.2f %9.2f %12.2e %7d %7d %8.1f %8.2f" % (
                case, acc, o_t, s_t, s_p, o_t / s_t, T_FINAL / o_t, T_FINAL / s_t, abs(os_runs[0][1] - s_runs[0][3]), s_runs[0][2], ev,
                1e6 * o_t / ev, 1e6 * s_t / ev))
    print("load %s" % (os.getloadavg(),))


PIPE = os.path.join(repo, "testdata", "opensim-models", "Pipelines", "Gait2354_Simbody")


def stage_gait2354(accuracy, min_step):
    """gait2354's shipped ForwardTool setup staged as 4.6 needs it (see
    scripts/make_gait2354_forward_reference.py), accuracy and minimum step replaced."""
    import shutil
    tmp = tempfile.mkdtemp(prefix="sinew_bench_gait2354_")
    os.makedirs(os.path.join(tmp, "ResultsCMC"))
    for f in ["gait2354_CMC_Actuators.xml", "subject01_walk1_grf.xml", "subject01_walk1_grf.mot"]:
        shutil.copy(os.path.join(PIPE, f), tmp)
    shutil.copy(os.path.join(PIPE, "OutputReference", "subject01_simbody_adjusted.osim"), os.path.join(tmp, ".osubject01_simbody_adjusted.osim"))
    for f in ["subject01_walk1_states.sto", "subject01_walk1_controls.xml"]:
        shutil.copy(os.path.join(PIPE, "OutputReference", "ResultsCMC", f), os.path.join(tmp, "ResultsCMC"))
    text = open(os.path.join(PIPE, "subject01_Setup_Forward.xml")).read()
    text = re.sub(r"<integrator_error_tolerance>[^<]*<", "<integrator_error_tolerance>%g<" % accuracy, text)
    text = re.sub(r"<minimum_integrator_step_size>[^<]*<", "<minimum_integrator_step_size>%g<" % min_step, text)
    text = re.sub(r"<maximum_number_of_integrator_steps>[^<]*<", "<maximum_number_of_integrator_steps>300000<", text)
    setup = os.path.join(tmp, "setup.xml")
    open(setup, "w").write(text)
    return tmp, setup


def bench_gait2354():
    """OpenSim 4.6 ForwardTool.run() and `sinew run-tool` (its printed integration time, and the
    whole process) on gait2354's setup (0.83 to 1.08 s), at its accuracy and at 1e-9."""
    print("gait2354 ForwardTool setup (0.25 s simulated: force set, GRF, CMC controls), median of %d interleaved runs; load %s" % (REPEATS, os.getloadavg()))
    print("%-22s %11s %9s %12s %7s %11s %9s" % ("accuracy, min step", "OpenSim s", "sinew s", "sinew proc s", "ratio", "OpenSim RTF", "sinew RTF"))
    for acc, hmin in ((5e-5, 1e-5), (1e-9, 1e-12)):
        runs_o, runs_s, runs_p = [], [], []
        for _ in range(REPEATS):
            tmp, setup = stage_gait2354(acc, hmin)
            cwd = os.getcwd()
            os.chdir(tmp)
            try:
                with quiet_stdout():
                    tool = osim.ForwardTool(setup)
                    t0 = time.perf_counter()
                    tool.run()
                    runs_o.append(time.perf_counter() - t0)
            finally:
                os.chdir(cwd)
            t0 = time.perf_counter()
            r = subprocess.run([sinew, "run-tool", setup, "--out", os.path.join(tmp, "sinew")], capture_output=True, text=True, check=True)
            runs_p.append(time.perf_counter() - t0)
            runs_s.append(float(re.search(r"([0-9.]+) s wall", r.stdout).group(1)))
            steps = re.search(r"\((\d+) steps, (\d+) derivative", r.stdout).groups()
        best_o, best_s, best_p = median(runs_o), median(runs_s), median(runs_p)
        ev = int(steps[1])
        print("%-22s %11.4f %9.4f %12.4f %7.1f %11.3f %9.3f  %s steps, %s evaluations, us/evaluation OpenSim %.1f sinew %.2f" % (
            "%g, %g" % (acc, hmin), best_o, best_s, best_p, best_o / best_s, 0.25 / best_o, 0.25 / best_s, steps[0], steps[1],
            1e6 * best_o / ev, 1e6 * best_s / ev))
    print("load %s" % (os.getloadavg(),))


REF = os.path.join(repo, "crates", "sinew-simulation", "tests", "data", "forward_sim")
BENCH = os.path.join(repo, "target", "release", "examples", "bench_schemes")
EQUAL_CASES = [
    ("tug_of_war", os.path.join(models, "Tug_of_War", "Tug_of_War.osim"), {"muscle1": 0.8, "muscle2": 0.2}),
    ("tug_of_war_millard", os.path.join(models, "Tug_of_War", "Tug_of_War_Millard.osim"), {"LeftMuscle": 0.8, "RightMuscle": 0.2}),
    ("arm26", os.path.join(models, "Arm26", "arm26.osim"),
     {"TRIlong": 0.3, "TRIlat": 0.2, "TRImed": 0.1, "BIClong": 0.6, "BICshort": 0.5, "BRA": 0.4}),
]


def read_reference(case):
    lines = open(os.path.join(REF, case + "_states.sto")).read().strip().splitlines()
    k = [i for i, l in enumerate(lines) if l.strip() == "endheader"][0]
    header = lines[k + 1].split("\t")
    rows = [[float(v) for v in l.split()] for l in lines[k + 2:]]
    cols = {h: [r[j] for r in rows] for j, h in enumerate(header)}
    return cols["time"], {h: c for h, c in cols.items() if h != "time"}


def opensim_error(model_path, excitations, accuracy, times, ref):
    """OpenSim 4.6 Manager at `accuracy`, integrated to each report time (best of REPEATS)."""
    best, err = float("inf"), 0.0
    for _ in range(REPEATS):
        model = osim.Model(model_path)
        c = osim.PrescribedController()
        for name, value in excitations.items():
            c.addActuator(model.getActuators().get(name))
            c.prescribeControlForActuator(name, osim.Constant(value))
        model.addController(c)
        s = model.initSystem()
        model.equilibrateMuscles(s)
        names = [n for n in ref]
        manager = osim.Manager(model)
        manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
        manager.setIntegratorAccuracy(accuracy)
        s.setTime(0.0)
        manager.initialize(s)
        values = []
        t0 = time.perf_counter()
        for t in times[1:]:
            s = manager.integrate(t)
            values.append([model.getStateVariableValue(s, n) for n in names])
        best = min(best, time.perf_counter() - t0)
        err = 0.0
        for j, n in enumerate(names):
            col = ref[n]
            rng = max(max(col) - min(col), 1e-3)
            for row, v in enumerate(values):
                err = max(err, abs(v[j] - col[row + 1]) / rng)
    return err, best


def sinew_error(model_path, case, excitations, scheme, setting):
    r = subprocess.run([BENCH, model_path, os.path.join(REF, case + "_states.sto"), scheme, repr(setting)] +
                       ["%s=%r" % kv for kv in excitations.items()], capture_output=True, text=True)
    if r.returncode != 0:
        return None
    m = re.search(r"error (\S+) evaluations (\d+) wall_s (\S+)", r.stdout)
    return float(m.group(1)), float(m.group(3)), int(m.group(2))


def wall_at(points, target):
    """Wall time at state error `target`, log-log interpolated between the cheapest setting
    reaching it and the dearest missing it; None if no setting reaches it."""
    ok = [p for p in points if p[0] <= target]
    if not ok:
        return None
    a = min(ok, key=lambda p: p[1])
    worse = [p for p in points if p[0] > target and p[1] < a[1]]
    if not worse:
        return a[1]
    b = max(worse, key=lambda p: p[1])
    f = (math.log(target) - math.log(a[0])) / (math.log(b[0]) - math.log(a[0]))
    return math.exp(math.log(a[1]) + f * (math.log(b[1]) - math.log(a[1])))


def bench_equal_error():
    print("Equal state error (max error / state range against OpenSim 4.6 at 1e-9), 0.5 s, best of %d; load %s" % (REPEATS, os.getloadavg()))
    targets = (1e-2, 1e-3, 1e-4)
    for case, model_path, excitations in EQUAL_CASES:
        times, ref = read_reference(case)
        runs = {"OpenSim RKM": [], "sinew RKM": [], "sinew ROS2 adaptive": [], "sinew ROS2 fixed": []}
        for acc in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6):
            e, w = opensim_error(model_path, excitations, acc, times, ref)
            runs["OpenSim RKM"].append((e, w, "acc %g" % acc))
        for scheme, key, settings in (("rkm", "sinew RKM", (1e-2, 1e-3, 1e-4, 1e-5, 1e-6)),
                                      ("ros2", "sinew ROS2 adaptive", (1e-2, 1e-3, 1e-4, 1e-5, 1e-6)),
                                      ("ros2-fixed", "sinew ROS2 fixed", (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4))):
            for v in settings:
                r = sinew_error(model_path, case, excitations, scheme, v)
                if r is not None:
                    runs[key].append((r[0], r[1], "%g (%d evals)" % (v, r[2])))
        print("%s:" % case)
        for key, pts in runs.items():
            print("  %-20s " % key + "; ".join("%s: err %.2e, %.5f s" % (p[2], p[0], p[1]) for p in pts))
        for target in targets:
            w = {k: wall_at(v, target) for k, v in runs.items()}
            fmt = lambda x: "n/a" if x is None else "%.5f s" % x
            ratio = lambda a, b: "n/a" if (w[a] is None or w[b] is None) else "%.1fx" % (w[a] / w[b])
            print("  at error %g: %s; ROS2 adaptive vs sinew RKM %s, vs OpenSim %s; ROS2 fixed vs sinew RKM %s, vs OpenSim %s; sinew RKM vs OpenSim %s" % (
                target, ", ".join("%s %s" % (k, fmt(x)) for k, x in w.items()),
                ratio("sinew RKM", "sinew ROS2 adaptive"), ratio("OpenSim RKM", "sinew ROS2 adaptive"),
                ratio("sinew RKM", "sinew ROS2 fixed"), ratio("OpenSim RKM", "sinew ROS2 fixed"), ratio("OpenSim RKM", "sinew RKM")))


if __name__ == "__main__":
    if sys.argv[1:] == ["equal-error"]:
        bench_equal_error()
    elif sys.argv[1:] == ["speed"]:
        main()
        bench_gait2354()
    else:
        main()
        bench_gait2354()
        bench_equal_error()
