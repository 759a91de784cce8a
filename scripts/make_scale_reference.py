#!/usr/bin/env python3
"""OpenSim 4.6 ScaleTool runs of the opensim-models Scale setups (gait2354, gait2392, Hamner, Rajagopal).

The cases are listed in `crates/sinew-analyses/tests/data/scale/cases.tsv` (shared with the test
`conformance_scale.rs`): the setup, the generic model used instead of the setup's `model_file`
(gait2392's and Rajagopal's named models are not shipped, Hamner's is `Unassigned`), the files
the setup reads, and for added cases text edits of the setup (gait2354_volume). The setup and
those files are staged in a temporary folder in the setup's own layout; the setup (unmodified
but for a case's edits) is read by `opensim.ScaleTool`, then only the generic model file and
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
  coord   <coordinate> value                            (static pose solved by the placer, rad or m, as the .mot prints it)
  coord_tight / marker_tight: the same placement with the IK solved to accuracy 1e-10 (see tight_placement)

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
        case, setup, model, files, *edits = line.split("\t")
        edits = [e.split("=>") for e in edits[0].split(";")] if edits else []
        cases.append((case, setup, model, [f for f in files.split(",") if f], edits))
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


def tight_placement(stage, tool, rows):
    """The MarkerPlacer's steps on OpenSim's own scaled model, with its IK solved to accuracy
    1e-10 (the placer's InverseKinematicsSolver keeps AssemblySolver's default 1e-4): the averaged
    static pose (TimeSeriesTable::averageRow over [t0, t1] clamped to the data) as the IK target,
    marker weights from the applied IKMarkerTasks (others: MarkersReference's default 1), the
    coordinate tasks, then every non-fixed marker moved to MarkerData::averageFrames' position."""
    mp = tool.getMarkerPlacer()
    trc = str(stage / mp.getStaticPoseFileName()) if hasattr(mp, "getStaticPoseFileName") else None
    trc = str(stage / mp.getPropertyByName("marker_file").toString())
    table = opensim.TimeSeriesTableVec3(trc)
    times = list(table.getIndependentColumn())
    tr = mp.getPropertyByName("time_range")
    t0, t1 = opensim.PropertyHelper.getValueDouble(tr, 0), opensim.PropertyHelper.getValueDouble(tr, 1)
    t0, t1 = max(t0, times[0]), min(t1, times[-1])
    units = table.getTableMetaDataAsString("Units").strip()
    k = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}[units]
    labels = list(table.getColumnLabels())
    n = table.getNumRows()
    data = [[table.getRowAtIndex(r).getElt(0, c) for c in range(len(labels))] for r in range(n)]
    ik_avg, pose_avg = [], []
    # MarkerData::findFrameRange for the marker average; averageRow's [t0, t1] test for the IK target.
    start = max([i for i in range(n) if times[i] <= t0], default=0)
    end = next((i for i in range(start, n) if times[i] >= t1), n - 1)
    for c in range(len(labels)):
        rs = [r for r in range(n) if t0 <= times[r] <= t1]
        ik_avg.append([sum(data[r][c].get(a) for r in rs) / len(rs) * k for a in range(3)])
        ok = [r for r in range(start, end + 1) if not math.isnan(data[r][c].get(0))]
        pose_avg.append([sum(data[r][c].get(a) for r in ok) / len(ok) * k for a in range(3)] if ok else [math.nan] * 3)
    # One-frame marker file in metres at full precision for MarkersReference.
    path = stage / "sinew_ik_target.trc"
    with open(path, "w") as f:
        f.write("PathFileType\t4\t(X/Y/Z)\tsinew_ik_target.trc\n")
        f.write("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n")
        f.write(f"100\t100\t1\t{len(labels)}\tm\t100\t1\t1\n")
        f.write("Frame#\tTime\t" + "\t\t\t".join(labels) + "\n")
        f.write("\t\t" + "\t".join(f"X{i+1}\tY{i+1}\tZ{i+1}" for i in range(len(labels))) + "\n")
        f.write(f"1\t{t0!r}\t" + "\t".join("" if math.isnan(v) else repr(v) for p in ik_avg for v in p) + "\n")
    model = opensim.Model(str(stage / "sinew_scaled.osim"))
    ms = model.updMarkerSet()
    for i in reversed(range(ms.getSize())):
        if ms.get(i).getName() not in labels:
            ms.remove(i)
    s = model.initSystem()
    s.setTime(t0)
    weights = opensim.SetMarkerWeights()
    tasks = mp.getIKTaskSet()
    crefs = opensim.SimTKArrayCoordinateReference()
    for i in range(tasks.getSize()):
        t = tasks.get(i)
        mt = opensim.IKMarkerTask.safeDownCast(t)
        if mt is not None and mt.getApply():
            weights.cloneAndAppend(opensim.MarkerWeight(mt.getName(), mt.getWeight()))
        ct = opensim.IKCoordinateTask.safeDownCast(t)
        if ct is not None and ct.getApply():
            vt = ct.getValueType()
            if vt == opensim.IKCoordinateTask.ManualValue:
                v = ct.getValue()
            elif vt == opensim.IKCoordinateTask.DefaultValue:
                v = model.getCoordinateSet().get(ct.getName()).getValue(s)
            else:
                sys.exit("from_file coordinate tasks are not used by these cases")
            ref = opensim.CoordinateReference(ct.getName(), opensim.Constant(v))
            ref.setWeight(ct.getWeight())
            crefs.push_back(ref)
    mref = opensim.MarkersReference(str(path), weights)
    ik = opensim.InverseKinematicsSolver(model, mref, crefs, math.inf)
    ik.setAccuracy(1e-10)
    ik.assemble(s)
    model.realizePosition(s)
    for c in model.getCoordinateSet():
        rows.append(["coord_tight", c.getName(), g(c.getValue(s))])
    for mk in model.getMarkerSet():
        loc = mk.get_location()
        if not mk.get_fixed():
            p = pose_avg[labels.index(mk.getName())]
            if not math.isnan(p[0]):
                loc = model.getGround().findStationLocationInAnotherFrame(s, opensim.Vec3(*p), mk.getParentFrame())
        rows.append(["marker_tight", mk.getName(), mk.getParentFrame().findBaseFrame().getName()] + v3(loc))


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for case, setup, model, files, edits in read_cases():
        with tempfile.TemporaryDirectory() as d:
            stage = Path(d) / "a" / "b"
            setup_src = MODELS / setup
            stage.mkdir(parents=True)
            text = setup_src.read_text()
            for old, new in edits:
                if old not in text:
                    sys.exit(f"{case}: edit target not in the setup: {old}")
                text = text.replace(old, new, 1)
            (stage / setup_src.name).write_text(text)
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
            tight_placement(stage, tool, rows)
            (OUT / f"{case}.tsv").write_text("".join("\t".join(r) + "\n" for r in rows))
            print(f"{case}: {len(rows)} rows -> {OUT / (case + '.tsv')}")


if __name__ == "__main__":
    main()
