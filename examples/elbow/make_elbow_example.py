#!/usr/bin/env python3
"""Generates sinew's own elbow example: ``elbow.osim`` and ``elbow_flexion.mot``.

Run from anywhere (the outputs are written next to this script)::

    python3 examples/elbow/make_elbow_example.py

Only the Python standard library is used, so the files can be regenerated on any
machine; the output is byte-for-byte deterministic.

The model is a right upper arm and forearm of a 75 kg adult male in OpenSim 4.0
(document version 40000) XML:

* ``ground``; ``humerus`` welded to ground (``shoulder_fixed``) with its origin at
  the glenohumeral joint centre, arm hanging vertically;
* ``forearm`` (ulna + radius + hand lumped into one rigid body) on the ``PinJoint``
  ``elbow`` with one coordinate ``elbow_flexion`` (0..150 deg);
* seven ``Millard2012EquilibriumMuscle`` elbow muscles with a rigid tendon and no
  activation dynamics (the form static optimization uses);
* a ``WrapCylinder`` about the elbow axis on the humerus for the triceps (posterior,
  over the olecranon) and one for biceps/brachialis (anterior, over the distal
  humerus and brachialis bulk near full extension).

Frames (OpenSim convention, right arm, anatomical position): x anterior, y superior,
z lateral (to the subject's right).  The elbow axis is +z, so a positive
``elbow_flexion`` swings the forearm, which hangs along -y at 0 deg, forward (+x).
"""

import math
import os

# ---------------------------------------------------------------------------
# Anthropometry.
# de Leva P. (1996) "Adjustments to Zatsiorsky-Seluyanov's segment inertia
# parameters", J Biomech 29(9):1223-1230, Table 4, MALE columns:
#   segment   endpoints    length [mm]  mass [% body]  CM [% length from   r_sag  r_trans  r_long
#                                                      proximal endpoint]  [% length]
#   upper arm SJC - EJC       281.7        2.71            57.72           28.5   26.9     15.8
#   forearm   EJC - WJC       268.9        1.62            45.74           27.6   26.5     12.1
#   hand      WJC - MET3       86.2        0.61            79.00           62.8   51.3     40.1
# (SJC/EJC/WJC: shoulder/elbow/wrist joint centres, MET3: 3rd metacarpale.)
# The segment lengths are de Leva's mean values (his reference male: 73.0 kg,
# 1.741 m); the masses are scaled to a 75 kg subject.
# Axes: de Leva's "sagittal" radius is about the antero-posterior axis (x), the
# "transverse" radius about the medio-lateral axis (z, the flexion axis), the
# "longitudinal" radius about the segment's long axis (y).
# ---------------------------------------------------------------------------
BODY_MASS_KG = 75.0

UPPER_ARM = dict(length=0.2817, mass_frac=0.0271, com_frac=0.5772, r_sag=0.285, r_trans=0.269, r_long=0.158)
FOREARM = dict(length=0.2689, mass_frac=0.0162, com_frac=0.4574, r_sag=0.276, r_trans=0.265, r_long=0.121)
HAND = dict(length=0.0862, mass_frac=0.0061, com_frac=0.7900, r_sag=0.628, r_trans=0.513, r_long=0.401)

GRAVITY = 9.80665  # standard gravity [m/s^2]


def segment(seg, y_proximal):
    """Mass, COM (y; the segment hangs along -y from y_proximal) and principal
    moments of inertia about its own COM [Ixx, Iyy, Izz] of one de Leva segment."""
    m = BODY_MASS_KG * seg["mass_frac"]
    length = seg["length"]
    y_com = y_proximal - seg["com_frac"] * length
    ixx = m * (seg["r_sag"] * length) ** 2
    iyy = m * (seg["r_long"] * length) ** 2
    izz = m * (seg["r_trans"] * length) ** 2
    return m, y_com, (ixx, iyy, izz)


