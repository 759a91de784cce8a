#!/usr/bin/env python3
"""OpenSim 4.6 reference values for sinew's muscle force laws.

Writes ../tests/data/muscle_reference.json (relative to this script), read by
tests/muscle_opensim.rs.  Requires `pip install opensim==4.6`.

What is recorded, per case (one muscle element, stored as XML so the Rust test parses it
with `sinew_model::parse_muscle`):

* `points`: [L, L-dot, F(a_1), F(a_2), ...] for the case's `activations` a_k, with
  F = muscle.calcInextensibleTendonActiveFiberForce(state, a), the quantity static
  optimization uses as force per unit activation (a = 1).
* `states` (Millard2012EquilibriumMuscle with ignore_tendon_compliance and RigidTendonMuscle
  only, on every other grid point): [L, L-dot, a, fiber length, pennation angle, tendon
  length, fiber velocity, active fiber force, passive fiber force, fiber force, tendon force]
  after setActivation(a) and realizeDynamics -- the MuscleAnalysis quantities with a rigid tendon.

Synthetic cases put the muscle on a tiny model: a body on a SliderJoint along ground x, the
path from the ground origin to the body origin, so L = q and L-dot = u. The arm26 and
subject_walk_armless cases load those models from the shared OpenSim reference folder
(the repository's testdata/opensim-reference) and sample
coordinate states; each class rename (Object.renameType is process-global) runs in its own
subprocess, as in the reference package.

Usage: python3 make_muscle_reference.py [--out FILE]
"""

import argparse
import json
import math
import os
import random
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import opensim as osim

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE.parent / "tests" / "data" / "muscle_reference.json"


def shared_reference_dir():
    return HERE.parents[2] / "testdata" / "opensim-reference"


def quiet():
    """Errors only, and no automatic 'opensim.log' in the current directory."""
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")


quiet()


# ----------------------------------------------------------------------------------------------
# XML helpers
# ----------------------------------------------------------------------------------------------

def strip_xml(text):
    """Removes comments, the GeometryPath and blank space between elements."""
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    text = re.sub(r"<GeometryPath\b.*?</GeometryPath>", "", text, flags=re.S)
    text = re.sub(r">\s+<", "><", text)
    return text.strip()


def element_block(text, tag, name):
    m = re.search(r"<%s name=\"%s\">.*?</%s>" % (tag, re.escape(name), tag), text, flags=re.S)
    if not m:
        raise KeyError("%s %s" % (tag, name))
    return m.group(0)


# ----------------------------------------------------------------------------------------------
# Synthetic slider model
# ----------------------------------------------------------------------------------------------

def slider_template(workdir):
    """Prints a slider model with a placeholder muscle; returns (text, geometry path xml)."""
    m = osim.Model()
    m.setName("slider")
    g = m.getGround()
    b = osim.Body("b", 1.0, osim.Vec3(0), osim.Inertia(0.1, 0.1, 0.1))
    m.addBody(b)
    j = osim.SliderJoint("s", g, osim.Vec3(0), osim.Vec3(0), b, osim.Vec3(0), osim.Vec3(0))
    m.addJoint(j)
    mus = osim.Millard2012EquilibriumMuscle("m", 1000, 0.1, 0.2, 0.0)
    mus.addNewPathPoint("p0", g, osim.Vec3(0, 0, 0))
    mus.addNewPathPoint("p1", b, osim.Vec3(0, 0, 0))
    m.addForce(mus)
    m.finalizeConnections()
    path = workdir / "template.osim"
    m.printToXML(str(path))
    text = path.read_text()
    block = element_block(text, "Millard2012EquilibriumMuscle", "m")
    gp = re.search(r"<GeometryPath\b.*?</GeometryPath>", block, flags=re.S).group(0)
    return text, block, gp


