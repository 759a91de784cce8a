#!/usr/bin/env python3
"""Builds crates/sinew-analyses/tests/data/smooth_contact.osim with OpenSim 4.6: OpenSim's
bouncing block (testdata/opensim-models/Models/BouncingBlock) with its forces replaced by two
SmoothSphereHalfSpaceForce elements against its platform half space: one on the model's heel
sphere (defaults for the smoothing constants) and one on a new sphere offset on the block (all
properties set). Its reference generalized forces come from scripts/make_state_force_reference.py.
    python3 scripts/make_smooth_contact_model.py
"""
import os

import opensim as osim

# No opensim.log in the data folders (the testdata provenance check lists every file).
osim.Logger.removeFileSink()

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, "testdata", "opensim-models", "Models", "BouncingBlock", "bouncing_block.osim")
OUT = os.path.join(ROOT, "crates", "sinew-analyses", "tests", "data", "smooth_contact.osim")


def build():
    """The bouncing block with the two SmoothSphereHalfSpaceForces (connected, not initialized)."""
    m = osim.Model(SRC)
    m.setName("smooth_contact")
    m.updForceSet().clearAndDestroy()
    cg = m.getContactGeometrySet()
    heel = osim.ContactSphere.safeDownCast(cg.get("heel"))
    platform = osim.ContactHalfSpace.safeDownCast(cg.get("platform"))
    corner = osim.ContactSphere(0.03, osim.Vec3(0.08, -0.06, 0.04), m.getBodySet().get("block"), "corner")
    m.addContactGeometry(corner)

    f1 = osim.SmoothSphereHalfSpaceForce("heel_smooth", heel, platform)
    f1.set_stiffness(1e6)
    f1.set_dissipation(2.0)
    f1.set_static_friction(0.8)
    f1.set_dynamic_friction(0.6)
    f1.set_viscous_friction(0.5)
    m.addForce(f1)

    f2 = osim.SmoothSphereHalfSpaceForce("corner_smooth", corner, platform)
    f2.set_stiffness(3e6)
    f2.set_dissipation(1.0)
    f2.set_static_friction(0.9)
    f2.set_dynamic_friction(0.7)
    f2.set_viscous_friction(0.2)
    f2.set_transition_velocity(0.2)
    f2.set_constant_contact_force(1e-4)
    f2.set_hertz_smoothing(500.0)
    f2.set_hunt_crossley_smoothing(30.0)
    m.addForce(f2)
    m.finalizeConnections()
    return m


def main():
    m = build()
    m.initSystem()
    m.printToXML(OUT)
    print("wrote", OUT)


if __name__ == "__main__":
    main()