def lump(parts):
    """Combines collinear segments (COMs on the y axis) with the parallel-axis theorem."""
    m = sum(p[0] for p in parts)
    y = sum(p[0] * p[1] for p in parts) / m
    ixx = sum(p[2][0] + p[0] * (p[1] - y) ** 2 for p in parts)
    iyy = sum(p[2][1] for p in parts)  # all COMs lie on the y axis
    izz = sum(p[2][2] + p[0] * (p[1] - y) ** 2 for p in parts)
    return m, y, (ixx, iyy, izz)


HUMERUS_LEN = UPPER_ARM["length"]
# Humerus frame: origin at the glenohumeral joint centre.
HUMERUS = segment(UPPER_ARM, 0.0)
# Forearm frame: origin at the elbow joint centre; the wrist joint centre is at
# y = -forearm length, the hand continues distally (neutral wrist, fingers extended).
FOREARM_HAND = lump([segment(FOREARM, 0.0), segment(HAND, -FOREARM["length"])])
ELBOW_IN_HUMERUS = (0.0, -HUMERUS_LEN, 0.0)

ELBOW_RANGE_DEG = (0.0, 150.0)
ELBOW_DEFAULT_DEG = 90.0

# ---------------------------------------------------------------------------
# Muscle-tendon parameters.
# F0 (max isometric force), l0 (optimal fibre length) and the pennation angle at
# l0 are those of Holzbaur K.R.S., Murray W.M., Delp S.L. (2005) "A model of the
# upper extremity for simulating musculoskeletal surgery and analyzing
# neuromuscular control", Ann Biomed Eng 33(6):829-840, Table 2 (there in cm,
# N and degrees).  The tendon slack length lts is Holzbaur's where it keeps the
# rigid-tendon fibre length inside about 0.55..1.3 l0 over 0..150 deg on our
# geometry (BRA and the three triceps heads).  For BIClong, BICshort and BRD our
# simplified paths (fixed shoulder, no humeral-head wrap, straight lines, de Leva
# segment lengths) differ too much from Holzbaur's for his lts to fit (with his
# values the fibres would shorten to 0.15 (BIClong), 0.43 (BICshort) and 0.39
# (BRD) l0 at 150 deg), so lts is COMPUTED below
# (`tendon_slack_length`) as the value that makes the fibre exactly optimal
# (L_MTU - lts = l0 cos(pennation)) at LTS_REFERENCE_DEG = 70 deg of flexion:
# the angle at which Holzbaur's own brachialis lts reaches l0 in this geometry,
# so all flexors share the same operating point.  Holzbaur's lts for those three
# is kept in the table for reference.
# The maximum contraction velocity is Millard's default, 10 l0/s.
# ---------------------------------------------------------------------------
LTS_REFERENCE_DEG = 70.0
MUSCLES = [
    # name,      F0 [N], l0 [m], pennation [deg], Holzbaur lts [m], use Holzbaur lts?
    ("BIClong", 624.3, 0.116, 0.0, 0.272, False),
    ("BICshort", 435.6, 0.132, 0.0, 0.192, False),
    ("BRA", 987.3, 0.086, 0.0, 0.054, True),
    ("BRD", 261.3, 0.173, 0.0, 0.133, False),
    ("TRIlong", 798.5, 0.134, 12.0, 0.143, True),
    ("TRIlat", 624.3, 0.114, 9.0, 0.098, True),
    ("TRImed", 624.3, 0.114, 9.0, 0.091, True),
]

# ---------------------------------------------------------------------------
# Muscle paths.  Points are (frame, x, y, z) in metres; "ground" and "humerus"
# share the glenohumeral origin (the shoulder is welded), "forearm" has its
# origin at the elbow joint centre.  Attachment sites follow standard anatomy
# (e.g. Gray's Anatomy, 41st ed.) placed on the de Leva segment lengths; their
# offsets from the bone axes were chosen so that the moment arms fall in the
# ranges measured on cadaver arms by Murray, Delp & Buchanan (1995) J Biomech
# 28(5):513-525 and Murray, Buchanan & Delp (2000) J Biomech 33(8):943-952:
# BIC about 2 cm at full extension rising to about 4-4.5 cm near 90-100 deg,
# BRA about 1-2.5 cm, BRD the largest (about 2 cm at extension to about 6 cm),
# triceps about 2 cm, nearly constant.
# ---------------------------------------------------------------------------
EY = -HUMERUS_LEN  # elbow centre height in the humerus frame
# Where a path crosses a wrap cylinder, the two points either side of it are
# given the same z: OpenSim's cylinder wrap places the tangent points' z
# unevenly when the path also runs along the axis, which makes the length jump
# (by ~2 mm for a 2 mm z change) the moment the wrap engages.