def grid(params):
    lts, lo, vmax = params["lts"], params["lo"], params["vmax"]
    xs = [-0.3, 0.02, 0.04, 0.2, 0.43, 0.45, 0.7, 1.0, 1.07, 1.3, 2.1]
    vs = [-1.3, -0.95, -0.5, -0.1, 0.0, 0.15, 0.6, 1.1]
    return [(lts + lo * x, lo * vmax * v) for x in xs for v in vs]


def muscle_xml(type_name, common, extra=""):
    body = "".join("<%s>%r</%s>" % (k, v, k) if not isinstance(v, bool) else "<%s>%s</%s>" % (k, str(v).lower(), k)
                   for k, v in common.items())
    return '<%s name="m">%s%s</%s>' % (type_name, body, extra, type_name)


def synthetic_cases():
    """(name, type, muscle xml, grid params, activations, record states)."""
    cases = []
    def common(fmax=1000.0, lo=0.1, lts=0.2, po=0.0, vmax=10.0, **kw):
        d = {"max_isometric_force": fmax, "optimal_fiber_length": lo, "tendon_slack_length": lts,
             "pennation_angle_at_optimal": po, "max_contraction_velocity": vmax}
        d.update(kw)
        return d
    def gp(c):
        return {"lts": c["tendon_slack_length"], "lo": c["optimal_fiber_length"], "vmax": c["max_contraction_velocity"]}

    # Thelen2003Muscle
    c = common(po=0.3)
    cases.append(("thelen_default_pennated", "Thelen2003Muscle", muscle_xml("Thelen2003Muscle", c), gp(c), [1.0, 0.5, 0.05], False))
    c = common(fmax=798.52, lo=0.134, lts=0.143, po=0.20943951)
    extra = ("<FmaxTendonStrain>0.033</FmaxTendonStrain><FmaxMuscleStrain>0.6</FmaxMuscleStrain><KshapeActive>0.5</KshapeActive>"
             "<KshapePassive>4</KshapePassive><Af>0.3</Af><Flen>1.8</Flen>")
    cases.append(("thelen_arm26_like", "Thelen2003Muscle", muscle_xml("Thelen2003Muscle", c, extra), gp(c), [1.0, 0.3], False))
    c = common(lo=0.08, lts=0.25, po=0.0, vmax=8.0, min_control=0.02)
    extra = "<fv_linear_extrap_threshold>0.9</fv_linear_extrap_threshold><minimum_activation>0.02</minimum_activation><Af>0.2</Af><Flen>1.6</Flen>"
    cases.append(("thelen_unpennated_threshold", "Thelen2003Muscle", muscle_xml("Thelen2003Muscle", c, extra), gp(c), [1.0, 0.01], False))
    c = common(po=0.5)
    extra = "<maximum_pennation_angle>1.2</maximum_pennation_angle>"
    cases.append(("thelen_max_pennation", "Thelen2003Muscle", muscle_xml("Thelen2003Muscle", c, extra), gp(c), [1.0], False))

    # Thelen2003Muscle_Deprecated
    c = common(po=0.3)
    cases.append(("deprecated_default", "Thelen2003Muscle_Deprecated", muscle_xml("Thelen2003Muscle_Deprecated", c), gp(c), [1.0, 0.4], False))
    c = common(fmax=624.3, lo=0.1157, lts=0.2723, po=0.0)
    extra = "<FmaxTendonStrain>0.04</FmaxTendonStrain><KshapeActive>0.45</KshapeActive><KshapePassive>5</KshapePassive><damping>0.1</damping>"
    cases.append(("deprecated_unpennated", "Thelen2003Muscle_Deprecated", muscle_xml("Thelen2003Muscle_Deprecated", c, extra), gp(c), [1.0], False))

    # Millard2012EquilibriumMuscle
    c = common(po=0.4, ignore_tendon_compliance=True)
    cases.append(("millard_rigid_pennated", "Millard2012EquilibriumMuscle", muscle_xml("Millard2012EquilibriumMuscle", c), gp(c), [1.0, 0.5], True))
    c = common(po=0.0)
    cases.append(("millard_default_compliant_damped", "Millard2012EquilibriumMuscle", muscle_xml("Millard2012EquilibriumMuscle", c), gp(c), [1.0], False))
    c = common(po=0.2, fiber_damping=0.0)
    cases.append(("millard_classic_hill", "Millard2012EquilibriumMuscle", muscle_xml("Millard2012EquilibriumMuscle", c), gp(c), [1.0, 0.2], False))
    c = common(fmax=557.1, lo=0.1094, lts=0.105, po=0.26422317, vmax=12.0, ignore_tendon_compliance=True, fiber_damping=0.01)
    extra = ("<ActiveForceLengthCurve name=\"m_ActiveForceLengthCurve\"><min_norm_active_fiber_length>0.25</min_norm_active_fiber_length>"
             "<transition_norm_fiber_length>0.77</transition_norm_fiber_length><max_norm_active_fiber_length>1.9</max_norm_active_fiber_length>"
             "<shallow_ascending_slope>0.75</shallow_ascending_slope><minimum_value>0.05</minimum_value></ActiveForceLengthCurve>"
             "<ForceVelocityCurve name=\"m_ForceVelocityCurve\"><concentric_slope_at_vmax>0.1</concentric_slope_at_vmax>"
             "<concentric_slope_near_vmax>0.2</concentric_slope_near_vmax><isometric_slope>4.5</isometric_slope>"
             "<eccentric_slope_at_vmax>0.05</eccentric_slope_at_vmax><eccentric_slope_near_vmax>0.12</eccentric_slope_near_vmax>"
             "<max_eccentric_velocity_force_multiplier>1.6</max_eccentric_velocity_force_multiplier>"
             "<concentric_curviness>0.4</concentric_curviness><eccentric_curviness>0.7</eccentric_curviness></ForceVelocityCurve>"
             "<FiberForceLengthCurve name=\"m_FiberForceLengthCurve\"><strain_at_zero_force>0.05</strain_at_zero_force>"
             "<strain_at_one_norm_force>0.6</strain_at_one_norm_force><stiffness_at_low_force>0.3</stiffness_at_low_force>"
             "<stiffness_at_one_norm_force>4</stiffness_at_one_norm_force><curviness>0.6</curviness></FiberForceLengthCurve>"
             "<TendonForceLengthCurve name=\"m_TendonForceLengthCurve\"><strain_at_one_norm_force>0.04</strain_at_one_norm_force>"
             "<stiffness_at_one_norm_force>40</stiffness_at_one_norm_force><norm_force_at_toe_end>0.6</norm_force_at_toe_end>"
             "<curviness>0.4</curviness></TendonForceLengthCurve>")
    cases.append(("millard_custom_curves_rigid", "Millard2012EquilibriumMuscle", muscle_xml("Millard2012EquilibriumMuscle", c, extra), gp(c), [1.0, 0.3], True))
    c = common(po=0.1, ignore_tendon_compliance=True, ignore_activation_dynamics=True, minimum_activation=0.0, min_control=0.0)
    cases.append(("millard_rigid_no_activation_dynamics", "Millard2012EquilibriumMuscle", muscle_xml("Millard2012EquilibriumMuscle", c), gp(c), [1.0, 0.005], False))

    # RigidTendonMuscle
    c = common(po=0.3)
    cases.append(("rigid_tendon_default", "RigidTendonMuscle", muscle_xml("RigidTendonMuscle", c), gp(c), [1.0, 0.6], True))
    c = common(fmax=300.0, lo=0.05, lts=0.3, po=0.0, vmax=6.0)
    extra = ("<force_velocity_curve><PiecewiseLinearFunction><x>-1 0 1</x><y>0 1 1.6</y></PiecewiseLinearFunction></force_velocity_curve>"
             "<SimmSpline name=\"active_force_length_curve\"><x>0.4 0.8 1 1.3 1.7</x><y>0 0.7 1 0.6 0</y></SimmSpline>")
    cases.append(("rigid_tendon_custom_curves", "RigidTendonMuscle", muscle_xml("RigidTendonMuscle", c, extra), gp(c), [1.0], True))
    return cases


