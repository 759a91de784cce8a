#!/usr/bin/env python3
"""Builds crates/sinew-analyses/tests/data/extra_forces.osim with OpenSim 4.6: OpenSim's double
pendulum (testdata/opensim-models/Models/DoublePendulum) plus one force element of each kind
that none of the opensim-models uses: SpringGeneralizedForce, ExpressionBasedCoordinateForce,
Ligament, PrescribedForce, ExpressionBasedBushingForce. Its reference generalized forces come
from scripts/make_state_force_reference.py (which runs this script's output).
    python3 scripts/make_extra_forces_model.py
"""
import os

import opensim as osim

# No opensim.log in the data folders (the testdata provenance check lists every file).
osim.Logger.removeFileSink()

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, "testdata", "opensim-models", "Models", "DoublePendulum", "double_pendulum.osim")
OUT = os.path.join(ROOT, "crates", "sinew-analyses", "tests", "data", "extra_forces.osim")


def main():
    m = osim.Model(SRC)
    m.setName("extra_forces")
    rod1 = m.getBodySet().get("rod1")
    rod2 = m.getBodySet().get("rod2")

    s = osim.SpringGeneralizedForce("q1")
    s.setName("q1_spring")
    s.setStiffness(50.0)
    s.setRestLength(0.2)
    s.setViscosity(3.0)
    m.addForce(s)

    e = osim.ExpressionBasedCoordinateForce("q2", "-10*q^3+2*sin(qdot)-0.5*qdot*abs(q)+exp(-q^2)/(1+qdot^2)")
    e.setName("q2_expression")
    m.addForce(e)

    lig = osim.Ligament()
    lig.setName("ligament")
    lig.updGeometryPath().appendNewPathPoint("origin", m.getGround(), osim.Vec3(0.05, 0.1, 0.02))
    lig.updGeometryPath().appendNewPathPoint("insertion", rod2, osim.Vec3(0.0, -0.3, 0.01))
    lig.set_resting_length(0.9)
    lig.set_pcsa_force(200.0)
    m.addForce(lig)

    pf = osim.PrescribedForce("prescribed", rod1)
    pf.setForceFunctions(osim.LinearFunction(3.0, 1.0), osim.LinearFunction(-2.0, 0.7), osim.Constant(-1.5))
    pf.setPointFunctions(osim.Constant(0.1), osim.LinearFunction(-0.2, 0.05), osim.Constant(0.02))
    pf.setTorqueFunctions(osim.Constant(0.3), osim.Constant(-0.2), osim.LinearFunction(0.5, 0.1))
    pf.setForceIsInGlobalFrame(False)
    pf.setPointIsInGlobalFrame(False)
    m.addForce(pf)

    b = osim.ExpressionBasedBushingForce("bushing", m.getGround(), osim.Vec3(0.1, -0.5, 0.0), osim.Vec3(0.1, 0.2, 0.0),
                                          rod2, osim.Vec3(0.0, 0.2, 0.0), osim.Vec3(-0.1, 0.0, 0.3))
    b.setMxExpression("10*theta_x+theta_x^3")
    b.setMyExpression("5*theta_y")
    b.setMzExpression("20*sin(theta_z)")
    b.setFxExpression("100*delta_x")
    b.setFyExpression("200*delta_y+50*delta_y*delta_x")
    b.setFzExpression("300*delta_z^3")
    b.set_rotational_damping(osim.Vec3(0.5, 0.2, 0.1))
    b.set_translational_damping(osim.Vec3(2.0, 1.0, 3.0))
    m.addForce(b)

    m.finalizeConnections()
    m.initSystem()
    m.printToXML(OUT)
    print("wrote", OUT)


if __name__ == "__main__":
    main()