PATHS = {
    # Long head: supraglenoid tubercle (scapula, expressed in ground) over the
    # humeral head into the intertubercular (bicipital) groove, to the radial
    # tuberosity.
    "BIClong": [
        ("ground", -0.004, 0.026, -0.018),   # supraglenoid tubercle
        ("humerus", 0.022, 0.008, 0.010),    # over the head, top of the groove
        ("humerus", 0.020, -0.050, 0.004),   # bottom of the groove
        ("forearm", 0.008, -0.045, 0.004),   # radial tuberosity
    ],
    # Short head: coracoid process tip (scapula, in ground) to the radial tuberosity.
    "BICshort": [
        ("ground", 0.030, 0.004, -0.032),    # coracoid process tip
        ("humerus", 0.022, -0.100, 0.002),   # anterior mid-humerus (beside coracobrachialis)
        ("forearm", 0.008, -0.045, 0.002),   # radial tuberosity
    ],
    # Brachialis: anterior distal half of the humeral shaft to the ulnar tuberosity.
    "BRA": [
        ("humerus", 0.008, EY + 0.130, 0.000),  # anterior humeral shaft
        ("forearm", 0.004, -0.030, 0.000),      # ulnar tuberosity / coronoid process
    ],
    # Brachioradialis: lateral supracondylar ridge to the radial styloid.
    "BRD": [
        ("humerus", 0.015, EY + 0.055, 0.022),  # lateral supracondylar ridge
        ("forearm", 0.015, -0.255, 0.022),      # radial styloid process
    ],
    # Triceps long head: infraglenoid tubercle (scapula, in ground) to the olecranon.
    "TRIlong": [
        ("ground", -0.014, -0.030, -0.014),     # infraglenoid tubercle
        ("humerus", -0.024, EY + 0.080, -0.004),  # posterior distal humerus (common tendon)
        ("forearm", -0.022, 0.008, -0.004),     # olecranon
    ],
    # Triceps lateral head: posterior humerus above the radial groove to the olecranon.
    "TRIlat": [
        ("humerus", -0.008, -0.090, 0.008),     # posterolateral proximal shaft
        ("humerus", -0.024, EY + 0.080, 0.000),  # posterior distal humerus (common tendon)
        ("forearm", -0.022, 0.008, 0.000),      # olecranon
    ],
    # Triceps medial head: posterior humerus below the radial groove to the olecranon.
    "TRImed": [
        ("humerus", -0.010, -0.120, -0.008),    # posteromedial shaft
        ("humerus", -0.022, EY + 0.080, -0.004),  # posterior distal humerus (common tendon)
        ("forearm", -0.022, 0.008, -0.004),     # olecranon
    ],
}

# Wrap cylinders on the humerus, axis along the elbow axis (z), centred on the
# elbow joint centre.  TRI_olecranon: the triceps tendon slides over the
# posterior distal humerus/olecranon (radius about the distance of the
# olecranon's tendon groove from the flexion axis, ~2 cm); wraps only on the
# posterior (-x) side.  FLEX_anterior: biceps and brachialis pass over the
# anterior distal humerus and the brachialis belly near full extension; wraps
# only on the anterior (+x) side.
WRAPS = [
    # name, radius [m], length [m], quadrant, muscles
    ("TRI_olecranon", 0.019, 0.08, "-x", ("TRIlong", "TRIlat", "TRImed")),
    ("FLEX_anterior", 0.016, 0.08, "+x", ("BIClong", "BICshort", "BRA")),
]


