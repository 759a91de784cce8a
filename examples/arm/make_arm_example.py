#!/usr/bin/env python3
"""Generates sinew's elbow-and-wrist example model ``arm.osim`` (seed 001's elbow-wrist exosuit).

Run from anywhere (the output is written next to this script)::

    python3 examples/arm/make_arm_example.py

Standard library only; deterministic output. It extends the elbow example
(``examples/elbow/make_elbow_example.py``, whose anthropometry, elbow muscles, paths and wrap
cylinders it reuses unchanged) with a hand:

* ``forearm`` is now the forearm alone (de Leva 1996 forearm segment), and ``hand`` (de Leva's
  hand segment, wrist to 3rd metacarpale, fingers extended) hangs from it on the ``PinJoint``
  ``wrist`` at the wrist joint centre, 0.2689 m below the elbow, with one coordinate
  ``wrist_flexion`` about +z (-70..70 deg; positive flexes the palm, which faces forward in the
  anatomical position, toward +x), so the hand moves like the forearm for positive angles.
* five wrist muscles with Holzbaur, Murray and Delp (2005) Table 2 strengths, fibre lengths and
  pennation: flexor carpi radialis (FCR) and ulnaris (FCU), extensor carpi radialis longus (ECRL)
  and brevis (ECRB), extensor carpi ulnaris (ECU), plus the finger flexors FDS and FDP each lumped
  into one muscle (there are no finger joints), from the humeral epicondyles (FDP: the ulna) over the wrist
  (via points at the retinacula on the distal forearm, about 1.2-1.5 cm from the flexion axis,
  the range of the wrist moment arms Gonzalez et al. 1997 J Biomech 30:705-712 measured) to the
  metacarpal bases. Tendon slack lengths are computed, as for the elbow flexors, so that each
  fibre is optimal at 90 deg elbow flexion with the wrist neutral (Holzbaur's are kept in the
  table for reference: his longer forearm paths do not fit these straight lines).

Frames: x anterior, y superior, z lateral (right arm), as in the elbow example.
"""

import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "elbow"))
import make_elbow_example as E  # noqa: E402

FOREARM_LEN = E.FOREARM["length"]
FOREARM_ONLY = E.segment(E.FOREARM, 0.0)
# Hand frame: origin at the wrist joint centre.
HAND = E.segment(E.HAND, 0.0)
WRIST_IN_FOREARM = (0.0, -FOREARM_LEN, 0.0)
WRIST_RANGE_DEG = (-70.0, 70.0)
WRIST_LTS_ELBOW_DEG = 90.0

WY = -FOREARM_LEN  # wrist centre height in the forearm frame
WRIST_MUSCLES = [
    # name, F0 [N], l0 [m], pennation [deg], Holzbaur lts [m] (for reference; None if lumped)
    ("FCR", 74.0, 0.063, 3.0, 0.244),
    ("FCU", 129.0, 0.051, 12.0, 0.265),
    ("ECRL", 304.9, 0.081, 0.0, 0.224),
    ("ECRB", 100.5, 0.058, 9.0, 0.223),
    ("ECU", 93.2, 0.062, 4.0, 0.2285),
    # Finger flexors, each lumped into one wrist-crossing muscle (no finger joints): strengths of
    # the order of the sums of Holzbaur's four compartments, fibre length and pennation typical of
    # them. They carry much of a palm-held load's wrist moment (holding it is a grip).
    ("FDS", 380.0, 0.075, 5.0, None),
    ("FDP", 470.0, 0.070, 7.0, None),
]
WRIST_PATHS = {
    # Flexors: medial epicondyle (common flexor origin) -> anterior wrist (flexor retinaculum) ->
    # palmar metacarpal bases (2nd for FCR, pisiform/5th for FCU).
    "FCR": [("humerus", 0.004, E.EY + 0.005, -0.030), ("forearm", 0.014, WY + 0.015, -0.004), ("hand", 0.010, -0.030, -0.002)],
    "FCU": [("humerus", 0.000, E.EY + 0.002, -0.032), ("forearm", 0.012, WY + 0.015, -0.016), ("hand", 0.008, -0.012, -0.016)],
    # Extensors: lateral supracondylar ridge / lateral epicondyle -> dorsal wrist (extensor
    # retinaculum) -> dorsal metacarpal bases (2nd for ECRL, 3rd for ECRB, 5th for ECU).
    "ECRL": [("humerus", 0.010, E.EY + 0.040, 0.026), ("forearm", -0.012, WY + 0.015, 0.012), ("hand", -0.010, -0.030, 0.010)],
    "ECRB": [("humerus", 0.004, E.EY + 0.004, 0.028), ("forearm", -0.013, WY + 0.015, 0.006), ("hand", -0.010, -0.032, 0.002)],
    "ECU": [("humerus", -0.004, E.EY + 0.002, 0.026), ("forearm", -0.012, WY + 0.015, -0.014), ("hand", -0.008, -0.030, -0.014)],
    # FDS from the medial epicondyle, FDP from the proximal ulna, both through the carpal tunnel
    # to the palm (metacarpal heads).
    "FDS": [("humerus", 0.004, E.EY + 0.003, -0.028), ("forearm", 0.016, WY + 0.012, -0.006), ("hand", 0.014, -0.055, -0.004)],
    "FDP": [("forearm", 0.005, -0.060, -0.010), ("forearm", 0.015, WY + 0.012, -0.008), ("hand", 0.013, -0.058, -0.006)],
}


