#!/usr/bin/env python3
"""Speed bench of `sinew hybrid` (issue 14): one 1.2 s walking cycle (0.5-1.7 s of the joint
reaction tutorial's trial) on gait2392 (92 muscles) with its measured GRF and the tutorial's
residual actuators, every human coordinate prescribed and recruited, plus a 2 kg thigh
exoskeleton segment on a FreeJoint relative to femur_r tied by three straps with seed 003's
Table 1 femur constants (kx 160000, ky = kz 1600 N/m; cx 400, cy = cz 40 N s/m), its 6
coordinates integrated (Runge-Kutta-Merson, accuracy 1e-5). Prints sinew's time and its
breakdown; the peer (Moco's MocoInverse on gait, 3.5 min on 8 threads, Moco paper) is not
rerun here. Usage: python3 scripts/bench_hybrid.py [path/to/sinew]
"""
import os
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
TUT = os.path.join(ROOT, "testdata", "opensim-models", "Tutorials", "Estimating_Joint_Reaction_Loads")
SINEW = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "sinew")


def coord(name):
    c = ET.Element("Coordinate", name=name)
    for tag, text in [("default_value", "0"), ("default_speed_value", "0"), ("range", "-10 10"), ("clamped", "false"), ("locked", "false"), ("prescribed", "false")]:
        ET.SubElement(c, tag).text = text
    return c


def frame(name, parent):
    f = ET.Element("PhysicalOffsetFrame", name=name)
    ET.SubElement(f, "socket_parent").text = parent
    ET.SubElement(f, "translation").text = "0 0 0"
    ET.SubElement(f, "orientation").text = "0 0 0"
    return f


def add_exo(src, dst):
    tree = ET.parse(src)
    model = tree.getroot().find("Model")
    bodies = model.find("BodySet").find("objects")
    b = ET.SubElement(bodies, "Body", name="exo_thigh")
    ET.SubElement(b, "mass").text = "2"
    ET.SubElement(b, "mass_center").text = "0.02 -0.2 0.0"
    ET.SubElement(b, "inertia").text = "0.02 0.004 0.02 0 0 0"
    joints = model.find("JointSet").find("objects")
    j = ET.SubElement(joints, "FreeJoint", name="exo_thigh_free")
    ET.SubElement(j, "socket_parent_frame").text = "femur_offset"
    ET.SubElement(j, "socket_child_frame").text = "exo_offset"
    cs = ET.SubElement(j, "coordinates")
    for n in ["exo_rx", "exo_ry", "exo_rz", "exo_tx", "exo_ty", "exo_tz"]:
        cs.append(coord(n))
    fr = ET.SubElement(j, "frames")
    fr.append(frame("femur_offset", "/bodyset/femur_r"))
    fr.append(frame("exo_offset", "/bodyset/exo_thigh"))
    tree.write(dst)


STRAP = """[[strap]]
name = "{name}"
human_body = "femur_r"
human_point_m = {p}
exo_body = "exo_thigh"
exo_point_m = {p}
stiffness_n_per_m = [160000, 1600, 1600]
damping_n_s_per_m = [400, 40, 40]
"""


def main():
    with tempfile.TemporaryDirectory() as tmp:
        model = os.path.join(tmp, "gait2392_exo.osim")
        add_exo(os.path.join(TUT, "subject01_simbody_adjusted_StaticOp.osim"), model)
        exo = os.path.join(tmp, "exo.toml")
        with open(exo, "w") as f:
            for name, p in [("upper", "[0.06, -0.1, 0.0]"), ("lower", "[0.06, -0.3, 0.0]"), ("medial", "[0.0, -0.25, -0.05]")]:
                f.write(STRAP.format(name=name, p=p))
        cmd = [SINEW, "hybrid", "--model", model, "--motion", os.path.join(TUT, "subject01_walk1_Kinematics.sto"), "--ignore-extra-columns",
               "--actuators", os.path.join(TUT, "gait2392_SO_weak_Residual_Actuators.xml"), "--external-loads", os.path.join(TUT, "foot_floor_loads.xml"),
               "--free", "exo_rx,exo_ry,exo_rz,exo_tx,exo_ty,exo_tz", "--exo", exo, "--t-initial", "0.5", "--t-final", "1.7", "--accuracy", "1e-5",
               "--out", os.path.join(tmp, "out")]
        t0 = time.time()
        r = subprocess.run(cmd, capture_output=True, text=True)
        dt = time.time() - t0
        print(r.stdout, r.stderr)
        if r.returncode != 0:
            sys.exit(r.returncode)
        with open(os.path.join(tmp, "out", "subject01_hybrid_straps.sto")) as f:
            lines = f.read().split("endheader")[1].split("\n")
        labels = lines[1].split("\t")
        rows = [[float(v) for v in l.split()] for l in lines[2:] if l.strip()]
        for k, lab in enumerate(labels[1:], start=1):
            print(f"  {lab}: max |.| {max(abs(r[k]) for r in rows):.4g} ({'N' if lab[-2] == 'f' else 'm'})")
        print(f"sinew hybrid, 1.2 s of walking on gait2392 (92 muscles, GRF) with a strapped thigh exoskeleton: {dt:.2f} s wall "
              f"(Moco's MocoInverse on gait: 3.5 min on 8 threads, ratio {210.0 / dt:.0f}x)")


if __name__ == "__main__":
    main()