def point_in_humerus(point, flexion_rad):
    """A path point expressed in the humerus (= ground) frame at a flexion angle."""
    frame, x, y, z = point
    if frame in ("ground", "humerus"):
        return (x, y, z)
    c, s = math.cos(flexion_rad), math.sin(flexion_rad)
    return (ELBOW_IN_HUMERUS[0] + c * x - s * y, ELBOW_IN_HUMERUS[1] + s * x + c * y, ELBOW_IN_HUMERUS[2] + z)


def straight_mtu_length(name, flexion_deg):
    """Length of the straight-line path; raises if a wrap cylinder of the muscle
    would be touched (then the straight-line length would be wrong)."""
    q = math.radians(flexion_deg)
    pts = [point_in_humerus(p, q) for p in PATHS[name]]
    for wname, radius, _, quadrant, users in WRAPS:
        if name not in users:
            continue
        for a, b in zip(pts, pts[1:]):
            # distance of the segment from the cylinder axis (z through the elbow centre)
            ax, ay = a[0] - ELBOW_IN_HUMERUS[0], a[1] - ELBOW_IN_HUMERUS[1]
            bx, by = b[0] - ELBOW_IN_HUMERUS[0], b[1] - ELBOW_IN_HUMERUS[1]
            dx, dy = bx - ax, by - ay
            t = max(0.0, min(1.0, -(ax * dx + ay * dy) / (dx * dx + dy * dy)))
            if math.hypot(ax + t * dx, ay + t * dy) <= radius:
                raise ValueError(f"{name} touches {wname} at {flexion_deg} deg")
    return sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))


def tendon_slack_length(name, l0, penn_deg, holzbaur_lts, use_holzbaur):
    if use_holzbaur:
        return holzbaur_lts
    lts = straight_mtu_length(name, LTS_REFERENCE_DEG) - l0 * math.cos(math.radians(penn_deg))
    return round(lts, 4)  # 0.1 mm

# ---------------------------------------------------------------------------
# Motion: elbow flexion 120 deg -> 30 deg -> 120 deg in 3 s, cosine profile,
# 100 Hz (301 rows including both ends).
# ---------------------------------------------------------------------------
MOT_DURATION_S = 3.0
MOT_RATE_HZ = 100
MOT_HIGH_DEG = 120.0
MOT_LOW_DEG = 30.0


def fmt(x):
    """Shortest round-trip repr, with -0 written as 0."""
    if x == 0:
        return "0"
    r = repr(float(x))
    return r[:-2] if r.endswith(".0") else r


def vec(*xs):
    return " ".join(fmt(x) for x in xs)


def offset_frame(name, parent, translation=(0.0, 0.0, 0.0), indent="\t\t\t\t\t\t"):
    return (
        f'{indent}<PhysicalOffsetFrame name="{name}">\n'
        f"{indent}\t<socket_parent>{parent}</socket_parent>\n"
        f"{indent}\t<translation>{vec(*translation)}</translation>\n"
        f"{indent}\t<orientation>0 0 0</orientation>\n"
        f"{indent}</PhysicalOffsetFrame>\n"
    )


def wrap_set_xml(body):
    wraps = [w for w in WRAPS if body == "humerus"]
    if not wraps:
        return "\t\t\t\t\t<WrapObjectSet name=\"wrapobjectset\">\n\t\t\t\t\t\t<objects />\n\t\t\t\t\t\t<groups />\n\t\t\t\t\t</WrapObjectSet>\n"
    out = ['\t\t\t\t\t<WrapObjectSet name="wrapobjectset">\n', "\t\t\t\t\t\t<objects>\n"]
    for name, radius, length, quadrant, _ in wraps:
        out.append(
            f'\t\t\t\t\t\t\t<WrapCylinder name="{name}">\n'
            "\t\t\t\t\t\t\t\t<active>true</active>\n"
            "\t\t\t\t\t\t\t\t<xyz_body_rotation>0 0 0</xyz_body_rotation>\n"
            f"\t\t\t\t\t\t\t\t<translation>{vec(*ELBOW_IN_HUMERUS)}</translation>\n"
            f"\t\t\t\t\t\t\t\t<quadrant>{quadrant}</quadrant>\n"
            f"\t\t\t\t\t\t\t\t<radius>{fmt(radius)}</radius>\n"
            f"\t\t\t\t\t\t\t\t<length>{fmt(length)}</length>\n"
            "\t\t\t\t\t\t\t</WrapCylinder>\n"
        )
    out.append("\t\t\t\t\t\t</objects>\n\t\t\t\t\t\t<groups />\n\t\t\t\t\t</WrapObjectSet>\n")
    return "".join(out)


