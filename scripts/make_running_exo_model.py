#!/usr/bin/env python3
"""Writes the running example's exoskeleton (seed 003, section 3.3) for the Hamner subject:

- examples/studies/running_exo_seed003/exo_leg_r.osim: an .osim fragment with a right-leg
  exoskeleton: exo_thigh_r (2.0 kg) on a 2-rotation hip joint at the right hip centre (the hip's
  parent frame and rotation order: exo_hip_flex_r about z, then exo_hip_add_r about x, signed as
  hip_flexion_r and hip_adduction_r; no rotation about the thigh's long axis, which point straps
  on that axis could not resist) and
  exo_shank_r (1.5 kg) pinned to exo_thigh_r at the knee (coordinate exo_knee_r about z, signed
  as knee_angle_r). The knee pin sits where the tibia origin is (in the femur frame) at a knee
  angle of -20 deg (OpenSim 4.6 evaluates the knee's coupled translations), so the human knee's
  rolling translation is the strap misalignment it is.
- examples/studies/running_exo_seed003/running_cycle_r.mot: the IK motion of one right gait
  cycle (heel strike to heel strike from the GRF, with 0.1 s either side) plus the exo's hip
  angles = the human hip's and exo_knee_r = knee_angle_r: the exoskeleton's free coordinates start aligned
  with the leg (the hybrid loop integrates them from there; they are not prescribed).

Only data is derived from testdata (model, IK, GRF). Run: python3 scripts/make_running_exo_model.py
"""
import os
import numpy as np
import opensim as osim

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
H = os.path.join(ROOT, "testdata", "opensim-models", "Pipelines", "Hamner")
OUT = os.path.join(ROOT, "examples", "studies", "running_exo_seed003")
MODEL = os.path.join(H, "outputReference", "subject02_registered.osim")
IK = os.path.join(H, "outputReference", "ResultsIK", "subject02_running_ik.mot")
GRF = os.path.join(H, "subject02_running_grf.mot")
KNEE_REF_DEG = -20.0


def read_sto(path):
    lines = open(path).read().split("\n")
    i = [k for k, l in enumerate(lines) if l.strip().lower().startswith("endheader")][0]
    head = lines[i + 1].split()
    data = np.array([[float(x) for x in l.split()] for l in lines[i + 2:] if l.strip()])
    return head, data


