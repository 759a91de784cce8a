#!/usr/bin/env python3
"""Generalized forces of OpenSim 4.6's state-dependent force elements at random states, for
crates/sinew-analyses/tests/conformance_state_forces.rs.

For every CoordinateLimitForce, BushingForce, PointToPointSpring, HuntCrossleyForce and
SmoothSphereHalfSpaceForce (and the other KINDS) of the
models below, at several random states (q, u), the force's generalized force is
    tau_ID(force disabled) - tau_ID(force enabled)
with OpenSim's InverseDynamicsSolver on zero accelerations (constraints ignored, as the ID
tool does; everything else in the model cancels in the difference). For models with contact,
the vertical coordinate is set so that the lowest contact sphere penetrates its half space by
1 to 10 mm. Writes crates/sinew-analyses/tests/data/state_forces.json. Run from the repository root:
    python3 scripts/make_state_force_reference.py
"""
import json
import math
import os
import random

import opensim as osim

# No opensim.log in the data folders (the testdata provenance check lists every file).
osim.Logger.removeFileSink()

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = os.path.join(ROOT, "testdata", "opensim-models", "Models")
OUT = os.path.join(ROOT, "crates", "sinew-analyses", "tests", "data", "state_forces.json")
CASES = [
    # (model, states, joint-angle noise rad, translation noise m, speed range)
    ("BouncingBlock/bouncing_block.osim", 8, 1.0, 0.05, 1.0),
    ("ToyLanding/ToyLandingModel.osim", 8, 0.3, 0.02, 0.5),
    ("Gait10dof18musc/subject01_metabolics_spring.osim", 6, 0.6, 0.02, 1.0),
    # Written by scripts/make_extra_forces_model.py (kinds no opensim-models file uses).
    ("crates/sinew-analyses/tests/data/extra_forces.osim", 8, 1.5, 0.05, 2.0),
    # Written by scripts/make_smooth_contact_model.py (SmoothSphereHalfSpaceForce).
    ("crates/sinew-analyses/tests/data/smooth_contact.osim", 8, 0.3, 0.02, 0.5),
]
KINDS = {"CoordinateLimitForce", "BushingForce", "PointToPointSpring", "HuntCrossleyForce", "SpringGeneralizedForce",
         "ExpressionBasedCoordinateForce", "Ligament", "PrescribedForce", "ExpressionBasedBushingForce",
         "SmoothSphereHalfSpaceForce"}
# Coordinates that move the contact spheres up (+1) or the half space up (-1); clamped
# coordinates may stop short, so the next one takes the rest.
VERTICAL = [("yTranslation", 1.0), ("pelvis_ty", 1.0), ("platform_ty", -1.0)]


def u_indices(s, coords):
    """Mobility index of each coordinate: the entry of U that its speed sets."""
    out = {}
    for c in coords:
        for k in coords:
            k.setSpeedValue(s, 0.0)
        c.setSpeedValue(s, 1.0)
        u = s.getU()
        out[c.getName()] = next(i for i in range(u.size()) if u.get(i) == 1.0)
    return out


def lowest_contact_depth(m, s, only=None):
    """Largest penetration R + p_x over sphere/half-space pairs of the ContactGeometrySet
    (spheres named `only`, if given)."""
    cg = m.getContactGeometrySet()
    spheres, halves = [], []
    for i in range(cg.getSize()):
        g = cg.get(i)
        if g.getConcreteClassName() == "ContactSphere" and only in (None, g.getName()):
            spheres.append(osim.ContactSphere.safeDownCast(g))
        elif g.getConcreteClassName() == "ContactHalfSpace":
            halves.append(g)
    best = None
    for h in halves:
        x_gh = h.getFrame().getTransformInGround(s).compose(h.getTransform())
        for sp in spheres:
            c = sp.getFrame().getTransformInGround(s).shiftFrameStationToBase(sp.get_location())
            p = x_gh.shiftBaseStationToFrame(c)
            d = sp.getRadius() + p.get(0)
            best = d if best is None else max(best, d)
    return best


