#!/usr/bin/env python3
"""Writes the hybrid-simulation test models and motion into
crates/sinew-simulation/tests/data/hybrid/ (no OpenSim needed; the models load in OpenSim 4.6):

- thigh_exo_free.osim: a thigh (8 kg) on a hip PinJoint to ground, a hip CoordinateActuator,
  and an exoskeleton segment (2 kg) on a FreeJoint to ground, whose frame coincides with the
  thigh's at hip angle 0 (tied by straps in the test);
- thigh_exo_weld.osim: the same exoskeleton welded to the thigh (the rigid reference);
- thigh_only.osim and exo_fragment.osim: the thigh alone, and the exoskeleton segment with its
  FreeJoint as an .osim fragment (`sinew hybrid --exo-bodies`), which merge into thigh_exo_free;
- hip_swing.mot: hip flexion 0.4 (1 - cos(2 pi t)) rad over 1 s at 100 Hz.
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "crates", "sinew-simulation", "tests", "data", "hybrid")


def coord(name, default=0.0, rng="-10 10"):
    return f"""<Coordinate name="{name}"><default_value>{default}</default_value><default_speed_value>0</default_speed_value>
<range>{rng}</range><clamped>false</clamped><locked>false</locked><prescribed_function /><prescribed>false</prescribed></Coordinate>"""


def frame(name, parent, t):
    return f"""<PhysicalOffsetFrame name="{name}"><socket_parent>{parent}</socket_parent><translation>{t}</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>"""


def body(name, mass, com, inertia):
    return f"""<Body name="{name}"><mass>{mass}</mass><mass_center>{com}</mass_center><inertia>{inertia}</inertia></Body>"""


EXO_BODY = body("exo", 2, "0.03 -0.22 0.05", "0.02 0.004 0.02 0 0 0")


def model(name, exo_joint, exo_body=True):
    return f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
<Model name="{name}">
<Ground name="ground" />
<gravity>0 -9.80665 0</gravity>
<BodySet name="bodyset"><objects>
{body("thigh", 8, "0 -0.2 0", "0.12 0.02 0.12 0 0 0")}
{EXO_BODY if exo_body else ""}
</objects><groups /></BodySet>
<JointSet name="jointset"><objects>
<PinJoint name="hip"><socket_parent_frame>ground_offset</socket_parent_frame><socket_child_frame>thigh_offset</socket_child_frame>
<coordinates>{coord("hip_flexion", 0, "-2 2")}</coordinates>
<frames>{frame("ground_offset", "/ground", "0 1 0")}{frame("thigh_offset", "/bodyset/thigh", "0 0 0")}</frames></PinJoint>
{exo_joint}
</objects><groups /></JointSet>
<ForceSet name="forceset"><objects>
<CoordinateActuator name="hip_motor"><appliesForce>true</appliesForce><min_control>-Inf</min_control><max_control>Inf</max_control>
<coordinate>hip_flexion</coordinate><optimal_force>100</optimal_force></CoordinateActuator>
</objects><groups /></ForceSet>
</Model>
</OpenSimDocument>
"""


free = f"""<FreeJoint name="exo_free"><socket_parent_frame>ground_offset</socket_parent_frame><socket_child_frame>exo_offset</socket_child_frame>
<coordinates>{coord("exo_rx")}{coord("exo_ry")}{coord("exo_rz")}{coord("exo_tx")}{coord("exo_ty")}{coord("exo_tz")}</coordinates>
<frames>{frame("ground_offset", "/ground", "0 1 0")}{frame("exo_offset", "/bodyset/exo", "0 0 0")}</frames></FreeJoint>"""
weld = f"""<WeldJoint name="exo_weld"><socket_parent_frame>thigh_offset</socket_parent_frame><socket_child_frame>exo_offset</socket_child_frame>
<frames>{frame("thigh_offset", "/bodyset/thigh", "0 0 0")}{frame("exo_offset", "/bodyset/exo", "0 0 0")}</frames></WeldJoint>"""

os.makedirs(OUT, exist_ok=True)
with open(os.path.join(OUT, "thigh_exo_free.osim"), "w") as f:
    f.write(model("thigh_exo_free", free))
with open(os.path.join(OUT, "thigh_exo_weld.osim"), "w") as f:
    f.write(model("thigh_exo_weld", weld))
with open(os.path.join(OUT, "thigh_only.osim"), "w") as f:
    f.write(model("thigh_exo_free", "", exo_body=False))
with open(os.path.join(OUT, "exo_fragment.osim"), "w") as f:
    f.write(f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
<Model name="exo_fragment">
<BodySet name="bodyset"><objects>
{EXO_BODY}
</objects></BodySet>
<JointSet name="jointset"><objects>
{free}
</objects></JointSet>
</Model>
</OpenSimDocument>
""")
rows = [(i / 100.0, 0.4 * (1 - math.cos(2 * math.pi * i / 100.0))) for i in range(101)]
with open(os.path.join(OUT, "hip_swing.mot"), "w") as f:
    f.write(f"hip_swing\nversion=1\nnRows={len(rows)}\nnColumns=2\ninDegrees=yes\nendheader\ntime\thip_flexion\n")
    for t, q in rows:
        f.write(f"{t:.6f}\t{math.degrees(q):.12f}\n")
