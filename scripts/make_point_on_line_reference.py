#!/usr/bin/env python3
"""Constrained accelerations of OpenSim 4.6's BouncingBlock (two PointOnLineConstraints, a
HuntCrossleyForce, a BushingForce, a PointToPointSpring, a CoordinateLimitForce) at random
states: q random then assembled (position constraints satisfied), u random (velocity
constraints not satisfied, which also checks the velocity-dependent acceleration terms),
u-dot from realizeAcceleration. Writes
crates/sinew-analyses/tests/data/bouncing_block_accelerations.json for
crates/sinew-analyses/tests/conformance_point_on_line.rs. Run from the repository root:
    python3 scripts/make_point_on_line_reference.py
"""
import json
import os
import random

import opensim as osim

# No opensim.log in the data folders (the testdata provenance check lists every file).
osim.Logger.removeFileSink()

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODEL = os.path.join(ROOT, "testdata", "opensim-models", "Models", "BouncingBlock", "bouncing_block.osim")
OUT = os.path.join(ROOT, "crates", "sinew-analyses", "tests", "data", "bouncing_block_accelerations.json")


def main():
    osim.Logger.setLevelString("error")
    rng = random.Random(7)
    m = osim.Model(MODEL)
    s = m.initSystem()
    cs = m.getCoordinateSet()
    coords = [cs.get(i) for i in range(cs.getSize())]
    states = []
    for k in range(10):
        for c in coords:
            noise = 0.6 if c.getMotionType() == 1 else 0.05
            c.setValue(s, c.getDefaultValue() + rng.uniform(-noise, noise), False)
            c.setSpeedValue(s, rng.uniform(-1.0, 1.0))
        m.assemble(s)
        m.realizeAcceleration(s)
        states.append({
            "t": s.getTime(),
            "q": {c.getName(): c.getValue(s) for c in coords},
            "u": {c.getName(): c.getSpeedValue(s) for c in coords},
            "udot": {c.getName(): c.getAccelerationValue(s) for c in coords},
        })
    with open(OUT, "w") as fh:
        json.dump({"opensim_version": osim.GetVersion(), "states": states}, fh, indent=1, sort_keys=True)
        fh.write("\n")
    print("wrote", OUT, len(states), "states")


if __name__ == "__main__":
    main()