def point_in_humerus(point, elbow_rad, wrist_rad):
    """A path point in the humerus (= ground) frame at the given joint angles."""
    frame, x, y, z = point
    if frame in ("ground", "humerus"):
        return (x, y, z)
    if frame == "hand":
        c, s = math.cos(wrist_rad), math.sin(wrist_rad)
        x, y = WRIST_IN_FOREARM[0] + c * x - s * y, WRIST_IN_FOREARM[1] + s * x + c * y
    return E.point_in_humerus(("forearm", x, y, z), elbow_rad)


def wrist_tendon_slack_length(name, l0, penn_deg):
    pts = [point_in_humerus(p, math.radians(WRIST_LTS_ELBOW_DEG), 0.0) for p in WRIST_PATHS[name]]
    length = sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))
    return round(length - l0 * math.cos(math.radians(penn_deg)), 4)


def wrist_joint_xml():
    lo, hi = (math.radians(d) for d in WRIST_RANGE_DEG)
    return E.pin_joint_xml("wrist", "forearm", "hand", "wrist_flexion", "0", (lo, hi), WRIST_IN_FOREARM)


def model_xml():
    E.PATHS.update(WRIST_PATHS)
    mh, yh, ih = E.HUMERUS
    mf, yf, if_ = FOREARM_ONLY
    mk, yk, ik = HAND
    joints = E.joints_xml().replace("\t\t\t</objects>\n\t\t\t<groups />\n\t\t</JointSet>\n", wrist_joint_xml() + "\t\t\t</objects>\n\t\t\t<groups />\n\t\t</JointSet>\n")
    elbow_muscles = "".join(E.muscle_xml(n, f0, l0, E.tendon_slack_length(n, l0, p, h, k), p) for n, f0, l0, p, h, k in E.MUSCLES)
    wrist_muscles = "".join(E.muscle_xml(n, f0, l0, wrist_tendon_slack_length(n, l0, p), p) for n, f0, l0, p, _ in WRIST_MUSCLES)
    return (
        '<?xml version="1.0" encoding="UTF-8" ?>\n'
        "<!-- Generated by make_arm_example.py (sinew); do not edit by hand. -->\n"
        '<OpenSimDocument Version="40000">\n'
        '\t<Model name="sinew_arm">\n'
        '\t\t<Ground name="ground">\n'
        "\t\t\t<attached_geometry />\n"
        '\t\t\t<WrapObjectSet name="wrapobjectset">\n\t\t\t\t<objects />\n\t\t\t\t<groups />\n\t\t\t</WrapObjectSet>\n'
        "\t\t</Ground>\n"
        f"\t\t<gravity>{E.vec(0.0, -E.GRAVITY, 0.0)}</gravity>\n"
        "\t\t<credits>sinew project; generated by examples/arm/make_arm_example.py</credits>\n"
        "\t\t<publications>Segment parameters: de Leva 1996 J Biomech 29:1223-1230 (male, 75 kg). "
        "Muscle parameters: Holzbaur, Murray and Delp 2005 Ann Biomed Eng 33:829-840 "
        "(tendon slack lengths partly adjusted to this geometry). "
        "Moment-arm targets: Murray, Delp and Buchanan 1995 J Biomech 28:513-525; Gonzalez et al. 1997 J Biomech 30:705-712.</publications>\n"
        "\t\t<length_units>meters</length_units>\n"
        "\t\t<force_units>N</force_units>\n"
        '\t\t<BodySet name="bodyset">\n'
        "\t\t\t<objects>\n"
        + E.body_xml("humerus", mh, yh, ih)
        + E.body_xml("forearm", mf, yf, if_)
        + E.body_xml("hand", mk, yk, ik)
        + "\t\t\t</objects>\n"
        "\t\t\t<groups />\n"
        "\t\t</BodySet>\n"
        + joints
        + '\t\t<ControllerSet name="controllerset">\n\t\t\t<objects />\n\t\t\t<groups />\n\t\t</ControllerSet>\n'
        '\t\t<ConstraintSet name="constraintset">\n\t\t\t<objects />\n\t\t\t<groups />\n\t\t</ConstraintSet>\n'
        '\t\t<ForceSet name="forceset">\n'
        "\t\t\t<objects>\n"
        + elbow_muscles
        + wrist_muscles
        + "\t\t\t</objects>\n"
        "\t\t\t<groups />\n"
        "\t\t</ForceSet>\n"
        '\t\t<MarkerSet name="markerset">\n\t\t\t<objects />\n\t\t\t<groups />\n\t\t</MarkerSet>\n'
        "\t</Model>\n"
        "</OpenSimDocument>\n"
    )


def main():
    with open(os.path.join(HERE, "arm.osim"), "w", newline="\n") as f:
        f.write(model_xml())
    for name, mass_y_i in (("forearm", FOREARM_ONLY), ("hand", HAND)):
        m, y, i = mass_y_i
        print(f"{name}: mass {m:.4f} kg, com y {y:.4f} m, I {i[0]:.6f} {i[1]:.6f} {i[2]:.6f} kg m^2")
    for n, f0, l0, p, h in WRIST_MUSCLES:
        ref = f"Holzbaur {h:.4f}" if h is not None else "lumped"
        print(f"{n:<5} F0 {f0:6.1f} N  l0 {l0:.4f} m  lts {wrist_tendon_slack_length(n, l0, p):.4f} m ({ref})  pennation {p:g} deg")
    print("wrote arm.osim")


if __name__ == "__main__":
    main()
