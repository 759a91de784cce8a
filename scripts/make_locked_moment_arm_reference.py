#!/usr/bin/env python3
"""OpenSim 4.6 AnalyzeTool + MuscleAnalysis moment arms about locked coordinates.

Runs the setups of `crates/sinew-cli/tests/data/locked_ma/`: `hamner_Setup_MuscleAnalysis.xml` (the
Hamner full-body model, whose subtalar, mtp and wrist coordinates are locked, over 7 frames of its
running IK motion) and `tsm_Setup_MuscleAnalysis.xml` (the thoracoscapular model with thorax, elbow
and forearm locked and a scapula point constraint, over 6 frames of its flexion motion) with
OpenSim 4.6 from the setup's folder, as `opensim-cmd run-tool` does; and
`raj_kneelocked_Setup_MuscleAnalysis.xml` (Rajagopal2016 with knee_angle_r locked, whose patella
coordinate is coupled to the knee) in a temporary folder beside the model it derives from the
testdata model (`locked_knee_model`, the same text edit the test makes) and the 6-frame motion
`raj_kneelocked_motion.mot` it writes here (assembled by OpenSim so the coupler holds). It keeps the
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
RAJAGOPAL = ROOT / "testdata" / "opensim-models" / "Models" / "Rajagopal" / "Rajagopal2016.osim"


def locked_knee_model(text):
    """Rajagopal2016 with knee_angle_r locked at a default of 0.5 rad (the test makes the same edit)."""
    i = text.index('<Coordinate name="knee_angle_r">')
    j = text.index("</Coordinate>", i)
    block = text[i:j].replace("<default_value>0</default_value>", "<default_value>0.5</default_value>", 1).replace("<locked>false</locked>", "<locked>true</locked>", 1)
    assert block != text[i:j]
    return text[:i] + block + text[j:]


def write_knee_motion(model_path, out):
    """6 frames, 0.01 s apart: hip and ankle move, the knee stays at its locked 0.5 rad, every
    coordinate in radians/metres (inDegrees=no), the patella coordinate assembled onto its coupler."""
    model = opensim.Model(str(model_path))
    state = model.initSystem()
    coords = model.getCoordinateSet()
    names = [coords.get(i).getName() for i in range(coords.getSize())]
    rows = []
    for k in range(6):
        t = 0.01 * k
        coords.get("hip_flexion_r").setValue(state, 0.3 + 2.0 * t, False)
        coords.get("ankle_angle_r").setValue(state, 0.1 - 3.0 * t, False)
        model.assemble(state)
        rows.append([t] + [coords.get(n).getValue(state) for n in names])
    lines = ["raj_kneelocked_motion", "version=1", f"nRows={len(rows)}", f"nColumns={len(names) + 1}", "inDegrees=no", "endheader", "\t".join(["time"] + names)]
    lines += ["\t".join(f"{v:.15g}" for v in r) for r in rows]
    out.write_text("\n".join(lines) + "\n")


def run_knee_case(out):
    with tempfile.TemporaryDirectory() as d:
        stage = Path(d)
        (stage / "raj_kneelocked.osim").write_text(locked_knee_model(RAJAGOPAL.read_text()))
        write_knee_motion(stage / "raj_kneelocked.osim", DATA / "raj_kneelocked_motion.mot")
        shutil.copyfile(DATA / "raj_kneelocked_motion.mot", stage / "raj_kneelocked_motion.mot")
        shutil.copyfile(DATA / "raj_kneelocked_Setup_MuscleAnalysis.xml", stage / "setup.xml")
        os.chdir(stage)
        tool = opensim.AnalyzeTool("setup.xml")
        tool.setResultsDir(str(stage / "res"))
        if not tool.run():
            sys.exit("raj_kneelocked: AnalyzeTool failed")
        keep(stage / "res", out)
        os.chdir(DATA)


def keep(results, out):
    for f in sorted(Path(results).iterdir()):
        if "_MomentArm_" in f.name or f.name.endswith("_Length.sto"):
            shutil.copyfile(f, out / f.name)
            print(f"wrote {out / f.name}")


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
                keep(d, out)
        run_knee_case(out)
    finally:
        os.chdir(cwd)


if __name__ == "__main__":
    main()