def state_values(mus, s, model, L, V, a, via_controls):
    if via_controls:
        # Activation = control (RigidTendonMuscle, or ignore_activation_dynamics).
        controls = model.updControls(s)
        mus.setControls(osim.Vector(1, a), controls)
        model.setControls(s, controls)
    else:
        mus.setActivation(s, a)
    model.realizeDynamics(s)
    got_a = mus.getActivation(s)
    return [L, V, a, mus.getFiberLength(s), mus.getPennationAngle(s), mus.getTendonLength(s), mus.getFiberVelocity(s),
            mus.getActiveFiberForce(s), mus.getPassiveFiberForce(s), mus.getFiberForce(s), mus.getTendonForce(s)], got_a


def run_synthetic(workdir):
    text, block, gp = slider_template(workdir)
    out = []
    for name, type_name, xml, gparams, activations, with_states in synthetic_cases():
        full = xml.replace("</%s>" % type_name, gp + "</%s>" % type_name)
        path = workdir / ("%s.osim" % name)
        path.write_text(text.replace(block, full))
        model = osim.Model(str(path))
        s = model.initSystem()
        coord = model.getCoordinateSet().get(0)
        mus = osim.Muscle.safeDownCast(model.getForceSet().get("m"))
        assert mus.getConcreteClassName() == type_name, mus.getConcreteClassName()
        points, states = [], []
        for k, (q, u) in enumerate(grid(gparams)):
            coord.setValue(s, q, False)
            coord.setSpeedValue(s, u)
            model.realizeVelocity(s)
            L, V = mus.getLength(s), mus.getLengtheningSpeed(s)
            row = [L, V]
            for a in activations:
                model.realizeVelocity(s)
                row.append(mus.calcInextensibleTendonActiveFiberForce(s, a))
            points.append(row)
            if with_states and k % 3 == 0:
                a = activations[(k // 3) % len(activations)]
                srow, got = state_values(mus, s, model, L, V, a, type_name == "RigidTendonMuscle")
                assert abs(got - a) < 1e-15, (name, got, a)
                states.append(srow)
        case = {"name": name, "type": type_name, "document_version": 40600, "muscle_xml": xml, "defaults_xml": None,
                "activations": activations, "points": points}
        if states:
            case["states"] = states
        out.append(case)
        print("  %-40s %4d points %4d states" % (name, len(points), len(states)), file=sys.stderr)
    return out


# ----------------------------------------------------------------------------------------------
# Real models (each variant in its own process because renameType is global)
# ----------------------------------------------------------------------------------------------

REAL_VARIANTS = [
    # (case prefix, model file relative to the reference folder, renameType from->to or None)
    ("arm26_deprecated", "arm26/arm26.osim", ("Thelen2003Muscle", "Thelen2003Muscle_Deprecated")),
    ("arm26_millard", "arm26/arm26.osim", ("Thelen2003Muscle", "Millard2012EquilibriumMuscle")),
    ("arm26_thelen2003", "arm26/models/arm26_Thelen2003Muscle_minact0p01.osim", None),
    ("arm26_bounds_thelen2003", "arm26/arm26_bounds.osim", None),
    ("walk_armless_millard", "wrapping/subject_walk_armless_18musc.osim", None),
]
# At most this many muscles per real model (keeps the JSON small).
MAX_MUSCLES_PER_MODEL = 8


def run_real_variant(index):
    quiet()
    prefix, rel, rename = REAL_VARIANTS[index]
    ref = shared_reference_dir()
    path = ref / rel
    text = path.read_text()
    version = int(re.search(r'Version="(\d+)"', text).group(1))
    if rename:
        osim.OpenSimObject.renameType(rename[0], rename[1])
    model = osim.Model(str(path))
    s = model.initSystem()
    rng = random.Random(20260901 + index)
    coords = [model.getCoordinateSet().get(i) for i in range(model.getCoordinateSet().getSize())]
    states = []
    for k in range(6):
        vals = []
        for c in coords:
            lo, hi = c.getRangeMin(), c.getRangeMax()
            lo, hi = max(lo, -2.0), min(hi, 2.0)
            vals.append((lo + (hi - lo) * (0.15 + 0.7 * rng.random()), rng.uniform(-3.0, 3.0)))
        states.append(vals)
    defaults = re.search(r"<defaults>.*?</defaults>", text, flags=re.S)
    defaults_xml = None
    cases = []
    fs = model.getForceSet()
    muscles = [fs.get(i) for i in range(fs.getSize()) if osim.Muscle.safeDownCast(fs.get(i)) is not None]
    muscles = muscles[:MAX_MUSCLES_PER_MODEL]
    tag_in_file = rename[0] if rename else None
    for f in muscles:
        mus = osim.Muscle.safeDownCast(f)
        tag = tag_in_file or mus.getConcreteClassName()
        xml = strip_xml(element_block(text, tag, mus.getName()))
        if defaults is not None:
            d = re.search(r"<%s name=\"default\">.*?</%s>" % (tag, tag), defaults.group(0), flags=re.S)
            defaults_xml = strip_xml(d.group(0)) if d else None
        points = []
        for vals in states:
            for c, (q, u) in zip(coords, vals):
                if not c.getLocked(s):
                    c.setValue(s, q, False)
                    c.setSpeedValue(s, u)
            model.realizeVelocity(s)
            L, V = mus.getLength(s), mus.getLengtheningSpeed(s)
            points.append([L, V, mus.calcInextensibleTendonActiveFiberForce(s, 1.0)])
        cases.append({"name": "%s_%s" % (prefix, mus.getName()), "type": mus.getConcreteClassName(),
                      "document_version": version, "muscle_xml": xml, "defaults_xml": defaults_xml,
                      "source": rel, "activations": [1.0], "points": points})
    json.dump(cases, sys.stdout)


def run_real(workdir):
    out = []
    for i, (prefix, rel, _) in enumerate(REAL_VARIANTS):
        if not (shared_reference_dir() / rel).exists():
            print("  skipping %s: %s not found" % (prefix, rel), file=sys.stderr)
            continue
        r = subprocess.run([sys.executable, __file__, "--real-variant", str(i)], capture_output=True, text=True, check=True)
        cases = json.loads(r.stdout)
        print("  %-40s %4d muscles" % (prefix, len(cases)), file=sys.stderr)
        out.extend(cases)
    return out


def round_floats(x):
    """15 significant digits: far below the 1e-9 comparison tolerance, keeps the file small."""
    if isinstance(x, float):
        return float("%.15g" % x) if math.isfinite(x) else x
    if isinstance(x, list):
        return [round_floats(v) for v in x]
    if isinstance(x, dict):
        return {k: round_floats(v) for k, v in x.items()}
    return x


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(DEFAULT_OUT))
    ap.add_argument("--real-variant", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.real_variant is not None:
        run_real_variant(args.real_variant)
        return
    quiet()
    with tempfile.TemporaryDirectory() as d:
        work = Path(d)
        cases = run_synthetic(work) + run_real(work)
    doc = {
        "generator": "crates/sinew-dynamics/scripts/make_muscle_reference.py",
        "opensim_version": osim.GetVersionAndDate(),
        "point_columns": ["length_m", "lengthening_speed_mps", "calcInextensibleTendonActiveFiberForce_N at each of `activations`"],
        "state_columns": ["length_m", "lengthening_speed_mps", "activation", "fiber_length_m", "pennation_angle_rad",
                          "tendon_length_m", "fiber_velocity_mps", "active_fiber_force_n", "passive_fiber_force_n",
                          "fiber_force_n", "tendon_force_n"],
        "cases": cases,
    }
    doc = round_floats(doc)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, separators=(",", ":")) + "\n")
    print("wrote %s (%d cases, %d bytes)" % (out, len(cases), out.stat().st_size), file=sys.stderr)


if __name__ == "__main__":
    main()
