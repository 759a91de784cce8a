#!/usr/bin/env python3
"""Time OpenSim 4.6 and sinew on the same inputs, in the same run, and print the ratios.

For arm26 and the thorax-locked thoracoscapular shoulder model this measures

* model load: OpenSim ``osim.Model(file)`` (and ``initSystem`` separately) against sinew's
  ``.osim`` parse (and its Tree/PathSet compile);
* MuscleAnalysis per frame: OpenSim ``AnalyzeTool`` + ``MuscleAnalysis`` (lengths and moment
  arms of every muscle about the reference coordinates, all quantities, as in the reference
  scripts) against ``run_muscle_analysis``;
* inverse dynamics per frame: OpenSim ``InverseDynamicsTool`` (muscles excluded) against
  ``run_inverse_dynamics``;
* static optimization per frame: OpenSim ``AnalyzeTool`` + ``StaticOptimization`` (IPOPT,
  exponent 2, muscle physiology, tol 1e-4, 100 iterations) against ``run_static_optimization``.

The OpenSim runs mirror ``opensim-reference/scripts/run_arm26.py`` and
``run_thoracoscapular.py`` (same setups, models, motions and time ranges) but write only to a
temporary folder, which is deleted afterwards. Each case runs in its own Python subprocess
(``Object.renameType`` cannot be undone in a process). OpenSim's per-frame time is reported
two ways, as in the reference README section 6:

* ``run/frame`` = ``tool.run()`` / frames (includes initSystem, reading, filtering and
  splining the input, assembly, the analysis, writing results and logging);
* ``marginal/frame`` = (run() - run() of the same setup on 3 frames) / (frames - 3).

sinew is timed by ``target/release/sinew bench`` (median of repeats, one thread) on the
``*_states_used.sto`` files of the reference runs (the exact q and u OpenSim's analyses saw),
once before and once after the OpenSim runs of a case; the two medians are averaged, so a
change of machine load in between does not favour either engine.
sinew's ``per-frame`` is the analysis over the frames divided by their number; its
``e2e/frame`` adds reading and preparing the states (and for SO the run's own setup is already
inside). Two ratios are printed: ``run/e2e`` (OpenSim run()/frame over sinew e2e/frame) and
``marg/frame`` (OpenSim marginal/frame over sinew per-frame). The goals are checked on the
first (the basis of the OpenSim figures in the issues) and the second is shown alongside.

Nothing is built except ``cargo build --release -p sinew-cli`` when the binary is missing.

Usage:
    python3 scripts/bench_vs_opensim.py [--python PY] [--repeats N] [--opensim-repeats N]
                                        [--rounds K] [--quick] [--json FILE]
                                        [--cases arm26,thoracoscapular]

``--python`` (or the environment variable ``OPENSIM_PYTHON``) selects the interpreter that has
``opensim==4.6`` installed (default: the one running this script). The reference folder is
``testdata/opensim-reference`` in the repository.
``--quick`` shortens the thoracoscapular windows (MuscleAnalysis, ID, SO) to 0-1 s (101 frames)
for both engines. On a shared machine, ``--rounds 3`` (about 4 minutes) gives per-figure medians
over three complete comparisons; the load average is printed because every figure degrades
once it exceeds the core count.
"""
import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

TSM_COORDS = ["clav_prot", "clav_elev", "scapula_abduction", "scapula_elevation", "scapula_upward_rot",
              "scapula_winging", "plane_elv", "shoulder_elv", "axial_rot"]
ARM26_COORDS = ["r_shoulder_elev", "r_elbow_flex"]

# Goals from the issues: (case, quantity) -> minimum ratio OpenSim/sinew.
GOALS = {
    ("thoracoscapular", "muscle_analysis"): 100.0,
    ("arm26", "inverse_dynamics"): 20.0,
    ("thoracoscapular", "inverse_dynamics"): 20.0,
    ("thoracoscapular", "static_optimization"): 200.0,
}
LOAD_GOAL_MS = 16.0  # thoracoscapular model load, sinew


