#!/usr/bin/env python3
"""C3D reference for crates/sinew-model/tests/conformance_c3d.rs: reads
crates/sinew-model/tests/data/c3d/rajagopal_walk.c3d (written by scripts/make_c3d_testfile.py) with
ezc3d (pip install ezc3d; the library OpenSim's C3DFileAdapter is built on), including ezc3d's
force-platform computation, and writes in crates/sinew-model/tests/data/c3d/:

- rajagopal_walk_markers.csv: every frame: frame index (0-based) then x,y,z per marker in the file's
  unit (POINT:UNITS), `nan` where ezc3d reports no point;
- rajagopal_walk_analog.csv: every 10th analog sample: sample index (0-based) then every channel;
- rajagopal_walk_platforms.csv: every 10th analog sample: per plate force (N), moment (N*unit, at
  the plate centre as ezc3d defines it), centre of pressure (unit) and Tz (N*unit), lab frame;
- rajagopal_walk_info.txt: rates, first frame, units, labels.

Numbers are written with repr (17 significant digits). Run from the repository root.
"""
import os

import ezc3d
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DIR = os.path.join(ROOT, "crates", "sinew-model", "tests", "data", "c3d")
STEP = 10


def r(v):
    v = float(v)
    return "nan" if np.isnan(v) else repr(v)


def main():
    path = os.path.join(DIR, "rajagopal_walk.c3d")
    c = ezc3d.c3d(path, extract_forceplat_data=True)
    pts = c["data"]["points"]
    labels = c["parameters"]["POINT"]["LABELS"]["value"]
    with open(os.path.join(DIR, "rajagopal_walk_markers.csv"), "w") as f:
        f.write("frame," + ",".join(f"{m}_{a}" for m in labels for a in "xyz") + "\n")
        for i in range(pts.shape[2]):
            f.write(f"{i}," + ",".join(r(pts[a, j, i]) for j in range(pts.shape[1]) for a in range(3)) + "\n")
    an = c["data"]["analogs"][0]
    alabels = c["parameters"]["ANALOG"]["LABELS"]["value"]
    with open(os.path.join(DIR, "rajagopal_walk_analog.csv"), "w") as f:
        f.write("sample," + ",".join(alabels) + "\n")
        for k in range(0, an.shape[1], STEP):
            f.write(f"{k}," + ",".join(r(v) for v in an[:, k]) + "\n")
    plats = c["data"]["platform"]
    with open(os.path.join(DIR, "rajagopal_walk_platforms.csv"), "w") as f:
        head = ["sample"]
        for i in range(len(plats)):
            for q in ["force", "moment", "cop", "tz"]:
                head += [f"p{i + 1}_{q}_{a}" for a in "xyz"]
        f.write(",".join(head) + "\n")
        n = plats[0]["force"].shape[1]
        for k in range(0, n, STEP):
            row = [str(k)]
            for p in plats:
                for q in ["force", "moment", "center_of_pressure", "Tz"]:
                    row += [r(v) for v in p[q][:, k]]
            f.write(",".join(row) + "\n")
    with open(os.path.join(DIR, "rajagopal_walk_info.txt"), "w") as f:
        h = c["header"]
        f.write(f"ezc3d {ezc3d.__version__}\n")
        f.write(f"point_rate {h['points']['frame_rate']!r}\nfirst_frame {h['points']['first_frame']}\nframes {pts.shape[2]}\n")
        f.write(f"analog_rate {h['analogs']['frame_rate']!r}\nanalog_samples {an.shape[1]}\n")
        f.write(f"units {c['parameters']['POINT']['UNITS']['value'][0]}\n")
        f.write(f"plate_units {plats[0]['unit_force']} {plats[0]['unit_moment']} {plats[0]['unit_position']}\n")
    print("wrote references in", DIR)


if __name__ == "__main__":
    main()
