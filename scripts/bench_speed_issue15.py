#!/usr/bin/env python3
"""Issue 15's speed figures, every peer measured in the same run and printed side by side.

1. **Seed 000 design study, three motions** (``examples/studies/shoulder_exotendon_seed000_three_motions.toml``:
   flexion plus the minimum-jerk abduction and scaption of ``examples/motions/``, 21 x 21 designs,
   3 x 401 frames): ``sinew study`` on 1 and on 2 threads, the time of the design evaluation
   (the study's own "441 designs ... in X s" line, caches excluded) and the whole process wall
   time, the peak memory (max RSS of the process, from ``wait4``), the time per design-frame on
   one thread. The flexion-only study (``shoulder_exotendon_seed000.toml``) is timed too, for the
   issue's 4.3-4.5 s figure. With ``--before BIN`` (a sinew binary built from the commit before
   the issue-15 work) the same studies run with it as well: its times, and whether
   ``results.csv``, the series and the interface files are byte-identical.
2. **arm26 lengths and moment arms per frame**, sinew timed in Rust two ways: the like-for-like
   ``crates/sinew-kinematics/examples/path_lengths_moment_arms.rs`` (tree positions, then per path
   its wrapped length and its generalized force per unit tension, which is OpenSim's
   generalized-force moment arm about every coordinate in one pass), and the whole MuscleAnalysis
   (``sinew bench``: also lengthening speeds, fibre states and forces); against MuJoCo on MyoSuite's arm26 port
   (``myo_sim/elbow/myoelbow_2dof6muscles.xml``, 2 joints, 6 muscle tendons), timed from C (a small
   program compiled here against the ``mujoco`` wheel's ``libmujoco``, no Python in the loop):
   ``mj_kinematics + mj_comPos + mj_tendon + mj_transmission`` per frame (tendon lengths and the
   actuator moment arms, the least MuJoCo needs), and ``mj_fwdPosition`` (its whole position
   stage). Both run the q of OpenSim's arm26 MuscleAnalysis states (``*_states_used.sto``).
   The MyoSuite model is not in this repository: pass ``--myo-sim DIR``, a checkout (or a bare git
   directory) of https://github.com/MyoHub/myo_sim (Apache-2.0); the script copies the elbow and
   scene files it needs into a temporary folder and drops meshes/textures (no effect on tendons).
   Without it this part is reported as not run.
3. **Thoracoscapular static optimization per frame vs OpenSim 4.6**: ``scripts/bench_vs_opensim.py
   --cases thoracoscapular`` (``--quick``: 0-1 s, unless ``--so-full``), its SO row.

Load average is printed at the start and after each part (2 cores shared with other jobs inflate
every figure; the 2-thread speedup needs a quiet machine). Nothing is built except
``cargo build --release -p sinew-cli`` when the binary is missing.

Usage:
    python3 scripts/bench_speed_issue15.py [--repeats N] [--myo-sim DIR] [--before BIN]
                                           [--skip-opensim] [--so-full] [--json FILE]
"""
import argparse
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
STUDY3 = REPO / "examples" / "studies" / "shoulder_exotendon_seed000_three_motions.toml"
STUDY1 = REPO / "examples" / "studies" / "shoulder_exotendon_seed000.toml"
REF = REPO / "testdata" / "opensim-reference"
ARM26_COORDS = ["r_shoulder_elev", "r_elbow_flex"]
GOAL_STUDY_2T_S = 5.0
GOAL_US_PER_DESIGN_FRAME = 8.0
GOAL_RSS_MB = 100.0
GOAL_SO_RATIO = 500.0
GOAL_SPEEDUP_2T = 1.8

