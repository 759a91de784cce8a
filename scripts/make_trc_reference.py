#!/usr/bin/env python3
"""Reference for sinew's `.trc` reader: OpenSim 4.6's TRCFileAdapter (TimeSeriesTableVec3) on the
pipelines' marker files in testdata/. Writes crates/sinew-model/tests/data/trc_reference.json:
per file the row count, marker labels, times, Units, DataRate, and every position (in the file's
units, NaN as null). Read by crates/sinew-model/tests/conformance_trc.rs.

    pip install opensim==4.6 && python3 scripts/make_trc_reference.py
"""
import json
import math
import os

import opensim as osim

osim.Logger.setLevelString("error")
repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
files = [
    "Pipelines/Gait2354_Simbody/subject01_walk1.trc",
    "Pipelines/Gait2354_Simbody/subject01_static.trc",
]
out = {}
for rel in files:
    t = osim.TimeSeriesTableVec3(os.path.join(repo, "testdata", "opensim-models", rel))
    labels = list(t.getColumnLabels())
    rows = []
    for i in range(t.getNumRows()):
        r = t.getRowAtIndex(i)
        rows.append([[None if math.isnan(r[j][k]) else r[j][k] for k in range(3)] for j in range(len(labels))])
    out[rel] = {
        "units": t.getTableMetaDataAsString("Units"),
        "data_rate": float(t.getTableMetaDataAsString("DataRate")),
        "labels": labels,
        "time": list(t.getIndependentColumn()),
        "positions": rows,
    }
path = os.path.join(repo, "crates", "sinew-model", "tests", "data", "trc_reference.json")
with open(path, "w") as f:
    json.dump(out, f, separators=(",", ":"))
print(f"wrote {path}")
