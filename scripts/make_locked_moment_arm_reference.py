#!/usr/bin/env python3
"""OpenSim 4.6 AnalyzeTool + MuscleAnalysis moment arms about locked coordinates.

Runs the setups of `crates/sinew-cli/tests/data/locked_ma/`: `hamner_Setup_MuscleAnalysis.xml` (the
Hamner full-body model, whose subtalar, mtp and wrist coordinates are locked, over 7 frames of its
running IK motion) and `tsm_Setup_MuscleAnalysis.xml` (the thoracoscapular model with thorax, elbow
and forearm locked and a scapula point constraint, over 6 frames of its flexion motion) with
OpenSim 4.6 from the setup's folder, as `opensim-cmd run-tool` does, and keeps the
`MomentArm_<coordinate>` and `Length` files in `crates/sinew-cli/tests/data/locked_ma/opensim/`
(the other MuscleAnalysis files need muscle states, which sinew does not write). The test
`conformance_locked_moment_arms` runs `sinew run-tool` on the same setup and compares.

Usage: python3 scripts/make_locked_moment_arm_reference.py   (needs `pip install opensim==4.6`)
"""
import os
import shutil
import sys
import tempfile
from pathlib import Path

import opensim

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "crates" / "sinew-cli" / "tests" / "data" / "locked_ma"
SETUPS = ["hamner_Setup_MuscleAnalysis.xml", "tsm_Setup_MuscleAnalysis.xml"]


def main():
    out = DATA / "opensim"
    shutil.rmtree(out, ignore_errors=True)
    cwd = os.getcwd()
    os.chdir(DATA)
    out.mkdir(parents=True)
    try:
        for setup in SETUPS:
            tool = opensim.AnalyzeTool(str(DATA / setup))
            with tempfile.TemporaryDirectory() as d:
                tool.setResultsDir(d)
                if not tool.run():
                    sys.exit(f"{setup}: AnalyzeTool failed")
                for f in sorted(Path(d).iterdir()):
                    if "_MomentArm_" in f.name or f.name.endswith("_Length.sto"):
                        shutil.copyfile(f, out / f.name)
                        print(f"wrote {out / f.name}")
    finally:
        os.chdir(cwd)


if __name__ == "__main__":
    main()
