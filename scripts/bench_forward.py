"""Forward-simulation speed: OpenSim 4.6 and sinew on the same model, controls and accuracy.

arm26 (6 Thelen2003 muscles with wrapping, 2 coordinates), constant excitations, muscles
equilibrated at t = 0, simulated for T_FINAL seconds with Runge-Kutta-Merson at each accuracy.
OpenSim: Manager.integrate (the ForwardTool's integration, without its file output), timed
around the integration only. sinew: `sinew forward` (release build), its own timing of the
integration (it prints it) and the whole process (model load, output file included).
Prints wall times, the ratio and the real-time factor (simulated / wall seconds).

Run from the repository root after `cargo build --release -p sinew-cli`:
    python3 scripts/bench_forward.py
"""
import os
import re
import subprocess
import tempfile
import time

import opensim as osim

osim.Logger.setLevelString("error")
here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(here)
model_path = os.path.join(repo, "testdata", "opensim-models", "Models", "Arm26", "arm26.osim")
sinew = os.path.join(repo, "target", "release", "sinew")
EXCITATIONS = {"TRIlong": 0.3, "TRIlat": 0.2, "TRImed": 0.1, "BIClong": 0.6, "BICshort": 0.5, "BRA": 0.4}
T_FINAL = 1.0
REPEATS = 3


def opensim_run(accuracy):
    model = osim.Model(model_path)
    c = osim.PrescribedController()
    for name, value in EXCITATIONS.items():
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
    elbow = model.getCoordinateSet().get("r_elbow_flex").getValue(s)
    return dt, elbow


def sinew_run(accuracy, controls, out):
    t0 = time.perf_counter()
    r = subprocess.run([sinew, "forward", "--model", model_path, "--controls", controls, "--t-final", str(T_FINAL),
                        "--accuracy", str(accuracy), "--out", out], capture_output=True, text=True, check=True)
    total = time.perf_counter() - t0
    m = re.search(r"([0-9.]+) s wall", r.stdout)
    steps = re.search(r"\((\d+) steps", r.stdout).group(1)
    with open(os.path.join(out, "arm26_states.sto")) as f:
        lines = f.read().strip().splitlines()
    header = lines[[i for i, l in enumerate(lines) if l.strip() == "endheader"][0] + 1].split("\t")
    last = [float(v) for v in lines[-1].split()]
    elbow = last[header.index("/jointset/r_elbow/r_elbow_flex/value")]
    return float(m.group(1)), total, int(steps), elbow


def main():
    tmp = tempfile.mkdtemp(prefix="sinew_bench_forward_")
    controls = os.path.join(tmp, "controls.sto")
    names = list(EXCITATIONS)
    with open(controls, "w") as f:
        f.write("controls\nversion=1\nnRows=2\nnColumns=%d\ninDegrees=no\nendheader\n" % (len(names) + 1))
        f.write("\t".join(["time"] + names) + "\n")
        for t in (0.0, T_FINAL):
            f.write("\t".join([str(t)] + [str(EXCITATIONS[n]) for n in names]) + "\n")
    print("arm26, constant excitations, %.1f s simulated, best of %d" % (T_FINAL, REPEATS))
    print("%-9s %12s %12s %12s %8s %12s %12s %14s" % ("accuracy", "OpenSim s", "sinew s", "sinew proc s", "ratio", "OpenSim RTF", "sinew RTF", "elbow diff rad"))
    for acc in (1e-5, 1e-7, 1e-9):
        o = min((opensim_run(acc) for _ in range(REPEATS)), key=lambda r: r[0])
        s = min((sinew_run(acc, controls, tmp) for _ in range(REPEATS)), key=lambda r: r[0])
        print("%-9g %12.4f %12.4f %12.4f %8.1f %12.2f %12.2f %14.2e" % (acc, o[0], s[0], s[1], o[0] / s[0], T_FINAL / o[0], T_FINAL / s[0], abs(o[1] - s[3])))


if __name__ == "__main__":
    main()
