#!/usr/bin/env python3
"""Writes a min-jerk squat of gait10dof18musc (testdata Pipelines/Gait10dof18musc subject01) for the
squat example of seed 003 section 3.2 (testdata has no squat), with its predicted ground reactions:

- examples/studies/squat_seed003/squat.mot: 3 s, 100 Hz: standing -> squat -> standing, the depth
  s(t) a min-jerk profile (10 tau^3 - 15 tau^4 + 6 tau^5 down in 1.5 s, mirrored up), both legs
  alike: hip_flexion 70 s deg, knee_angle -95 s deg, ankle_angle 25 s deg, pelvis_tilt -20 s deg,
  lumbar_extension 0; pelvis_tx, pelvis_ty such that the calcn origins stay where they are when
  standing (feet fixed on the floor; OpenSim 4.6 computes the positions).
- examples/studies/squat_seed003/squat_grf.mot and squat_grf.xml: the ground reactions that make
  the motion dynamically consistent (seed 003's equivalent-force transformation): the whole
  body's rate of linear and angular momentum (OpenSim 4.6's centre of mass and central momentum,
  1 ms central differences of the pose) minus gravity is the ground's force and moment; each foot
  carries half the force, at the centre of pressure on the floor line (the standing calcn origin
  height) whose moment matches. With these loads the pelvis residuals vanish up to the finite
  differences and the motion's splining.

Only data is derived from testdata (the model). Run: python3 scripts/make_squat_motion.py
"""
import os
import numpy as np
import opensim as osim

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODEL = os.path.join(ROOT, "testdata", "opensim-models", "Pipelines", "Gait10dof18musc", "OutputReference", "subject01.osim")
OUT = os.path.join(ROOT, "examples", "studies", "squat_seed003")
DT = 0.01
T_DOWN = 1.5
PEAK_DEG = {"hip_flexion": 70.0, "knee_angle": -95.0, "ankle_angle": 25.0}
TILT_DEG = -20.0


def depth(t):
    tau = np.clip(np.where(t <= T_DOWN, t / T_DOWN, (2 * T_DOWN - t) / T_DOWN), 0.0, 1.0)
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5


