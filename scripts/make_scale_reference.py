#!/usr/bin/env python3
"""OpenSim 4.6 ScaleTool runs of the opensim-models Scale setups (gait2354, gait2392, Hamner, Rajagopal).

The cases are listed in `crates/sinew-analyses/tests/data/scale/cases.tsv` (shared with the test
`conformance_scale.rs`): the setup, the generic model used instead of the setup's `model_file`
(gait2392's and Rajagopal's named models are not shipped, Hamner's is `Unassigned`), and the files
the setup reads. The setup and those files are staged in a temporary folder in the setup's own
layout; the setup is read unmodified by `opensim.ScaleTool`, then only the generic model file and
the output file names are set through the API so the outputs can be collected:
  - the ModelScaler's scale set and scaled model (before marker placement),
  - the MarkerPlacer's model and static-pose motion.
The numbers are written with 17 significant digits to `crates/sinew-analyses/tests/data/scale/<case>.tsv`:
  measurement <name> factor          (each applied measurement's factor, from ModelScaler's log)
  scale   <segment> sx sy sz          (the applied scale set as its file prints it: 6 digits)
  body    <body> mass com(3) Ixx Iyy Izz Ixy Ixz Iyz   (scaled model; again as `body_placed` after placement)
  frame   <joint>/parent|child translation(3)            (joint offset frames, scaled model)
  point   <force>/<point> location(3)                    (fixed and conditional path points, scaled model)
  wrap    <body>/<wrap> translation(3) dims...           (scaled model)
  muscle  <muscle> optimal_fiber_length tendon_slack_length   (scaled model)
  marker_scaled <marker> <body> location(3)              (after scaling, before placement)
  marker  <marker> <body> location(3)                    (after placement)
  coord   <coordinate> value                            (static pose solved by the placer, rad or m)

Usage: python3 scripts/make_scale_reference.py   (needs `pip install opensim==4.6`)
"""
import math
import re
import os
import shutil
import sys
import tempfile
from pathlib import Path

import opensim

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "testdata" / "opensim-models"
OUT = ROOT / "crates" / "sinew-analyses" / "tests" / "data" / "scale"


def read_cases():
    cases = []
    for line in (OUT / "cases.tsv").read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        case, setup, model, files = line.split("\t")
        cases.append((case, setup, model, [f for f in files.split(",") if f]))
    return cases


def g(x):
    return repr(float(x))


def v3(v):
    return [g(v.get(i)) for i in range(3)]


def dump_model(path, rows, tag_body, with_geometry):
    m = opensim.Model(str(path))
    m.initSystem()
    for b in m.getBodySet():
        mo = b.getInertia().getMoments()
        pr = b.getInertia().getProducts()
        rows.append([tag_body, b.getName(), g(b.getMass())] + v3(b.getMassCenter()) + v3(mo) + v3(pr))
    if with_geometry:
        for j in m.getJointSet():
            for which, fr in (("parent", j.getParentFrame()), ("child", j.getChildFrame())):
                f = opensim.PhysicalOffsetFrame.safeDownCast(fr)
                if f is not None:
                    rows.append(["frame", f"{j.getName()}/{which}"] + v3(f.get_translation()))
        for f in m.getForceSet():
            path = None
            if opensim.PathActuator.safeDownCast(f) is not None:
                path = opensim.PathActuator.safeDownCast(f).getGeometryPath()
            elif opensim.PathSpring.safeDownCast(f) is not None:
                path = opensim.PathSpring.safeDownCast(f).getGeometryPath()
            elif opensim.Ligament.safeDownCast(f) is not None:
                path = opensim.Ligament.safeDownCast(f).getGeometryPath()
            if path is None:
                continue
            pps = path.getPathPointSet()
            for i in range(pps.getSize()):
                pp = opensim.PathPoint.safeDownCast(pps.get(i))
                if pp is None:
                    continue  # MovingPathPoint: checked through the re-read model in the test
                rows.append(["point", f"{f.getName()}/{pp.getName()}"] + v3(pp.get_location()))
        for b in m.getBodySet():
            ws = b.getWrapObjectSet()
            for i in range(ws.getSize()):
                w = ws.get(i)
                dims = []
                for cls, getter in (
                    (opensim.WrapCylinder, lambda o: [o.get_radius(), o.get_length()]),
                    (opensim.WrapEllipsoid, lambda o: [o.get_dimensions().get(k) for k in range(3)]),
                    (opensim.WrapSphere, lambda o: [o.get_radius()]),
                    (opensim.WrapTorus, lambda o: [o.get_inner_radius(), o.get_outer_radius()]),
                ):
                    o = cls.safeDownCast(w)
                    if o is not None:
                        dims = [g(d) for d in getter(o)]
                rows.append(["wrap", f"{b.getName()}/{w.getName()}"] + v3(w.get_translation()) + dims)
        for i in range(m.getMuscles().getSize()):
            mu = m.getMuscles().get(i)
            rows.append(["muscle", mu.getName(), g(mu.getOptimalFiberLength()), g(mu.getTendonSlackLength())])
    return m


