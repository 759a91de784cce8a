"""Writes the dropped-block models of `crates/sinew-simulation/tests/hybrid_contact.rs` with
OpenSim 4.6: a 2 kg block on a FreeJoint, dropped from 0.3 m with a sideways and spinning
initial speed onto the ground half-space (plane y = 0, solid below), with four ContactSpheres
at its lower corners.

- `block_bare.osim`: no contact elements (the hybrid run adds the spheres from the TOML);
- `block_hunt_crossley.osim`: one HuntCrossleyForce per sphere (sphere + ground half-space);
- `block_smooth.osim`: one SmoothSphereHalfSpaceForce per sphere.

The contact parameters equal those the test's TOML declares, so `sinew forward` on the
contact model and the hybrid run on the bare model with the TOML integrate the same system.
"""
import math
import os

import opensim as osim

OUT = os.path.join(os.path.dirname(__file__), "..", "crates", "sinew-simulation", "tests", "data", "hybrid_contact")
SPHERES = [("c1", (0.1, -0.05, 0.08)), ("c2", (-0.1, -0.05, 0.08)), ("c3", (0.1, -0.05, -0.08)), ("c4", (-0.1, -0.05, -0.08))]
RADIUS = 0.02
STIFFNESS = 1e6
DISSIPATION = 2.0
FRICTION = (0.8, 0.8, 0.5)  # static, dynamic, viscous
TRANSITION = 0.2


def base(name):
    m = osim.Model()
    m.setName(name)
    m.setGravity(osim.Vec3(0, -9.80665, 0))
    b = osim.Body("block", 2.0, osim.Vec3(0), osim.Inertia(0.01, 0.012, 0.015))
    m.addBody(b)
    j = osim.FreeJoint("free", m.getGround(), osim.Vec3(0), osim.Vec3(0), b, osim.Vec3(0), osim.Vec3(0))
    m.addJoint(j)
    defaults = [0.05, 0.1, -0.08, 0.0, 0.3, 0.0]
    speeds = [0.4, -1.0, 0.7, 0.5, 0.0, -0.2]
    for k in range(6):
        c = j.upd_coordinates(k)
        c.setDefaultValue(defaults[k])
        c.setDefaultSpeedValue(speeds[k])
        c.setRangeMin(-10)
        c.setRangeMax(10)
    return m, b


def contact(kind):
    m, b = base(f"block_{kind}")
    ground = osim.ContactHalfSpace(osim.Vec3(0), osim.Vec3(0, 0, -math.pi / 2), m.getGround(), "ground_half_space")
    m.addContactGeometry(ground)
    for name, c in SPHERES:
        s = osim.ContactSphere(RADIUS, osim.Vec3(*c), b, name + "_sphere")
        m.addContactGeometry(s)
        if kind == "hunt_crossley":
            f = osim.HuntCrossleyForce()
            f.setName(name)
            f.addGeometry("ground_half_space")
            f.addGeometry(name + "_sphere")
            f.setStiffness(STIFFNESS)
            f.setDissipation(DISSIPATION)
            f.setStaticFriction(FRICTION[0])
            f.setDynamicFriction(FRICTION[1])
            f.setViscousFriction(FRICTION[2])
            f.setTransitionVelocity(TRANSITION)
        else:
            f = osim.SmoothSphereHalfSpaceForce(name, s, ground)
            f.set_stiffness(STIFFNESS)
            f.set_dissipation(DISSIPATION)
            f.set_static_friction(FRICTION[0])
            f.set_dynamic_friction(FRICTION[1])
            f.set_viscous_friction(FRICTION[2])
            f.set_transition_velocity(TRANSITION)
            f.set_constant_contact_force(1e-5)
            f.set_hertz_smoothing(300)
            f.set_hunt_crossley_smoothing(50)
        m.addForce(f)
    return m


os.makedirs(OUT, exist_ok=True)
m, _ = base("block_bare")
m.finalizeConnections()
m.printToXML(os.path.join(OUT, "block_bare.osim"))
for kind in ["hunt_crossley", "smooth"]:
    m = contact(kind)
    m.finalizeConnections()
    m.initSystem()
    m.printToXML(os.path.join(OUT, f"block_{kind}.osim"))
print("wrote", sorted(os.listdir(OUT)))