MJ_C = r"""
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static int cmp(const void* a, const void* b) { double x = *(const double*)a, y = *(const double*)b; return (x > y) - (x < y); }
int main(int argc, char** argv) {
  if (argc < 4) return 2;
  mjModel* m = mj_loadModel(argv[1], 0);
  if (!m) { fprintf(stderr, "cannot load %s\n", argv[1]); return 1; }
  mjData* d = mj_makeData(m);
  FILE* f = fopen(argv[2], "r");
  int nf, nq;
  if (!f || fscanf(f, "%d %d", &nf, &nq) != 2 || nq != m->nq) { fprintf(stderr, "bad q file\n"); return 1; }
  double* q = malloc(sizeof(double) * nf * nq);
  for (int i = 0; i < nf * nq; i++) if (fscanf(f, "%lf", &q[i]) != 1) return 1;
  fclose(f);
  int reps = atoi(argv[3]);
  double* tmin = malloc(sizeof(double) * reps);
  double* tfwd = malloc(sizeof(double) * reps);
  double check = 0.0;
  for (int r = -1; r < reps; r++) {
    double t0 = now();
    for (int k = 0; k < nf; k++) {
      memcpy(d->qpos, q + k * nq, sizeof(double) * nq);
      mj_kinematics(m, d); mj_comPos(m, d); mj_tendon(m, d); mj_transmission(m, d);
      check += d->ten_length[0] + d->actuator_moment[0];
    }
    double t1 = now();
    for (int k = 0; k < nf; k++) {
      memcpy(d->qpos, q + k * nq, sizeof(double) * nq);
      mj_fwdPosition(m, d);
      check += d->ten_length[m->ntendon - 1];
    }
    double t2 = now();
    if (r >= 0) { tmin[r] = (t1 - t0) / nf; tfwd[r] = (t2 - t1) / nf; }
  }
  qsort(tmin, reps, sizeof(double), cmp);
  qsort(tfwd, reps, sizeof(double), cmp);
  printf("{\"frames\": %d, \"ntendon\": %d, \"nu\": %d, \"minimal_us\": %.6f, \"fwd_position_us\": %.6f, \"check\": %.6g, \"mujoco\": \"%s\"}\n",
         nf, m->ntendon, m->nu, 1e6 * tmin[reps / 2], 1e6 * tfwd[reps / 2], check, mj_versionString());
  return 0;
}
"""


def load():
    try:
        return tuple(round(x, 2) for x in os.getloadavg())
    except OSError:
        return None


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
    return {"nproc": os.cpu_count(), "cpu": cpu, "platform": platform.platform(), "python": sys.version.split()[0]}


def sinew_binary():
    exe = REPO / "target" / "release" / ("sinew.exe" if os.name == "nt" else "sinew")
    if not exe.exists():
        print("building sinew (cargo build --release -p sinew-cli) ...", file=sys.stderr)
        subprocess.run(["cargo", "build", "--release", "-p", "sinew-cli"], cwd=REPO, check=True)
    return exe