def main():
    osim.Logger.setLevelString("error")
    rng = random.Random(20261216)
    out = {}
    for rel, nstates, ang, tr, speed in CASES:
        path = os.path.join(ROOT, rel) if rel.startswith("crates/") else os.path.join(MODELS, rel)
        cwd = os.getcwd()
        os.chdir(os.path.dirname(path))
        m = osim.Model(path)
        s = m.initSystem()
        os.chdir(cwd)
        coords = [m.getCoordinateSet().get(i) for i in range(m.getCoordinateSet().getSize())]
        fs = m.getForceSet()
        targets = [fs.get(i) for i in range(fs.getSize()) if fs.get(i).getConcreteClassName() in KINDS and fs.get(i).get_appliesForce()]
        by_name = {c.getName(): c for c in coords}
        vertical = [(by_name[n], sign) for n, sign in VERTICAL if n in by_name]
        limits = [f for f in targets if f.getConcreteClassName() == "CoordinateLimitForce"]
        has_contact = any(f.getConcreteClassName() in ("HuntCrossleyForce", "SmoothSphereHalfSpaceForce") for f in targets)
        solver = osim.InverseDynamicsSolver(m)
        ui = u_indices(s, coords)
        states = []
        for k in range(nstates):
            for c in coords:
                noise = ang if c.getMotionType() == 1 else tr  # 1 = Rotational
                c.setValue(s, c.getDefaultValue() + rng.uniform(-noise, noise), False)
                c.setSpeedValue(s, rng.uniform(-speed, speed))
            # Coordinate limits: put the coordinate near or beyond a limit in 2 of 3 states
            # (inside the transition and beyond it).
            for f in limits:
                f = osim.CoordinateLimitForce.safeDownCast(f)
                c = by_name[f.getPropertyByName("coordinate").toString()]
                w = math.pi / 180 if c.getMotionType() == 1 else 1.0
                t = f.getPropertyByName("transition").toString()
                t = w * float(t)
                up = w * float(f.getPropertyByName("upper_limit").toString())
                lo = w * float(f.getPropertyByName("lower_limit").toString())
                off = rng.uniform(-t, 3 * t)
                if k % 3 == 0:
                    c.setValue(s, up + off, False)
                elif k % 3 == 1:
                    c.setValue(s, lo - off, False)
            if has_contact:
                target = rng.uniform(0.001, 0.01)
                # smooth_contact: every other state puts its block-corner sphere into contact.
                only = "corner" if rel.endswith("smooth_contact.osim") and k % 2 == 1 else None
                # The half space may be tilted: iterate (locked coordinates do not move).
                for _ in range(30):
                    for c, sign in vertical:
                        m.realizePosition(s)
                        d = lowest_contact_depth(m, s, only)
                        c.setValue(s, c.getValue(s) + sign * (d - target), False)
                m.realizePosition(s)
                assert abs(lowest_contact_depth(m, s, only) - target) < 1e-9, rel
            s.setTime(rng.uniform(0.0, 2.0))
            m.realizeVelocity(s)
            udot = osim.Vector(s.getNU(), 0.0)
            forces = {}
            for f in targets:
                f.setAppliesForce(s, True)
                on = solver.solve(s, udot)
                f.setAppliesForce(s, False)
                off = solver.solve(s, udot)
                f.setAppliesForce(s, True)
                forces[f.getName()] = {c.getName(): off.get(ui[c.getName()]) - on.get(ui[c.getName()]) for c in coords}
            states.append({
                "t": s.getTime(),
                "q": {c.getName(): c.getValue(s) for c in coords},
                "u": {c.getName(): c.getSpeedValue(s) for c in coords},
                "forces": forces,
            })
        out[rel] = {"opensim_version": osim.GetVersion(), "force_types": {f.getName(): f.getConcreteClassName() for f in targets}, "states": states}
        nz = sum(1 for st in states for f in st["forces"].values() if any(abs(v) > 0 for v in f.values()))
        print(rel, len(targets), "forces,", nz, "nonzero force-states of", len(states) * len(targets))
    with open(OUT, "w") as fh:
        json.dump(out, fh, indent=1, sort_keys=True)
        fh.write("\n")
    print("wrote", OUT)


if __name__ == "__main__":
    main()