def reference_dir():
    d = REPO / "testdata" / "opensim-reference"
    return d if d.is_dir() else None


def machine_info():
    cpu = "?"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        nproc = int(subprocess.run(["nproc"], capture_output=True, text=True).stdout.strip())
    except Exception:
        nproc = os.cpu_count()
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {"nproc": nproc, "cpu": cpu, "platform": platform.platform(), "python": sys.version.split()[0],
            "loadavg_at_start": load}


# ---------------------------------------------------------------------------
# OpenSim side (runs in a subprocess: --opensim-case NAME --result FILE --tmp DIR)
# ---------------------------------------------------------------------------
def opensim_case(case, ref, tmp, reps, quick):
    import opensim as osim  # noqa: imported only in the OpenSim subprocess

    try:
        osim.Logger.removeFileSink()  # no opensim.log in the working directory
    except Exception:
        pass

    def n_rows(path):
        with open(path) as f:
            lines = f.read().splitlines()
        i = next(k for k, ln in enumerate(lines) if ln.strip().lower() == "endheader")
        return sum(1 for ln in lines[i + 2:] if ln.strip())

    def timed_runs(make_and_run, count):
        """make_and_run() -> (seconds of tool.run(), result file); repeated `count` times."""
        secs, out = [], None
        for _ in range(count):
            s, out = make_and_run()
            secs.append(s)
        return secs, out

    def analyze(setup=None, build=None, model_file=None, ti=None, tf=None, keep=None, name=None):
        """One AnalyzeTool run (as common.run_analyze_tool): returns (run seconds, results dir, tool name)."""
        rdir = tempfile.mkdtemp(dir=tmp)
        tool = osim.AnalyzeTool(setup, False) if setup else build()
        if name:
            tool.setName(name)
        if model_file is None:
            model_file = os.path.join(os.path.dirname(setup), tool.getModelFilename().strip())
        model = osim.Model(model_file)
        if keep == "StaticOptimization":
            aset = tool.updAnalysisSet()
            for i in range(aset.getSize()):
                aset.get(i).setOn(aset.get(i).getName() == keep)
        elif callable(keep):
            keep(tool)
        tool.setModel(model)
        tool.setLoadModelAndInput(True)
        tool.setResultsDir(rdir)
        if ti is not None:
            tool.setInitialTime(ti)
        if tf is not None:
            tool.setFinalTime(tf)
        t0 = time.perf_counter()
        ok = tool.run()
        s = time.perf_counter() - t0
        if not ok:
            raise RuntimeError("AnalyzeTool run failed (%s)" % tool.getName())
        return s, rdir, tool.getName()

    res = {"opensim_version": osim.GetVersion()}
    short_reps = max(5, reps)  # short runs are noisy: at least 5 repeats
    if case == "arm26":
        osim.OpenSimObject.renameType("Thelen2003Muscle", "Thelen2003Muscle_Deprecated")
        d = os.path.join(ref, "arm26")
        model_file = os.path.join(d, "arm26.osim")
        so_setup = os.path.join(d, "arm26_Setup_StaticOptimization.xml")
        id_setup = os.path.join(d, "id_tool", "arm26_Setup_InverseDynamics.xml")

        def ma_cfg(ti, tf):
            def cfg(tool):
                aset = tool.updAnalysisSet()
                aset.clearAndDestroy()
                ma = osim.MuscleAnalysis()
                ma.setName("MuscleAnalysis")
                ma.setStartTime(ti)
                ma.setEndTime(tf)
                ma.setStepInterval(1)
                ma.setInDegrees(True)
                ma.setComputeMoments(True)
                ma.setMuscles(osim.ArrayStr("all", 1))
                ma.setCoordinates(osim.ArrayStr("all", 1))
                aset.cloneAndAppend(ma)
            return cfg

        def ma_run(ti, tf):
            def go():
                s, rdir, nm = analyze(setup=so_setup, keep=ma_cfg(ti, tf), ti=ti, tf=tf)
                return s, os.path.join(rdir, nm + "_MuscleAnalysis_Length.sto")
            return go

        def so_run(ti, tf):
            def go():
                s, rdir, nm = analyze(setup=so_setup, keep="StaticOptimization", ti=ti, tf=tf)
                return s, os.path.join(rdir, nm + "_StaticOptimization_activation.sto")
            return go

        def id_run(ti, tf):
            def go():
                rdir = tempfile.mkdtemp(dir=tmp)
                idt = osim.InverseDynamicsTool(id_setup, False)
                model = osim.Model(model_file)  # the tool does not own it: keep it alive
                idt.setModel(model)
                idt.setResultsDir(rdir)
                idt.setStartTime(ti)
                idt.setEndTime(tf)
                t0 = time.perf_counter()
                if not idt.run():
                    raise RuntimeError("InverseDynamicsTool failed")
                return time.perf_counter() - t0, os.path.join(rdir, idt.getOutputGenForceFileName())
            return go

        runs = {
            "muscle_analysis": (ma_run(0.0, 1.0), ma_run(0.0, 0.0167), short_reps),
            "inverse_dynamics": (id_run(0.0, 1.0), id_run(0.0, 0.0167), short_reps),
            "static_optimization": (so_run(0.0, 1.0), so_run(0.25, 0.26667), short_reps),
        }
    else:
        d = os.path.join(ref, "thoracoscapular")
        model_file = os.path.join(d, "tsm_thoraxlocked.osim")
        motion = os.path.join(d, "tsm_flexion_motion.mot")
        t_end = 1.0 if quick else 4.0

        def ma_build(tf):
            def build():
                tool = osim.AnalyzeTool()
                tool.setName("tsm_muscle_analysis")
                tool.setModelFilename(model_file)
                tool.setCoordinatesFileName(motion)
                tool.setLowpassCutoffFrequency(-1.0)
                ma = osim.MuscleAnalysis()
                ma.setName("MuscleAnalysis")
                ma.setStartTime(0.0)
                ma.setEndTime(tf)
                ma.setComputeMoments(True)
                ma.setMuscles(osim.ArrayStr("all", 1))
                arr = osim.ArrayStr()
                for c in TSM_COORDS:
                    arr.append(c)
                ma.setCoordinates(arr)
                tool.updAnalysisSet().cloneAndAppend(ma)
                return tool
            return build

        def so_build(tf):
            def build():
                tool = osim.AnalyzeTool()
                tool.setName("so_nodevice")
                tool.setModelFilename(model_file)
                tool.setCoordinatesFileName(motion)
                tool.setLowpassCutoffFrequency(-1.0)
                tool.setSolveForEquilibrium(False)
                so = osim.StaticOptimization()
                so.setName("StaticOptimization")
                so.setStartTime(0.0)
                so.setEndTime(tf)
                so.setStepInterval(1)
                so.setInDegrees(True)
                so.setUseModelForceSet(True)
                so.setActivationExponent(2.0)
                so.setUseMusclePhysiology(True)
                so.setConvergenceCriterion(1e-4)
                so.setMaxIterations(100)
                tool.updAnalysisSet().cloneAndAppend(so)
                return tool
            return build

        def ma_run(tf):
            def go():
                s, rdir, nm = analyze(build=ma_build(tf), model_file=model_file, ti=0.0, tf=tf)
                return s, os.path.join(rdir, nm + "_MuscleAnalysis_Length.sto")
            return go

        def so_run(tf):
            def go():
                s, rdir, nm = analyze(build=so_build(tf), model_file=model_file, ti=0.0, tf=tf)
                return s, os.path.join(rdir, nm + "_StaticOptimization_activation.sto")
            return go

        def id_run(tf):
            def go():
                rdir = tempfile.mkdtemp(dir=tmp)
                idt = osim.InverseDynamicsTool()
                idt.setName("tsm_id_locked")
                model = osim.Model(model_file)  # the tool does not own it: keep it alive
                idt.setModel(model)
                idt.setCoordinatesFileName(motion)
                idt.setLowpassCutoffFrequency(-1.0)
                idt.setStartTime(0.0)
                idt.setEndTime(tf)
                ex = osim.ArrayStr()
                ex.append("Muscles")
                idt.setExcludedForces(ex)
                idt.setResultsDir(rdir)
                idt.setOutputGenForceFileName("tsm_id_locked.sto")
                t0 = time.perf_counter()
                if not idt.run():
                    raise RuntimeError("InverseDynamicsTool failed")
                return time.perf_counter() - t0, os.path.join(rdir, "tsm_id_locked.sto")
            return go

        runs = {
            "muscle_analysis": (ma_run(t_end), ma_run(0.02), reps),
            "inverse_dynamics": (id_run(t_end), id_run(0.02), short_reps),
            "static_optimization": (so_run(t_end), so_run(0.02), reps),
        }

    # Model load (parse) and initSystem.
    load_s, init_s = [], []
    for _ in range(max(5, reps)):
        t0 = time.perf_counter()
        m = osim.Model(model_file)
        load_s.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        m.initSystem()
        init_s.append(time.perf_counter() - t0)
        del m
    res["load_ms"] = 1e3 * statistics.median(load_s)
    res["init_system_ms"] = 1e3 * statistics.median(init_s)
    for key, (full, short, count) in runs.items():
        t_wall = time.perf_counter()
        secs, out = timed_runs(full, count)
        n = n_rows(out)
        secs3, out3 = timed_runs(short, count)
        n3 = n_rows(out3)
        run_s = statistics.median(secs)
        run3_s = statistics.median(secs3)
        res[key] = {
            "frames": n,
            "repeats": count,
            "run_s": run_s,
            "run_s_all": secs,
            "short_run_frames": n3,
            "short_run_s": run3_s,
            "run_per_frame_ms": 1e3 * run_s / n,
            # None when noise makes the difference meaningless (not positive).
            "marginal_per_frame_ms": 1e3 * (run_s - run3_s) / (n - n3) if n > n3 and run_s > run3_s else None,
            "wall_s": time.perf_counter() - t_wall,
        }
    return res