def body_xml(name, mass, y_com, inertia):
    return (
        f'\t\t\t\t<Body name="{name}">\n'
        "\t\t\t\t\t<attached_geometry />\n"
        + wrap_set_xml(name)
        + f"\t\t\t\t\t<mass>{fmt(round(mass, 6))}</mass>\n"
        f"\t\t\t\t\t<mass_center>{vec(0.0, round(y_com, 6), 0.0)}</mass_center>\n"
        f"\t\t\t\t\t<inertia>{vec(*(round(i, 8) for i in inertia), 0.0, 0.0, 0.0)}</inertia>\n"
        "\t\t\t\t</Body>\n"
    )


def pin_joint_xml(name, parent, child, coord, default, range_rad, translation):
    """A PinJoint `name` from `parent` (its frame offset by `translation`) to `child`, with one
    clamped coordinate (`default` already formatted, range in rad)."""
    return (
        f'\t\t\t\t<PinJoint name="{name}">\n'
        f"\t\t\t\t\t<socket_parent_frame>{parent}_{name}</socket_parent_frame>\n"
        f"\t\t\t\t\t<socket_child_frame>{child}_{name}</socket_child_frame>\n"
        "\t\t\t\t\t<coordinates>\n"
        f'\t\t\t\t\t\t<Coordinate name="{coord}">\n'
        f"\t\t\t\t\t\t\t<default_value>{default}</default_value>\n"
        "\t\t\t\t\t\t\t<default_speed_value>0</default_speed_value>\n"
        f"\t\t\t\t\t\t\t<range>{vec(*range_rad)}</range>\n"
        "\t\t\t\t\t\t\t<clamped>true</clamped>\n"
        "\t\t\t\t\t\t\t<locked>false</locked>\n"
        "\t\t\t\t\t\t\t<prescribed_function />\n"
        "\t\t\t\t\t\t\t<prescribed>false</prescribed>\n"
        "\t\t\t\t\t\t</Coordinate>\n"
        "\t\t\t\t\t</coordinates>\n"
        "\t\t\t\t\t<frames>\n"
        + offset_frame(f"{parent}_{name}", f"/bodyset/{parent}", translation)
        + offset_frame(f"{child}_{name}", f"/bodyset/{child}")
        + "\t\t\t\t\t</frames>\n"
        "\t\t\t\t</PinJoint>\n"
    )


def joints_xml():
    lo, hi = (math.radians(d) for d in ELBOW_RANGE_DEG)
    return (
        '\t\t<JointSet name="jointset">\n'
        "\t\t\t<objects>\n"
        '\t\t\t\t<WeldJoint name="shoulder_fixed">\n'
        "\t\t\t\t\t<socket_parent_frame>ground_offset</socket_parent_frame>\n"
        "\t\t\t\t\t<socket_child_frame>humerus_offset</socket_child_frame>\n"
        "\t\t\t\t\t<frames>\n"
        + offset_frame("ground_offset", "/ground")
        + offset_frame("humerus_offset", "/bodyset/humerus")
        + "\t\t\t\t\t</frames>\n"
        "\t\t\t\t</WeldJoint>\n"
        + pin_joint_xml("elbow", "humerus", "forearm", "elbow_flexion", fmt(math.radians(ELBOW_DEFAULT_DEG)), (lo, hi), ELBOW_IN_HUMERUS)
        + "\t\t\t</objects>\n"
        "\t\t\t<groups />\n"
        "\t\t</JointSet>\n"
    )


