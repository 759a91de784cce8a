#!/usr/bin/env python3
"""Loads each of the .osim files under testdata/opensim-models with OpenSim 4.6 and writes the
counts of bodies, coordinates, constraints, muscles and forces by concrete class (disabled ones
included, as OpenSim's sets hold them) to crates/sinew-model/tests/data/model_counts.json.

Read by crates/sinew-model/tests/conformance_load_models.rs. Run from the repository root:
    python3 scripts/make_model_counts_reference.py
"""
import json
import os
import sys

import opensim as osim

# No opensim.log in the data folders (the testdata provenance check lists every file).
osim.Logger.removeFileSink()

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = os.path.join(ROOT, "testdata", "opensim-models")
OUT = os.path.join(ROOT, "crates", "sinew-model", "tests", "data", "model_counts.json")


def counts(path):
    m = osim.Model(path)
    m.finalizeConnections()
    forces = {}
    fs = m.getForceSet()
    for i in range(fs.getSize()):
        f = fs.get(i)
        forces[f.getConcreteClassName()] = forces.get(f.getConcreteClassName(), 0) + 1
    return {
        "opensim_version": osim.GetVersion(),
        # OpenSim's BodySet does not include ground.
        "bodies": m.getBodySet().getSize(),
        "joints": m.getJointSet().getSize(),
        "coordinates": m.getCoordinateSet().getSize(),
        "constraints": m.getConstraintSet().getSize(),
        "constraints_enforced": sum(1 for i in range(m.getConstraintSet().getSize()) if m.getConstraintSet().get(i).get_isEnforced()),
        "forces_applying": sum(1 for i in range(fs.getSize()) if fs.get(i).get_appliesForce()),
        "muscles": m.getMuscles().getSize(),
        "forces": forces,
        "contact_geometry": m.getContactGeometrySet().getSize(),
    }


def main():
    osim.Logger.setLevelString("error")
    files = []
    for d, _, names in os.walk(MODELS):
        files += [os.path.join(d, n) for n in names if n.endswith(".osim")]
    files.sort()
    out = {}
    for f in files:
        rel = os.path.relpath(f, MODELS).replace(os.sep, "/")
        cwd = os.getcwd()
        os.chdir(os.path.dirname(f))  # geometry and other relative files
        try:
            out[rel] = counts(f)
        finally:
            os.chdir(cwd)
        print(rel, out[rel]["bodies"], out[rel]["coordinates"], out[rel]["muscles"], out[rel]["forces"], file=sys.stderr)
    with open(OUT, "w") as fh:
        json.dump(out, fh, indent=1, sort_keys=True)
        fh.write("\n")
    print(f"wrote {OUT} ({len(out)} models)", file=sys.stderr)


if __name__ == "__main__":
    main()
