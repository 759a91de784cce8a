#!/usr/bin/env python3
"""Loads the models `sinew scale` writes in OpenSim 4.6 and compares them with OpenSim's own.

For each case of `crates/sinew-analyses/tests/data/scale/cases.tsv` the setup and its files are
staged as `make_scale_reference.py` stages them; `target/release/sinew scale SETUP --model M --out
sinew/` writes the scaled and placed models, which OpenSim must load (`Model(...).initSystem()`);
their body masses and inertias and their muscles' optimal fiber and tendon slack lengths are
compared with the ModelScaler output of OpenSim's own run, and the printed maxima must be below
1e-9. (Marker locations after placement differ by design: see conformance_scale.rs.)

Usage: cargo build --release -p sinew-cli && python3 scripts/check_scale_written_models.py
"""
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import opensim

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
import make_scale_reference as ref  # noqa: E402

SINEW = ROOT / "target" / "release" / "sinew"


def main():
    worst = 0.0
    for case, setup, model, files, edits in ref.read_cases():
        with tempfile.TemporaryDirectory() as d:
            stage = Path(d) / "a" / "b"
            src = ref.MODELS / setup
            stage.mkdir(parents=True)
            text = src.read_text()
            for old, new in edits:
                text = text.replace(old, new, 1)
            (stage / src.name).write_text(text)
            for f in files:
                (stage / f).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile((src.parent / f).resolve(), stage / f)
            shutil.copyfile(ref.MODELS / model, stage / "generic_model.osim")
            subprocess.run([str(SINEW), "scale", str(stage / src.name), "--model", str(stage / "generic_model.osim"), "--out", str(stage / "sinew")], check=True, capture_output=True)
            cwd = os.getcwd()
            os.chdir(stage)
            try:
                tool = opensim.ScaleTool(str(stage / src.name))
                tool.getGenericModelMaker().setModelFileName("generic_model.osim")
                tool.getModelScaler().setOutputModelFileName("os_scaled.osim")
                tool.getMarkerPlacer().setOutputModelFileName("os_placed.osim")
                tool.run()
            finally:
                os.chdir(cwd)
            theirs = opensim.Model(str(stage / "os_scaled.osim"))
            theirs.initSystem()
            written = sorted((stage / "sinew").glob("*.osim"))
            if not written:
                sys.exit(f"{case}: sinew wrote no model")
            for w in written:
                mine = opensim.Model(str(w))
                mine.initSystem()
                d = 0.0
                for b in mine.getBodySet():
                    o = theirs.getBodySet().get(b.getName())
                    d = max(d, abs(b.getMass() - o.getMass()) / max(1.0, o.getMass()))
                    for k in range(3):
                        d = max(d, abs(b.getInertia().getMoments().get(k) - o.getInertia().getMoments().get(k)))
                for i in range(mine.getMuscles().getSize()):
                    a, o = mine.getMuscles().get(i), theirs.getMuscles().get(mine.getMuscles().get(i).getName())
                    d = max(d, abs(a.getOptimalFiberLength() - o.getOptimalFiberLength()), abs(a.getTendonSlackLength() - o.getTendonSlackLength()))
                print(f"{case}: OpenSim loaded {w.name}; max difference to OpenSim's scaled model {d:.3e}")
                worst = max(worst, d)
    if worst > 1e-9:
        sys.exit(f"difference {worst} > 1e-9")


if __name__ == "__main__":
    main()
