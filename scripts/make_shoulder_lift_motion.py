#!/usr/bin/env python3
"""Writes a min-jerk lifting motion for the thorax-locked thoracoscapular shoulder model (seed 003's
EksoVest-like example; testdata has no lifting motion) and the load of the lifted box:

- examples/studies/shoulder_lift_seed003/lift.mot: 3 s at 100 Hz. The arm path is the rising half
  of testdata's tsm_flexion_motion.mot (0 .. 2 s: shoulder_elv -45 -> 120 deg with its scapula and
  clavicle coordinates), re-timed by a min-jerk profile (10 tau^3 - 15 tau^4 + 6 tau^5) up in
  1.5 s and mirrored down in 1.5 s (rows interpolated linearly along the path).
- examples/studies/shoulder_lift_seed003/box.mot and box.xml: a 2 kg box held in the hand:
  19.62 N downward (ground), at the hand-frame point (0, -0.08, 0).

Only data is derived from testdata. Run: python3 scripts/make_shoulder_lift_motion.py
"""
import os
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, "testdata", "opensim-reference", "thoracoscapular", "tsm_flexion_motion.mot")
OUT = os.path.join(ROOT, "examples", "studies", "shoulder_lift_seed003")
DT = 0.01
T_UP = 1.5
BOX_KG = 2.0


def main():
    lines = open(SRC).read().split("\n")
    i = [k for k, l in enumerate(lines) if l.strip().lower().startswith("endheader")][0]
    head = lines[i + 1].split()
    d = np.array([[float(x) for x in l.split()] for l in lines[i + 2:] if l.strip()])
    rise = d[d[:, 0] <= 2.0 + 1e-9]
    path_s = (rise[:, 0] - rise[0, 0]) / (rise[-1, 0] - rise[0, 0])
    t = np.arange(0.0, 2 * T_UP + 1e-9, DT)
    tau = np.clip(np.where(t <= T_UP, t / T_UP, (2 * T_UP - t) / T_UP), 0.0, 1.0)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    rows = np.column_stack([t] + [np.interp(s, path_s, rise[:, c]) for c in range(1, len(head))])
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, "lift.mot"), "w") as f:
        f.write(f"lift\nversion=1\nnRows={len(rows)}\nnColumns={len(head)}\ninDegrees=no\n")
        f.write("# Min-jerk lift along tsm_flexion_motion's rising half, written by scripts/make_shoulder_lift_motion.py\nendheader\n")
        f.write("\t".join(head) + "\n")
        for r in rows:
            f.write("\t".join(f"{x:.10f}" for x in r) + "\n")
    with open(os.path.join(OUT, "box.mot"), "w") as f:
        cols = ["box_force_vx", "box_force_vy", "box_force_vz", "box_force_px", "box_force_py", "box_force_pz", "box_torque_x", "box_torque_y", "box_torque_z"]
        f.write(f"box\nversion=1\nnRows=2\nnColumns={len(cols) + 1}\ninDegrees=no\nendheader\n")
        f.write("time\t" + "\t".join(cols) + "\n")
        for tt in (0.0, 2 * T_UP):
            f.write(f"{tt}\t0\t{-9.81 * BOX_KG}\t0\t0\t-0.08\t0\t0\t0\t0\n")
    open(os.path.join(OUT, "box.xml"), "w").write("""<?xml version="1.0" encoding="UTF-8" ?>
<!-- A 2 kg box held in the hand (scripts/make_shoulder_lift_motion.py). -->
<OpenSimDocument Version="40000">
	<ExternalLoads name="box">
		<objects>
			<ExternalForce name="box"><applied_to_body>hand</applied_to_body><force_expressed_in_body>ground</force_expressed_in_body><point_expressed_in_body>hand</point_expressed_in_body><force_identifier>box_force_v</force_identifier><point_identifier>box_force_p</point_identifier><torque_identifier>box_torque_</torque_identifier><data_source_name>Unassigned</data_source_name></ExternalForce>
		</objects>
		<groups />
		<datafile>box.mot</datafile>
	</ExternalLoads>
</OpenSimDocument>
""")
    k = head.index("shoulder_elv")
    print(f"{len(rows)} rows; shoulder_elv {np.degrees(rows[:, k].min()):.1f} .. {np.degrees(rows[:, k].max()):.1f} deg")


if __name__ == "__main__":
    main()