# ---------------------------------------------------------------------------
# sinew side
# ---------------------------------------------------------------------------
def sinew_binary():
    exe = REPO / "target" / "release" / ("sinew.exe" if os.name == "nt" else "sinew")
    if not exe.exists():
        print("building sinew (cargo build --release -p sinew-cli) ...", file=sys.stderr)
        subprocess.run(["cargo", "build", "--release", "-p", "sinew-cli"], cwd=REPO, check=True)
    return exe


def sinew_case(case, ref, repeats, quick):
    exe = sinew_binary()
    if case == "arm26":
        args = ["--model", str(ref / "arm26" / "arm26.osim"), "--muscle-type", "Thelen2003Muscle_Deprecated",
                "--states", str(ref / "arm26" / "results" / "muscle_analysis" / "arm26_states_used.sto"),
                "--coords", ",".join(ARM26_COORDS), "--start", "0", "--end", "1"]
    else:
        t_end = "1" if quick else "4"
        args = ["--model", str(ref / "thoracoscapular" / "tsm_thoraxlocked.osim"),
                "--states", str(ref / "thoracoscapular" / "results" / "so_nodevice" / "so_nodevice_states_used.sto"),
                "--coords", ",".join(TSM_COORDS), "--start", "0", "--end", t_end]
    p = subprocess.run([str(exe), "bench", "--repeats", str(repeats)] + args, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("sinew bench failed for %s:\n%s" % (case, p.stderr))
    return json.loads(p.stdout)


def bracket(before, after):
    """sinew timings taken before and after the (long) OpenSim runs, merged: every median
    and per-frame figure becomes the mean of the two, so a change of machine load during the
    OpenSim runs biases neither side."""
    def merge(a, b):
        if isinstance(a, dict) and isinstance(b, dict):
            return {k: merge(a[k], b[k]) if k in b else a[k] for k in a}
        if isinstance(a, float) and isinstance(b, float):
            return 0.5 * (a + b)
        return a
    return merge(before, after)


def median_of(dicts):
    """Element-wise median of structurally equal nested dicts (non-numbers from the first)."""
    a = dicts[0]
    if isinstance(a, dict):
        return {k: median_of([d[k] for d in dicts if isinstance(d, dict) and k in d]) for k in a}
    nums = [d for d in dicts if isinstance(d, (int, float)) and not isinstance(d, bool)]
    if isinstance(a, float) or (a is None and nums):
        return float(statistics.median(nums)) if nums else None
    return a


# ---------------------------------------------------------------------------
def fmt_ms(v):
    if v is None:
        return "-"
    if v >= 100:
        return "%.0f" % v
    if v >= 1:
        return "%.2f" % v
    return "%.4f" % v


def fmt_ratio(v):
    return "-" if v is None else ("%.0fx" % v if v >= 10 else "%.1fx" % v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--python", default=os.environ.get("OPENSIM_PYTHON", sys.executable),
                    help="interpreter with opensim==4.6 (default: $OPENSIM_PYTHON or this one)")
    ap.add_argument("--repeats", type=int, default=7, help="sinew repeats (median reported)")
    ap.add_argument("--opensim-repeats", type=int, default=1,
                    help="repeats of the long OpenSim runs (thoracoscapular MuscleAnalysis and SO); short runs get at least 5")
    ap.add_argument("--quick", action="store_true", help="thoracoscapular analyses over 0-1 s only")
    ap.add_argument("--rounds", type=int, default=1,
                    help="repeat the whole comparison; every figure is then the median over the rounds")
    ap.add_argument("--cases", default="arm26,thoracoscapular")
    ap.add_argument("--json", help="also write every number to this file")
    ap.add_argument("--opensim-case", help=argparse.SUPPRESS)
    ap.add_argument("--result", help=argparse.SUPPRESS)
    ap.add_argument("--tmp", help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.opensim_case:  # subprocess mode
        r = opensim_case(args.opensim_case, str(reference_dir()), args.tmp, args.opensim_repeats, args.quick)
        with open(args.result, "w") as f:
            json.dump(r, f)
        return 0

    ref = reference_dir()
    if ref is None:
        print("SKIPPED: OpenSim reference folder not found (set SINEW_SHARED to the folder holding opensim-reference)")
        return 0
    cases = [c for c in args.cases.split(",") if c]
    machine = machine_info()
    report = {"machine": machine, "cases": {}}
    tmp = tempfile.mkdtemp(prefix="sinew_bench_vs_opensim_")
    rounds = []
    try:
        for rnd in range(args.rounds):
            this = {}
            for case in cases:
                tag = "[%s, round %d/%d]" % (case, rnd + 1, args.rounds)
                print("%s sinew bench (before OpenSim) ..." % tag, file=sys.stderr)
                s_before = sinew_case(case, ref, args.repeats, args.quick)
                print("%s OpenSim 4.6 (%s) ..." % (tag, args.python), file=sys.stderr)
                result = os.path.join(tmp, "%s_%d_opensim.json" % (case, rnd))
                log = os.path.join(tmp, "%s_%d_opensim_console.txt" % (case, rnd))
                cmd = [args.python, os.path.abspath(__file__), "--opensim-case", case, "--result", result, "--tmp", tmp,
                       "--opensim-repeats", str(args.opensim_repeats)] + (["--quick"] if args.quick else [])
                with open(log, "w") as lf:
                    p = subprocess.run(cmd, stdout=lf, stderr=subprocess.STDOUT, cwd=tmp)
                if p.returncode != 0 or not os.path.exists(result):
                    tail = open(log).read().splitlines()[-15:]
                    raise RuntimeError("OpenSim case %s failed (rc %s):\n%s" % (case, p.returncode, "\n".join(tail)))
                with open(result) as f:
                    o = json.load(f)
                print("%s sinew bench (after OpenSim) ..." % tag, file=sys.stderr)
                s_after = sinew_case(case, ref, args.repeats, args.quick)
                this[case] = {"opensim": o, "sinew": bracket(s_before, s_after),
                              "sinew_before": s_before, "sinew_after": s_after}
                try:
                    this[case]["loadavg_after"] = os.getloadavg()
                except OSError:
                    pass
            rounds.append(this)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    # Several rounds: every figure is the median over the rounds (each round's figures are kept).
    for case in cases:
        report["cases"][case] = {
            "opensim": median_of([r[case]["opensim"] for r in rounds]),
            "sinew": median_of([r[case]["sinew"] for r in rounds]),
            "rounds": [r[case] for r in rounds],
        }

    # Table.
    rows = []
    for case, d in report["cases"].items():
        o, s = d["opensim"], d["sinew"]
        rows.append((case, "model load (parse)", o["load_ms"], None, s["load_ms"]["median"], None,
                     o["load_ms"] / s["load_ms"]["median"], None,
                     ("< %g ms" % LOAD_GOAL_MS, s["load_ms"]["median"] < LOAD_GOAL_MS) if case == "thoracoscapular" else None))
        rows.append((case, "initSystem / compile", o["init_system_ms"], None, s["compile_ms"]["median"], None,
                     o["init_system_ms"] / s["compile_ms"]["median"], None, None))
        for key, label in (("muscle_analysis", "MuscleAnalysis /frame"), ("inverse_dynamics", "ID /frame"),
                           ("static_optimization", "SO /frame")):
            if key not in s or key not in o:
                continue
            ok, sk = o[key], s[key]
            sin_pf = sk["per_frame_ms"]["median"]
            sin_e2e = sk["end_to_end_per_frame_ms"]
            r1 = ok["run_per_frame_ms"] / sin_e2e
            r2 = ok["marginal_per_frame_ms"] / sin_pf if ok["marginal_per_frame_ms"] else None
            goal = GOALS.get((case, key))
            rows.append((case, label + " (%d/%d fr)" % (ok["frames"], sk["frames"]), ok["run_per_frame_ms"],
                         ok["marginal_per_frame_ms"], sin_pf, sin_e2e, r1, r2,
                         (">= %gx" % goal, r1 >= goal) if goal else None))
    hdr = ("case", "quantity", "OpenSim run/fr ms", "OpenSim marg. ms", "sinew ms", "sinew e2e ms",
           "run/e2e", "marg/frame", "goal")
    table = [hdr]
    for r in rows:
        goal = "-" if r[8] is None else "%s %s" % (r[8][0], "MET" if r[8][1] else "MISSED")
        table.append((r[0], r[1], fmt_ms(r[2]), fmt_ms(r[3]), fmt_ms(r[4]), fmt_ms(r[5]), fmt_ratio(r[6]),
                      fmt_ratio(r[7]), goal))
    widths = [max(len(str(t[i])) for t in table) for i in range(len(hdr))]
    print("Machine: %d cores (nproc), %s; %s; load average at start %s" % (
        machine["nproc"], machine["cpu"], machine["platform"],
        "/".join("%.2f" % x for x in machine["loadavg_at_start"]) if machine["loadavg_at_start"] else "?"))
    if report["cases"]:
        first = next(iter(report["cases"].values()))
        print("OpenSim %s; sinew single thread, median of %d repeats; OpenSim median of its repeats; %d round(s)%s" % (
            first["opensim"]["opensim_version"], first["sinew"]["repeats"], args.rounds,
            " (median over rounds)" if args.rounds > 1 else ""))
    for i, t in enumerate(table):
        print("  ".join(str(c).ljust(widths[k]) if k < 2 else str(c).rjust(widths[k]) for k, c in enumerate(t)))
        if i == 0:
            print("  ".join("-" * w for w in widths))
    for case, d in report["cases"].items():
        so = d["sinew"].get("static_optimization")
        if so and so.get("failed_frames"):
            print("note: sinew SO on %s reported %d unsolved frames (their iterations count in the time)" % (
                case, so["failed_frames"]))
    try:
        report["loadavg_at_end"] = os.getloadavg()
        print("load average at end %s (on %d cores; above the core count, every figure is inflated and noisy)" % (
            "/".join("%.2f" % x for x in report["loadavg_at_end"]), machine["nproc"]))
    except OSError:
        pass
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