def frame_path(frame):
    return "/ground" if frame == "ground" else f"/bodyset/{frame}"


def muscle_xml(name, f0, l0, lts, penn_deg):
    points = PATHS[name]
    wraps = [w[0] for w in WRAPS if name in w[4]]
    out = [
        f'\t\t\t\t<Millard2012EquilibriumMuscle name="{name}">\n',
        "\t\t\t\t\t<appliesForce>true</appliesForce>\n",
        '\t\t\t\t\t<GeometryPath name="geometrypath">\n',
        "\t\t\t\t\t\t<PathPointSet>\n",
        "\t\t\t\t\t\t\t<objects>\n",
    ]
    for i, (frame, x, y, z) in enumerate(points, 1):
        out.append(
            f'\t\t\t\t\t\t\t\t<PathPoint name="{name}-P{i}">\n'
            f"\t\t\t\t\t\t\t\t\t<socket_parent_frame>{frame_path(frame)}</socket_parent_frame>\n"
            f"\t\t\t\t\t\t\t\t\t<location>{vec(round(x, 6), round(y, 6), round(z, 6))}</location>\n"
            "\t\t\t\t\t\t\t\t</PathPoint>\n"
        )
    out.append("\t\t\t\t\t\t\t</objects>\n\t\t\t\t\t\t\t<groups />\n\t\t\t\t\t\t</PathPointSet>\n")
    if wraps:
        out.append("\t\t\t\t\t\t<PathWrapSet>\n\t\t\t\t\t\t\t<objects>\n")
        for i, w in enumerate(wraps, 1):
            out.append(
                f'\t\t\t\t\t\t\t\t<PathWrap name="pathwrap{i}">\n'
                f"\t\t\t\t\t\t\t\t\t<wrap_object>{w}</wrap_object>\n"
                "\t\t\t\t\t\t\t\t\t<method>hybrid</method>\n"
                "\t\t\t\t\t\t\t\t\t<range>-1 -1</range>\n"
                "\t\t\t\t\t\t\t\t</PathWrap>\n"
            )
        out.append("\t\t\t\t\t\t\t</objects>\n\t\t\t\t\t\t\t<groups />\n\t\t\t\t\t\t</PathWrapSet>\n")
    out.append(
        "\t\t\t\t\t</GeometryPath>\n"
        f"\t\t\t\t\t<max_isometric_force>{fmt(f0)}</max_isometric_force>\n"
        f"\t\t\t\t\t<optimal_fiber_length>{fmt(l0)}</optimal_fiber_length>\n"
        f"\t\t\t\t\t<tendon_slack_length>{fmt(lts)}</tendon_slack_length>\n"
        f"\t\t\t\t\t<pennation_angle_at_optimal>{fmt(round(math.radians(penn_deg), 10))}</pennation_angle_at_optimal>\n"
        "\t\t\t\t\t<max_contraction_velocity>10</max_contraction_velocity>\n"
        "\t\t\t\t\t<ignore_tendon_compliance>true</ignore_tendon_compliance>\n"
        "\t\t\t\t\t<ignore_activation_dynamics>true</ignore_activation_dynamics>\n"
        f"\t\t\t\t</Millard2012EquilibriumMuscle>\n"
    )
    return "".join(out)