def main():
    m = osim.Model(MODEL)
    s = m.initSystem()
    cs = m.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    calcn = m.getBodySet().get("calcn_r")
    pelvis = m.getBodySet().get("pelvis")

    def set_angles(d):
        for n in names:
            cs.get(n).setValue(s, 0.0, False)
        cs.get("pelvis_tilt").setValue(s, np.radians(TILT_DEG * d), False)
        for side in "rl":
            for k, v in PEAK_DEG.items():
                cs.get(f"{k}_{side}").setValue(s, np.radians(v * d), False)
        m.realizePosition(s)

    set_angles(0.0)
    p0 = calcn.getPositionInGround(s)
    stand = np.array([p0.get(0), p0.get(1)])
    t = np.arange(0.0, 2 * T_DOWN + 1e-9, DT)

    def pose(ti):
        set_angles(float(depth(ti)))
        p = calcn.getPositionInGround(s)
        cs.get("pelvis_tx").setValue(s, stand[0] - p.get(0), False)
        cs.get("pelvis_ty").setValue(s, stand[1] - p.get(1), False)
        return np.array([cs.get(n).getValue(s) for n in names])

    # Speeds and accelerations by central differences of the pose with a 1 ms step (the depth
    # profile is evaluated off the sample times, clamped at rest outside 0 .. 3 s).
    H = 1e-3
    q = np.array([pose(ti) for ti in t])
    qp = np.array([pose(ti + H) for ti in t])
    qm = np.array([pose(ti - H) for ti in t])
    u = (qp - qm) / (2 * H)
    a = (qp - 2 * q + qm) / H**2
    # Equivalent force: the whole body's momentum rate minus gravity. Linear: m (a_com - g);
    # angular about the ground origin: d/dt (H_com + r_com x m v_com) - r_com x m g, from the
    # central momentum (OpenSim 4.6) by 1 ms central differences of the pose.
    matter = m.getMatterSubsystem()
    mass = m.getTotalMass(s)
    g = np.array([0.0, -9.80665])

    def momentum(ti):
        qq = pose(ti)
        for k, n in enumerate(names):
            cs.get(n).setValue(s, qq[k], False)
        m.realizePosition(s)
        # speeds by central differences of the pose
        qa, qb = pose(ti + H), pose(ti - H)
        for k, n in enumerate(names):
            cs.get(n).setValue(s, qq[k], False)
            cs.get(n).setSpeedValue(s, (qa[k] - qb[k]) / (2 * H))
        m.realizeVelocity(s)
        c = m.calcMassCenterPosition(s)
        v = m.calcMassCenterVelocity(s)
        hc = matter.calcSystemCentralMomentum(s).get(0)
        rc = np.array([c.get(0), c.get(1)])
        vc = np.array([v.get(0), v.get(1)])
        # z angular momentum about the ground origin
        hz = hc.get(2) + mass * (rc[0] * vc[1] - rc[1] * vc[0])
        return rc, vc, hz

    grf = np.zeros((len(t), 6))  # per foot: fx fy fz, px py pz (both feet alike)
    for i, ti in enumerate(t):
        rc, vc, hz = momentum(ti)
        _, vp, hp = momentum(ti + H)
        _, vm, hm = momentum(ti - H)
        acc = (vp - vm) / (2 * H)
        dh = (hp - hm) / (2 * H)
        f = mass * (acc - g)
        mz = dh - mass * (rc[0] * g[1] - rc[1] * g[0])
        py = stand[1]
        px = (mz + py * f[0]) / f[1]
        grf[i] = [f[0] / 2, f[1] / 2, 0.0, px, py, 0.0]
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, "squat.mot"), "w") as f:
        f.write("Coordinates\nversion=1\n")
        f.write(f"nRows={len(t)}\nnColumns={len(names) + 1}\ninDegrees=yes\n")
        f.write("# Min-jerk squat of gait10dof18musc, written by scripts/make_squat_motion.py\nendheader\n")
        f.write("time\t" + "\t".join(names) + "\n")
        for i in range(len(t)):
            row = [np.degrees(q[i, k]) if cs.get(n).getMotionType() == 1 else q[i, k] for k, n in enumerate(names)]
            f.write(f"{t[i]:.4f}\t" + "\t".join(f"{x:.10f}" for x in row) + "\n")
    cols = ["ground_force_vx", "ground_force_vy", "ground_force_vz", "ground_force_px", "ground_force_py", "ground_force_pz",
            "1_ground_force_vx", "1_ground_force_vy", "1_ground_force_vz", "1_ground_force_px", "1_ground_force_py", "1_ground_force_pz",
            "ground_torque_x", "ground_torque_y", "ground_torque_z", "1_ground_torque_x", "1_ground_torque_y", "1_ground_torque_z"]
    zr = calcn.getPositionInGround(s).get(2)
    zl = m.getBodySet().get("calcn_l").getPositionInGround(s).get(2)
    with open(os.path.join(OUT, "squat_grf.mot"), "w") as f:
        f.write("squat_grf.mot\nversion=1\n")
        f.write(f"nRows={len(t)}\nnColumns={len(cols) + 1}\ninDegrees=yes\nendheader\n")
        f.write("time\t" + "\t".join(cols) + "\n")
        for i in range(len(t)):
            g = grf[i]
            r = [g[0], g[1], 0.0, g[3], g[4], zr, g[0], g[1], 0.0, g[3], g[4], zl] + [0.0] * 6
            f.write(f"{t[i]:.4f}\t" + "\t".join(f"{x:.10f}" for x in r) + "\n")
    xml = """<?xml version="1.0" encoding="UTF-8" ?>
<!-- Predicted ground reactions of squat.mot (scripts/make_squat_motion.py): half the equivalent force on each foot. -->
<OpenSimDocument Version="40000">
	<ExternalLoads name="SquatGRF">
		<objects>
			<ExternalForce name="right"><applied_to_body>calcn_r</applied_to_body><force_expressed_in_body>ground</force_expressed_in_body><point_expressed_in_body>ground</point_expressed_in_body><force_identifier>ground_force_v</force_identifier><point_identifier>ground_force_p</point_identifier><torque_identifier>ground_torque_</torque_identifier><data_source_name>Unassigned</data_source_name></ExternalForce>
			<ExternalForce name="left"><applied_to_body>calcn_l</applied_to_body><force_expressed_in_body>ground</force_expressed_in_body><point_expressed_in_body>ground</point_expressed_in_body><force_identifier>1_ground_force_v</force_identifier><point_identifier>1_ground_force_p</point_identifier><torque_identifier>1_ground_torque_</torque_identifier><data_source_name>Unassigned</data_source_name></ExternalForce>
		</objects>
		<groups />
		<datafile>squat_grf.mot</datafile>
	</ExternalLoads>
</OpenSimDocument>
"""
    open(os.path.join(OUT, "squat_grf.xml"), "w").write(xml)
    print(f"{len(t)} rows; standing calcn at {stand}; peak vertical GRF per foot {grf[:, 1].max():.1f} N, min {grf[:, 1].min():.1f} N; COP x {grf[:, 3].min():.3f} .. {grf[:, 3].max():.3f} m")


if __name__ == "__main__":
    main()