def run_measured(cmd, cwd=None):
    """Runs cmd; returns (stdout+stderr text, wall s, max RSS MB) from wait4."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, cwd=cwd)
    out = p.stdout.read().decode(errors="replace")
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        raise RuntimeError("%s failed (rc %d):\n%s" % (" ".join(map(str, cmd)), p.returncode, out[-2000:]))
    return out, wall, ru.ru_maxrss / 1024.0


def study_run(exe, study, threads, out_dir):
    out, wall, rss = run_measured([str(exe), "study", str(study), "--out", str(out_dir), "--threads", str(threads), "--no-report"])
    m = re.search(r"(\d+) designs \(.*?\) in ([0-9.]+) s", out)
    frames = sum(int(x) for x in re.findall(r"motion '[^']*': (\d+) frames", out))
    if not m:
        raise RuntimeError("no timing line in the study output:\n" + out[-1500:])
    return {"designs": int(m.group(1)), "eval_s": float(m.group(2)), "wall_s": wall, "rss_mb": rss, "frames": frames}


def study_part(exe, args, tmp):
    res = {}
    for name, study in (("three_motions", STUDY3), ("flexion", STUDY1)):
        for threads in (1, 2):
            runs = []
            for k in range(args.repeats):
                runs.append(study_run(exe, study, threads, Path(tmp) / ("%s_%dt_%d" % (name, threads, k))))
            med = {key: statistics.median(r[key] for r in runs) for key in ("eval_s", "wall_s", "rss_mb")}
            med.update(designs=runs[0]["designs"], frames=runs[0]["frames"], load_after=load(), runs=runs)
            res["%s_%dt" % (name, threads)] = med
            print("  %s, %d thread(s): %.2f s (evaluation), %.2f s wall, %.1f MB max RSS; load %s" % (
                name, threads, med["eval_s"], med["wall_s"], med["rss_mb"], load()), file=sys.stderr)
        if args.before:
            runs = [study_run(Path(args.before), study, 1, Path(tmp) / ("%s_before_%d" % (name, k))) for k in range(args.repeats)]
            med = {key: statistics.median(r[key] for r in runs) for key in ("eval_s", "wall_s", "rss_mb")}
            a, b = Path(tmp) / ("%s_1t_0" % name), Path(tmp) / ("%s_before_0" % name)
            files = sorted(p.name for p in a.iterdir() if p.suffix in (".csv", ".json", ".toml") and p.name != "study.toml")
            same = {f: (a / f).read_bytes() == (b / f).read_bytes() for f in files if (b / f).exists()}
            med.update(identical=same)
            res["%s_before_1t" % name] = med
            print("  %s, before (%s), 1 thread: %.2f s; identical files: %s" % (name, args.before, med["eval_s"], same), file=sys.stderr)
    return res


def read_states_q(path, coords):
    lines = Path(path).read_text().splitlines()
    end = next(i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader")
    names = lines[end + 1].split("\t")
    cols = []
    for c in coords:
        k = next(i for i, n in enumerate(names) if n == c or n.endswith("/%s/value" % c))
        cols.append(k)
    rows = [[float(v) for v in ln.split()] for ln in lines[end + 2:] if ln.strip()]
    return [[r[0]] + [r[k] for k in cols] for r in rows]


def myo_sim_files(src, dst):
    """Copies elbow/ and scene/ of a myo_sim checkout or bare git directory into dst."""
    src = Path(src)
    if (src / "elbow" / "myoelbow_2dof6muscles.xml").exists():
        for d in ("elbow", "scene"):
            shutil.copytree(src / d, Path(dst) / d)
        return
    git = ["git", "--git-dir", str(src if (src / "HEAD").exists() else src / ".git")]
    names = subprocess.run(git + ["ls-tree", "-r", "--name-only", "HEAD", "elbow", "scene"], capture_output=True, text=True, check=True).stdout.split()
    for n in names:
        blob = subprocess.run(git + ["show", "HEAD:" + n], capture_output=True)
        if blob.returncode == 0:
            (Path(dst) / n).parent.mkdir(parents=True, exist_ok=True)
            (Path(dst) / n).write_bytes(blob.stdout)
    commit = subprocess.run(git + ["rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    (Path(dst) / "COMMIT").write_text(commit)


def mujoco_part(args, tmp, q_rows):
    import mujoco  # noqa: imported only here
    d = Path(tmp) / "myo_sim"
    d.mkdir()
    myo_sim_files(args.myo_sim, d)
    spec = mujoco.MjSpec.from_file(str(d / "elbow" / "myoelbow_2dof6muscles.xml"))
    for g in list(spec.geoms):
        if g.type == mujoco.mjtGeom.mjGEOM_MESH:
            spec.delete(g)
    for coll in (spec.meshes, spec.textures, spec.skins):
        for x in list(coll):
            spec.delete(x)
    for mat in spec.materials:
        mat.textures = [""] * len(mat.textures)
    model = spec.compile()
    mjb = Path(tmp) / "arm26_myo.mjb"
    mujoco.mj_saveModel(model, str(mjb), None)
    qpos = []
    adr = [model.jnt_qposadr[model.joint(c).id] for c in ARM26_COORDS]
    for r in q_rows:
        v = list(model.qpos0)
        for a, x in zip(adr, r[1:]):
            v[a] = x
        qpos.append(v)
    qf = Path(tmp) / "q.txt"
    qf.write_text("%d %d\n" % (len(qpos), model.nq) + "\n".join(" ".join(repr(x) for x in v) for v in qpos) + "\n")
    inc = Path(mujoco.__file__).parent / "include"
    lib = next(Path(mujoco.__file__).parent.glob("libmujoco.so*"))
    src = Path(tmp) / "mj_bench.c"
    src.write_text(MJ_C)
    exe = Path(tmp) / "mj_bench"
    subprocess.run(["cc", "-O2", "-o", str(exe), str(src), "-I", str(inc), str(lib), "-Wl,-rpath," + str(lib.parent)], check=True)
    # Repeat the frames so one timed pass is long enough for the clock.
    reps = max(args.repeats, 7) * 2 + 1
    big = Path(tmp) / "q_big.txt"
    times = 50
    big.write_text("%d %d\n" % (len(qpos) * times, model.nq) + "\n".join(" ".join(repr(x) for x in v) for v in qpos * times) + "\n")
    p = subprocess.run([str(exe), str(mjb), str(big), str(reps)], capture_output=True, text=True, check=True)
    r = json.loads(p.stdout)
    r["model"] = "myo_sim elbow/myoelbow_2dof6muscles.xml" + (" @ " + (d / "COMMIT").read_text() if (d / "COMMIT").exists() else "")
    r["tendons"] = [model.tendon(i).name for i in range(model.ntendon)]
    return r


def sinew_arm26_paths(repeats, q_rows, tmp):
    exe = REPO / "target" / "release" / "examples" / "path_lengths_moment_arms"
    if not exe.exists():
        print("building the path example (cargo build --release -p sinew-kinematics --example path_lengths_moment_arms) ...", file=sys.stderr)
        subprocess.run(["cargo", "build", "--release", "-p", "sinew-kinematics", "--example", "path_lengths_moment_arms"], cwd=REPO, check=True)
    qf = Path(tmp) / "q_arm26.txt"
    qf.write_text("%d %d\n" % (len(q_rows), len(ARM26_COORDS)) + "\n".join(" ".join(repr(x) for x in r[1:]) for r in q_rows) + "\n")
    p = subprocess.run([str(exe), str(REF / "arm26" / "arm26.osim"), str(qf), ",".join(ARM26_COORDS), str(max(repeats, 7) * 3),
                        "Thelen2003Muscle_Deprecated"], capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("path example failed:\n" + p.stderr)
    return json.loads(p.stdout)


def sinew_arm26(exe, repeats):
    args = ["--model", str(REF / "arm26" / "arm26.osim"), "--muscle-type", "Thelen2003Muscle_Deprecated",
            "--states", str(REF / "arm26" / "results" / "muscle_analysis" / "arm26_states_used.sto"),
            "--coords", ",".join(ARM26_COORDS), "--skip", "id,so", "--repeats", str(max(repeats, 7))]
    p = subprocess.run([str(exe), "bench"] + args, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("sinew bench failed:\n" + p.stderr)
    return json.loads(p.stdout)


def opensim_so_part(args, tmp):
    out = Path(tmp) / "vs_opensim.json"
    cmd = [sys.executable, str(REPO / "scripts" / "bench_vs_opensim.py"), "--cases", "thoracoscapular", "--json", str(out)]
    if not args.so_full:
        cmd.append("--quick")
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0 or not out.exists():
        raise RuntimeError("bench_vs_opensim.py failed:\n" + (p.stdout + p.stderr)[-2000:])
    rep = json.loads(out.read_text())
    d = rep["cases"]["thoracoscapular"]
    o, s = d["opensim"]["static_optimization"], d["sinew"]["static_optimization"]
    return {
        "frames": o["frames"],
        "opensim_run_per_frame_ms": o["run_per_frame_ms"],
        "opensim_marginal_per_frame_ms": o["marginal_per_frame_ms"],
        "sinew_per_frame_ms": s["per_frame_ms"]["median"],
        "sinew_e2e_per_frame_ms": s["end_to_end_per_frame_ms"],
        "ratio_run_e2e": o["run_per_frame_ms"] / s["end_to_end_per_frame_ms"],
        "ratio_marginal": (o["marginal_per_frame_ms"] / s["per_frame_ms"]["median"]) if o["marginal_per_frame_ms"] else None,
        "opensim_version": d["opensim"].get("opensim_version"),
        "table": p.stdout,
    }


def verdict(ok):
    return "MET" if ok else "MISSED"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3, help="repeats of every study run (median reported)")
    ap.add_argument("--myo-sim", default=os.environ.get("MYO_SIM"), help="myo_sim checkout or bare git dir (or $MYO_SIM)")
    ap.add_argument("--before", help="a sinew binary from before the issue-15 work, for times and byte identity")
    ap.add_argument("--skip-opensim", action="store_true", help="do not run the OpenSim SO comparison")
    ap.add_argument("--so-full", action="store_true", help="OpenSim SO over 0-4 s (default 0-1 s)")
    ap.add_argument("--json", help="also write every number to this file")
    args = ap.parse_args()

    exe = sinew_binary()
    machine = machine_info()
    report = {"machine": machine, "load_at_start": load()}
    print("Machine: %s cores, %s; %s; load average at start %s" % (machine["nproc"], machine["cpu"], machine["platform"], report["load_at_start"]))
    tmp = tempfile.mkdtemp(prefix="sinew_bench_issue15_")
    try:
        print("[1/3] seed-000 studies ...", file=sys.stderr)
        report["study"] = study_part(exe, args, tmp)
        print("[2/3] arm26 lengths and moment arms ...", file=sys.stderr)
        s = sinew_arm26(exe, args.repeats)
        ma = s["muscle_analysis"]
        report["arm26_sinew"] = {"per_frame_us": ma["per_frame_ms"]["median"] * 1e3, "frames": ma["frames"]}
        q_rows = read_states_q(REF / "arm26" / "results" / "muscle_analysis" / "arm26_states_used.sto", ARM26_COORDS)
        report["arm26_sinew_paths"] = sinew_arm26_paths(args.repeats, q_rows, tmp)
        if args.myo_sim:
            try:
                report["arm26_mujoco"] = mujoco_part(args, tmp, q_rows)
            except Exception as e:  # reported, not hidden
                report["arm26_mujoco"] = {"error": str(e)}
        else:
            report["arm26_mujoco"] = {"error": "not run: pass --myo-sim (a checkout of MyoHub/myo_sim)"}
        report["load_after_arm26"] = load()
        if not args.skip_opensim:
            print("[3/3] thoracoscapular SO vs OpenSim 4.6 ...", file=sys.stderr)
            try:
                report["so_vs_opensim"] = opensim_so_part(args, tmp)
            except Exception as e:
                report["so_vs_opensim"] = {"error": str(e)}
        report["load_at_end"] = load()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    st = report["study"]
    t3_1, t3_2 = st["three_motions_1t"], st["three_motions_2t"]
    df = t3_1["designs"] * t3_1["frames"]
    us1 = t3_1["eval_s"] / df * 1e6
    print()
    print("Seed 000 (21 x 21 designs; median of %d runs; evaluation = the study's design loop, caches excluded)" % args.repeats)
    print("  %-34s %10s %10s %10s %12s" % ("study", "eval s", "wall s", "RSS MB", "us/des-frame"))
    for key, label in (("three_motions_1t", "three motions, 1 thread"), ("three_motions_2t", "three motions, 2 threads"),
                       ("three_motions_before_1t", "three motions, before, 1 thread"),
                       ("flexion_1t", "flexion only, 1 thread"), ("flexion_2t", "flexion only, 2 threads"),
                       ("flexion_before_1t", "flexion only, before, 1 thread")):
        if key in st:
            r = st[key]
            dfk = st[key.replace("_before", "").replace("_2t", "_1t")]
            n = dfk["designs"] * dfk["frames"]
            print("  %-34s %10.2f %10.2f %10.1f %12.2f" % (label, r["eval_s"], r["wall_s"], r["rss_mb"], r["eval_s"] / n * 1e6))
    print("  goal: three motions on 2 threads < %g s: %.2f s eval (%.2f s wall) %s" % (GOAL_STUDY_2T_S, t3_2["eval_s"], t3_2["wall_s"], verdict(t3_2["wall_s"] < GOAL_STUDY_2T_S)))
    print("  goal: < %g us per design-frame on 1 thread: %.2f us %s" % (GOAL_US_PER_DESIGN_FRAME, us1, verdict(us1 < GOAL_US_PER_DESIGN_FRAME)))
    sp = t3_1["eval_s"] / t3_2["eval_s"]
    print("  2-thread speedup (three motions): %.2fx (goal >= %.1fx on a quiet machine, load < 0.5; load at start here %s) %s" % (
        sp, GOAL_SPEEDUP_2T, report["load_at_start"], verdict(sp >= GOAL_SPEEDUP_2T)))
    rss = max(t3_1["rss_mb"], t3_2["rss_mb"])
    print("  goal: peak memory of the three-motion study < %g MB: %.1f MB %s" % (GOAL_RSS_MB, rss, verdict(rss < GOAL_RSS_MB)))
    for name in ("three_motions", "flexion"):
        b = st.get("%s_before_1t" % name)
        if b:
            print("  %s: before/after (1 thread) %.2fx; byte-identical outputs: %s" % (name, b["eval_s"] / st["%s_1t" % name]["eval_s"], b["identical"]))

    print()
    a, m = report["arm26_sinew"], report["arm26_mujoco"]
    print("arm26 lengths + moment arms per frame (sinew from Rust: MuscleAnalysis, %d frames; MuJoCo from C)" % a["frames"])
    ap_ = report["arm26_sinew_paths"]
    print("  sinew paths (positions, wrapped lengths, generalized-force moment arms, %d paths x %d coordinates): %.2f us (fastest pass %.2f us)" % (
        ap_["paths"], ap_["coordinates"], ap_["per_frame_us"], ap_["min_per_frame_us"]))
    print("  sinew MuscleAnalysis (also speeds, fibre states, forces): %.2f us" % a["per_frame_us"])
    if "error" in m:
        print("  MuJoCo: %s" % m["error"])
    else:
        print("  MuJoCo %s (%s, %d tendons): kinematics+comPos+tendon+transmission %.2f us, mj_fwdPosition %.2f us" % (
            m["mujoco"], m["model"], m["ntendon"], m["minimal_us"], m["fwd_position_us"]))
        sp_ = ap_["per_frame_us"]
        print("  ratio sinew paths / MuJoCo minimal %.2fx, / mj_fwdPosition %.2fx; MuscleAnalysis / MuJoCo minimal %.2fx; goal sinew <= MuJoCo: %s" % (
            sp_ / m["minimal_us"], sp_ / m["fwd_position_us"], a["per_frame_us"] / m["minimal_us"], verdict(sp_ <= m["minimal_us"])))

    so = report.get("so_vs_opensim")
    print()
    if so is None:
        print("Thoracoscapular SO vs OpenSim: skipped (--skip-opensim)")
    elif "error" in so:
        print("Thoracoscapular SO vs OpenSim: failed: %s" % so["error"][-500:])
    else:
        print("Thoracoscapular SO per frame vs OpenSim %s (%d frames): OpenSim run/frame %.2f ms, marginal %.2f ms; sinew %.4f ms, e2e %.4f ms" % (
            so["opensim_version"], so["frames"], so["opensim_run_per_frame_ms"], so["opensim_marginal_per_frame_ms"] or float("nan"),
            so["sinew_per_frame_ms"], so["sinew_e2e_per_frame_ms"]))
        print("  ratio run/e2e %.0fx, marginal/per-frame %s; goal >= %gx (run/e2e): %s" % (
            so["ratio_run_e2e"], "%.0fx" % so["ratio_marginal"] if so["ratio_marginal"] else "-", GOAL_SO_RATIO, verdict(so["ratio_run_e2e"] >= GOAL_SO_RATIO)))
    print()
    print("load average: start %s, after arm26 %s, end %s (%s cores; above the core count every figure is inflated)" % (
        report["load_at_start"], report["load_after_arm26"], report["load_at_end"], machine["nproc"]))
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