def main():
    m = osim.Model(MODEL)
    s = m.initSystem()
    hip = m.getJointSet().get("hip_r")
    pf = osim.PhysicalOffsetFrame.safeDownCast(hip.getParentFrame())
    hip_t = pf.get_translation()
    hip_o = pf.get_orientation()
    m.getCoordinateSet().get("knee_angle_r").setValue(s, np.radians(KNEE_REF_DEG))
    m.realizePosition(s)
    femur = m.getBodySet().get("femur_r")
    tibia = m.getBodySet().get("tibia_r")
    k = tibia.findStationLocationInAnotherFrame(s, osim.Vec3(0, 0, 0), femur)
    knee = [k.get(0), k.get(1), k.get(2)]

    def coord(name):
        return (f'<Coordinate name="{name}"><default_value>0</default_value><default_speed_value>0</default_speed_value>'
                f'<range>-3 3</range><clamped>false</clamped><locked>false</locked><prescribed_function /><prescribed>false</prescribed></Coordinate>')

    def axis(name, c, ax):
        f = '<LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction>' if c else '<Constant name="function"><value>0</value></Constant>'
        return f'<TransformAxis name="{name}"><coordinates>{c}</coordinates><axis>{ax}</axis>{f}</TransformAxis>'

    def v(a):
        return " ".join(f"{x:.12g}" for x in a)

    frag = f"""<?xml version="1.0" encoding="UTF-8" ?>
<!-- Written by scripts/make_running_exo_model.py: a right-leg exoskeleton for the Hamner subject
     (seed 003 section 3.3): thigh and shank segments, a 2-rotation hip (flexion, adduction) and a knee pin. -->
<OpenSimDocument Version="40000">
<Model name="exo_leg_r">
<BodySet name="bodyset"><objects>
<Body name="exo_thigh_r"><mass>2.0</mass><mass_center>0.02 -0.2 0.06</mass_center><inertia>0.03 0.004 0.03 0 0 0</inertia></Body>
<Body name="exo_shank_r"><mass>1.5</mass><mass_center>0.02 -0.18 0.05</mass_center><inertia>0.02 0.003 0.02 0 0 0</inertia></Body>
</objects></BodySet>
<JointSet name="jointset"><objects>
<CustomJoint name="exo_hip_r"><socket_parent_frame>pelvis_exo_offset</socket_parent_frame><socket_child_frame>exo_thigh_r_offset</socket_child_frame>
<coordinates>{coord("exo_hip_flex_r")}{coord("exo_hip_add_r")}</coordinates>
<frames><PhysicalOffsetFrame name="pelvis_exo_offset"><socket_parent>/bodyset/pelvis</socket_parent><translation>{v([hip_t.get(i) for i in range(3)])}</translation><orientation>{v([hip_o.get(i) for i in range(3)])}</orientation></PhysicalOffsetFrame>
<PhysicalOffsetFrame name="exo_thigh_r_offset"><socket_parent>/bodyset/exo_thigh_r</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames>
<SpatialTransform>{axis("rotation1", "exo_hip_flex_r", "0 0 1")}{axis("rotation2", "exo_hip_add_r", "1 0 0")}{axis("rotation3", "", "0 1 0")}{axis("translation1", "", "1 0 0")}{axis("translation2", "", "0 1 0")}{axis("translation3", "", "0 0 1")}</SpatialTransform></CustomJoint>
<PinJoint name="exo_knee_r"><socket_parent_frame>exo_thigh_knee_offset</socket_parent_frame><socket_child_frame>exo_shank_r_offset</socket_child_frame>
<coordinates>{coord("exo_knee_r")}</coordinates>
<frames><PhysicalOffsetFrame name="exo_thigh_knee_offset"><socket_parent>/bodyset/exo_thigh_r</socket_parent><translation>{v(knee)}</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
<PhysicalOffsetFrame name="exo_shank_r_offset"><socket_parent>/bodyset/exo_shank_r</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame></frames></PinJoint>
</objects></JointSet>
</Model>
</OpenSimDocument>
"""
    os.makedirs(OUT, exist_ok=True)
    open(os.path.join(OUT, "exo_leg_r.osim"), "w").write(frag)

    # One right gait cycle from the GRF (vertical force above 20 N), 0.1 s either side.
    gh, g = read_sto(GRF)
    vy = g[:, gh.index("ground_force_vy")]
    on = np.where((vy[1:] > 20) & (vy[:-1] <= 20))[0] + 1
    strikes = g[on, 0]
    t0, t1 = strikes[1], strikes[2]
    ih, ik = read_sto(IK)
    keep = (ik[:, 0] >= t0 - 0.1 - 1e-9) & (ik[:, 0] <= t1 + 0.1 + 1e-9)
    rows = ik[keep]
    pairs = [("exo_hip_flex_r", "hip_flexion_r"), ("exo_hip_add_r", "hip_adduction_r"), ("exo_knee_r", "knee_angle_r")]
    head = ih + [e for e, _ in pairs]
    rows = np.hstack([rows] + [rows[:, [ih.index(h)]] for _, h in pairs])
    with open(os.path.join(OUT, "running_cycle_r.mot"), "w") as f:
        f.write("Coordinates\nversion=1\n")
        f.write(f"nRows={len(rows)}\nnColumns={len(head)}\ninDegrees=yes\n")
        f.write(f"# Hamner subject02 running IK, right heel strikes at {t0:.4f} and {t1:.4f} s (GRF), plus the exo's initial angles.\n")
        f.write("endheader\n" + "\t".join(head) + "\n")
        for r in rows:
            f.write("\t".join(f"{x:.8f}" for x in r) + "\n")
    print(f"hip centre {v([hip_t.get(i) for i in range(3)])}, knee pin {v(knee)}; cycle {t0:.4f} .. {t1:.4f} s, {len(rows)} rows")


if __name__ == "__main__":
    main()