def dump_markers(m, rows, tag):
    for mk in m.getMarkerSet():
        rows.append([tag, mk.getName(), mk.getParentFrame().findBaseFrame().getName()] + v3(mk.get_location()))


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for case, setup, model, files in read_cases():
        with tempfile.TemporaryDirectory() as d:
            stage = Path(d) / "a" / "b"
            setup_src = MODELS / setup
            stage.mkdir(parents=True)
            shutil.copyfile(setup_src, stage / setup_src.name)
            for f in files:
                (stage / f).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile((setup_src.parent / f).resolve(), stage / f)
            shutil.copyfile(MODELS / model, stage / "generic_model.osim")
            cwd = os.getcwd()
            os.chdir(stage)
            try:
                tool = opensim.ScaleTool(str(stage / setup_src.name))
                tool.getGenericModelMaker().setModelFileName("generic_model.osim")
                sc = tool.getModelScaler()
                sc.setOutputModelFileName("sinew_scaled.osim")
                sc.setOutputScaleFileName("sinew_scale_set.xml")
                mp = tool.getMarkerPlacer()
                mp.setOutputModelFileName("sinew_placed.osim")
                mp.setOutputMotionFileName("sinew_static.mot")
                opensim.Logger.addFileSink(str(stage / "opensim.log"))
                ok = tool.run()
                opensim.Logger.removeFileSink()
                if not ok:
                    sys.exit(f"{case}: ScaleTool failed")
            finally:
                os.chdir(cwd)
            rows = []
            # The measurement factors at full precision, from ModelScaler's log (the scale-set
            # file prints 6 significant digits).
            current = None
            for line in (stage / "opensim.log").read_text().splitlines():
                mm = re.search(r"Measurement '(.*)'$", line)
                if mm:
                    current = mm.group(1)
                mm = re.search(r"overall scale factor = (\S+)", line)
                if mm:
                    rows.append(["measurement", current, g(float(mm.group(1)))])
            ss = opensim.ScaleSet(str(stage / "sinew_scale_set.xml"))
            for i in range(ss.getSize()):
                s = ss.get(i)
                rows.append(["scale", s.getSegmentName()] + v3(s.getScaleFactors()))
            m = dump_model(stage / "sinew_scaled.osim", rows, "body", True)
            dump_markers(m, rows, "marker_scaled")
            m = dump_model(stage / "sinew_placed.osim", rows, "body_placed", False)
            dump_markers(m, rows, "marker")
            mot = opensim.TimeSeriesTable(str(stage / "sinew_static.mot"))
            in_deg = mot.getTableMetaDataAsString("inDegrees").strip().lower() == "yes" if mot.hasTableMetaDataKey("inDegrees") else False
            for label in mot.getColumnLabels():
                name = label.split("/")[-2] if label.endswith("/value") else label
                if label.endswith("/speed"):
                    continue
                v = mot.getDependentColumn(label).to_numpy()[0]
                c = m.getCoordinateSet().get(name) if m.getCoordinateSet().contains(name) else None
                if in_deg and c is not None and c.getMotionType() == 1:
                    v = math.radians(v)
                rows.append(["coord", name, g(v)])
            (OUT / f"{case}.tsv").write_text("".join("\t".join(r) + "\n" for r in rows))
            print(f"{case}: {len(rows)} rows -> {OUT / (case + '.tsv')}")


if __name__ == "__main__":
    main()