def model_xml():
    mh, yh, ih = HUMERUS
    mf, yf, if_ = FOREARM_HAND
    return (
        '<?xml version="1.0" encoding="UTF-8" ?>\n'
        "<!-- Generated by make_elbow_example.py (sinew); do not edit by hand. -->\n"
        '<OpenSimDocument Version="40000">\n'
        '\t<Model name="sinew_elbow">\n'
        '\t\t<Ground name="ground">\n'
        "\t\t\t<attached_geometry />\n"
        '\t\t\t<WrapObjectSet name="wrapobjectset">\n\t\t\t\t<objects />\n\t\t\t\t<groups />\n\t\t\t</WrapObjectSet>\n'
        "\t\t</Ground>\n"
        f"\t\t<gravity>{vec(0.0, -GRAVITY, 0.0)}</gravity>\n"
        "\t\t<credits>sinew project; generated by examples/elbow/make_elbow_example.py</credits>\n"
        "\t\t<publications>Segment parameters: de Leva 1996 J Biomech 29:1223-1230 (male, 75 kg). "
        "Muscle parameters: Holzbaur, Murray and Delp 2005 Ann Biomed Eng 33:829-840 "
        "(tendon slack lengths partly adjusted to this geometry). "
        "Moment-arm targets: Murray, Delp and Buchanan 1995 J Biomech 28:513-525.</publications>\n"
        "\t\t<length_units>meters</length_units>\n"
        "\t\t<force_units>N</force_units>\n"
        '\t\t<BodySet name="bodyset">\n'
        "\t\t\t<objects>\n"
        + body_xml("humerus", mh, yh, ih)
        + body_xml("forearm", mf, yf, if_)
        + "\t\t\t</objects>\n"
        "\t\t\t<groups />\n"
        "\t\t</BodySet>\n"
        + joints_xml()
        + '\t\t<ControllerSet name="controllerset">\n\t\t\t<objects />\n\t\t\t<groups />\n\t\t</ControllerSet>\n'
        '\t\t<ConstraintSet name="constraintset">\n\t\t\t<objects />\n\t\t\t<groups />\n\t\t</ConstraintSet>\n'
        '\t\t<ForceSet name="forceset">\n'
        "\t\t\t<objects>\n"
        + "".join(muscle_xml(n, f0, l0, tendon_slack_length(n, l0, p, h, k), p) for n, f0, l0, p, h, k in MUSCLES)
        + "\t\t\t</objects>\n"
        "\t\t\t<groups />\n"
        "\t\t</ForceSet>\n"
        '\t\t<MarkerSet name="markerset">\n\t\t\t<objects />\n\t\t\t<groups />\n\t\t</MarkerSet>\n'
        "\t</Model>\n"
        "</OpenSimDocument>\n"
    )


def motion_rows():
    n = int(round(MOT_DURATION_S * MOT_RATE_HZ)) + 1
    mid = 0.5 * (MOT_HIGH_DEG + MOT_LOW_DEG)
    amp = 0.5 * (MOT_HIGH_DEG - MOT_LOW_DEG)
    rows = []
    for i in range(n):
        t = i / MOT_RATE_HZ
        q = mid + amp * math.cos(2.0 * math.pi * t / MOT_DURATION_S)
        rows.append((t, q))
    return rows


def motion_text():
    rows = motion_rows()
    head = (
        "elbow_flexion\n"
        "version=1\n"
        f"nRows={len(rows)}\n"
        "nColumns=2\n"
        "inDegrees=yes\n"
        "endheader\n"
        "time\telbow_flexion\n"
    )
    return head + "".join(f"{t:.2f}\t{q:.8f}\n" for t, q in rows)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "elbow.osim"), "w", newline="\n") as f:
        f.write(model_xml())
    with open(os.path.join(here, "elbow_flexion.mot"), "w", newline="\n") as f:
        f.write(motion_text())
    mh, yh, ih = HUMERUS
    mf, yf, if_ = FOREARM_HAND
    print(f"humerus: mass {mh:.4f} kg, com y {yh:.4f} m, I {ih[0]:.6f} {ih[1]:.6f} {ih[2]:.6f} kg m^2")
    print(f"forearm: mass {mf:.4f} kg, com y {yf:.4f} m, I {if_[0]:.6f} {if_[1]:.6f} {if_[2]:.6f} kg m^2")
    for n, f0, l0, p, h, k in MUSCLES:
        lts = tendon_slack_length(n, l0, p, h, k)
        print(f"{n:<9} F0 {f0:6.1f} N  l0 {l0:.4f} m  lts {lts:.4f} m ({'Holzbaur 2005' if k else f'l0 at {LTS_REFERENCE_DEG:g} deg; Holzbaur {h:.4f}'})  pennation {p:g} deg")
    print("wrote elbow.osim and elbow_flexion.mot")


if __name__ == "__main__":
    main()
