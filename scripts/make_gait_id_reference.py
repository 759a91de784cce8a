#!/usr/bin/env python3
"""OpenSim 4.6 InverseDynamicsTool runs of the gait pipelines' own ID setups, unmodified.

Each setup reads the outputs of the pipeline steps before it (the scaled model, the IK motion)
from beside it; those are staged into a temporary folder from the OutputReference files the
pipeline ships, together with the setup and its ground-reaction files, exactly in the layout the
setup expects. Then `InverseDynamicsTool(setup).run()` writes its result, which is copied to
`crates/sinew-cli/tests/data/gait_id/<case>.sto`. The cases and their files are listed in
`crates/sinew-cli/tests/data/gait_id/cases.tsv`, shared with the test. The test `conformance_gait_id` stages the same
files and runs `sinew run-tool` on the same unmodified setup.

Usage: python3 scripts/make_gait_id_reference.py   (needs `pip install opensim==4.6`)
"""
import os
import shutil
import sys
import tempfile
from pathlib import Path

import opensim

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "testdata" / "opensim-models"
OUT = ROOT / "crates" / "sinew-cli" / "tests" / "data" / "gait_id"

CASES_FILE = OUT / "cases.tsv"


def read_cases():
    """{case: (setup in the stage, result in the stage, [(file in testdata/opensim-models, path in the stage)])}."""
    cases = {}
    for line in CASES_FILE.read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        kind, case, a, b = line.split("\t")
        if kind == "case":
            cases[case] = (a, b, [])
        else:
            cases[case][2].append((a, b))
    return cases


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for case, (setup, result, files) in read_cases().items():
        with tempfile.TemporaryDirectory() as d:
            stage = Path(d)
            for src, dst in files:
                (stage / dst).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(MODELS / src, stage / dst)
            # As `opensim-cmd run-tool` (and the GUI) run it: from the setup's folder.
            cwd = os.getcwd()
            os.chdir((stage / setup).parent)
            try:
                tool = opensim.InverseDynamicsTool(str(stage / setup))
                if not tool.run():
                    sys.exit(f"{case}: InverseDynamicsTool failed")
            finally:
                os.chdir(cwd)
            shutil.copyfile(stage / result, OUT / f"{case}.sto")
            print(f"{case}: wrote {OUT / (case + '.sto')}")


if __name__ == "__main__":
    main()
