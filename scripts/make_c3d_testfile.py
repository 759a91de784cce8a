#!/usr/bin/env python3
"""Writes the C3D test file crates/sinew-model/tests/data/c3d/rajagopal_walk.c3d with ezc3d
(pip install ezc3d), from the Rajagopal walking trial in testdata (opensim-models,
Pipelines/Rajagopal/ExpData), and its PROVENANCE.tsv record.

Content (frames 1-160 of the trial, 1.6 s):
- 12 markers of motion_capture_walk.trc at 100 Hz in mm (POINT:UNITS mm); marker 3 is flagged
  invalid (residual -1) in frames 11-15 and marker 5 has NaN coordinates in frame 21;
- analog at 2000 Hz (20 samples per frame): the raw EMG channels TA, SOL, GAS, VL of
  emg_walk_raw.anc (samples 1-3200, unchanged, with ANALOG:SCALE 0.5 and 2.0 on two of them), and
  three force plates made from grf_walk.mot (samples 1-3200): the right foot's loads on plate 1
  (type 2) and plate 3 (type 3, 8 channels, other orientation and place), the left foot's on
  plate 2 (type 4, with a non-identity CAL_MATRIX). The plate signals are the loads the foot
  applies to the plate (minus the ground reaction on the body) in each plate's frame, with the
  moments about the plate's sensor origin (ORIGIN), so that the C3D force-plate formulas give the
  .mot's force, centre of pressure and free moment back (in the C3D lab frame = OpenSim's ground).
Run from the repository root: python3 scripts/make_c3d_testfile.py
"""
import hashlib
import os

import ezc3d
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXP = os.path.join(ROOT, "testdata", "opensim-models", "Pipelines", "Rajagopal", "ExpData")
OUT = os.path.join(ROOT, "crates", "sinew-model", "tests", "data", "c3d")
NAME = "rajagopal_walk.c3d"
FRAMES = 160
RATIO = 20
MARKERS = ["R.ASIS", "L.ASIS", "R.PSIS", "L.PSIS", "R.Knee", "R.Ankle", "R.Heel", "R.Toe", "L.Knee", "L.Ankle", "L.Heel", "L.Toe"]
EMG = ["TA", "SOL", "GAS", "VL"]


def read_trc(path):
    lines = open(path).read().splitlines()
    names = lines[3].split("\t")[2:]
    names = [n for n in names if n != ""]
    rows = []
    for l in lines[5:]:
        if not l.strip():
            continue
        f = l.split("\t")
        rows.append([float(x) if x.strip() != "" else np.nan for x in f[2:2 + 3 * len(names)]])
    return names, np.array(rows)


def read_anc(path):
    lines = [l.rstrip("\r\n") for l in open(path)]
    i = next(k for k, l in enumerate(lines) if l.split("\t")[0] == "Name")
    labels = [x for x in lines[i].split("\t")[1:] if x != ""]
    data = np.array([[float(x) for x in l.split("\t") if x != ""] for l in lines[i + 3:] if l.strip()])
    return labels, data[:, 1:]


def read_mot(path):
    lines = open(path).read().splitlines()
    i = lines.index("endheader")
    return lines[i + 1].split("\t"), np.loadtxt(lines[i + 2:])


def plate_axes(x, z):
    x = np.asarray(x, float)
    z = np.asarray(z, float)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])  # columns: plate axes in the lab frame


def corners_of(centre, R, a, b):
    X, Y = R[:, 0], R[:, 1]
    return [centre + a * X + b * Y, centre - a * X + b * Y, centre - a * X - b * Y, centre + a * X - b * Y]


def add_int_parameter(c, group, name, values):
    """An integer parameter (ezc3d's add_parameter stores Python ints as floats)."""
    arr = np.asarray(values, dtype=np.int64)
    param = ezc3d.ezc3d.Parameter(name, "")
    param.set(ezc3d.ezc3d.VecInt([int(v) for v in arr.reshape(-1, order="F")]), ezc3d.ezc3d.VecUInt([int(d) for d in arr.shape]))
    c._storage["parameters"].add_parameter(group, param)


def main():
    build(FRAMES, MARKERS, EMG, os.path.join(OUT, NAME), provenance=True)
    # The fuzz target's seed: 4 frames, 2 markers, one EMG channel, the same three plates.
    build(4, MARKERS[:2], EMG[:1], os.path.join(ROOT, "fuzz", "corpus", "c3d", "tiny_plates.c3d"), provenance=False)


def build(FRAMES, MARKERS, EMG, path, provenance):
    names, trc = read_trc(os.path.join(EXP, "motion_capture_walk.trc"))
    anc_labels, anc = read_anc(os.path.join(EXP, "emg_walk_raw.anc"))
    grf_labels, grf = read_mot(os.path.join(EXP, "grf_walk.mot"))
    n_an = FRAMES * RATIO

    pts = np.zeros((4, len(MARKERS), FRAMES))
    for j, m in enumerate(MARKERS):
        k = names.index(m)
        pts[:3, j, :] = trc[:FRAMES, 3 * k:3 * k + 3].T
    pts[3] = 1.0
    residuals = np.zeros((1, len(MARKERS), FRAMES))
    if FRAMES > 20 and len(MARKERS) > 4:
        pts[:3, 4, 20] = np.nan
        residuals[0, 2, 10:15] = -1.0

    def g(side, col):
        return grf[:n_an, grf_labels.index(f"ground_{col}".replace("SIDE", side))]

    plates = []
    # (side, type, plate x axis, plate z axis, centre mm, half sizes mm, origin mm)
    specs = [
        ("r", 2, [1, 0, 0], [0, -1, 0], [600.0, 0.0, -180.0], (300.0, 200.0), [2.0, -1.5, -40.0]),
        ("l", 4, [0, 0, 1], [0, -1, 0], [900.0, 0.0, -310.0], (250.0, 300.0), [-1.0, 0.5, -35.0]),
        ("r", 3, [0, 0, -1], [0, -1, 0], [1200.0, 0.0, -170.0], (200.0, 300.0), [120.0, 200.0, -45.0]),
    ]
    cal4 = np.array([
        [1.02, 0.01, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.98, 0.02, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.5, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 800.0, 5.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 810.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 400.0],
    ])
    for side, ptype, x, z, centre, (a, b), origin in specs:
        R = plate_axes(x, z)
        centre = np.array(centre)
        F_lab = -np.column_stack([g(side, f"force_SIDE_v{c}") for c in "xyz"])  # N, on the plate
        cop_lab = np.column_stack([g(side, f"force_SIDE_p{c}") for c in "xyz"]) * 1000.0  # mm
        T_lab = -np.column_stack([g(side, f"torque_SIDE_{c}") for c in "xyz"]) * 1000.0  # N mm
        stance = np.abs(F_lab[:, 1]) > 0.0
        f = F_lab @ R  # rows: R^T F
        r = (cop_lab - centre) @ R
        r[:, 2] = 0.0
        r[~stance] = 0.0
        t = T_lab @ R
        m_c = np.cross(r, f) + t
        o = np.array(origin)
        if ptype in (2, 4):
            m_raw = m_c - np.cross(f, o)
            sig = np.column_stack([f, m_raw])
            if ptype == 4:
                sig = sig @ np.linalg.inv(cal4).T
        else:
            a3, b3, z3 = o
            m8 = m_c - np.cross(f, np.array([0.0, 0.0, z3]))
            # Fx = c0+c1, Fy = c2+c3, Mz = b(c1-c0) + a(c2-c3) (split evenly between the two terms)
            c0 = f[:, 0] / 2 - m8[:, 2] / (4 * b3)
            c1 = f[:, 0] / 2 + m8[:, 2] / (4 * b3)
            c2 = f[:, 1] / 2 + m8[:, 2] / (4 * a3)
            c3 = f[:, 1] / 2 - m8[:, 2] / (4 * a3)
            # Fz = c4+c5+c6+c7, Mx = b(c4+c5-c6-c7), My = a(c5+c6-c4-c7): minimum-norm split
            A = np.array([[1, 1, 1, 1], [b3, b3, -b3, -b3], [-a3, a3, a3, -a3]], float)
            c47 = np.linalg.pinv(A) @ np.vstack([f[:, 2], m8[:, 0], m8[:, 1]])
            sig = np.column_stack([c0, c1, c2, c3, c47.T])
        plates.append((ptype, R, corners_of(centre, R, a, b), o, sig))

    emg = np.column_stack([anc[:n_an, anc_labels.index(c)] for c in EMG])
    scales = [1.0, 0.5, 2.0, 1.0][: len(EMG)]
    labels = list(EMG)
    channels = []
    cols = [emg[:, j] for j in range(len(EMG))]
    for i, (ptype, R, corners, o, sig) in enumerate(plates):
        chs = []
        for j in range(sig.shape[1]):
            cols.append(sig[:, j])
            labels.append(f"FP{i + 1}_{j + 1}")
            scales.append(1.0)
            chs.append(len(cols))
        channels.append(chs + [0] * (8 - len(chs)))

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(MARKERS)
    c.add_parameter("POINT", "UNITS", ["mm"])
    c["data"]["points"] = pts
    c["data"]["meta_points"] = {"residuals": residuals, "camera_masks": np.zeros((7, len(MARKERS), FRAMES), dtype=bool)}
    c["parameters"]["ANALOG"]["RATE"]["value"] = [100.0 * RATIO]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = tuple(labels)
    c["data"]["analogs"] = np.array(cols)[np.newaxis, :, :]
    c["parameters"]["ANALOG"]["SCALE"]["value"] = scales
    c["parameters"]["ANALOG"]["UNITS"]["value"] = ["counts"] * len(EMG) + ["V"] * (len(labels) - len(EMG))
    add_int_parameter(c, "FORCE_PLATFORM", "USED", [len(plates)])
    add_int_parameter(c, "FORCE_PLATFORM", "TYPE", [p[0] for p in plates])
    add_int_parameter(c, "FORCE_PLATFORM", "ZERO", [1, 0])
    corners = np.array([np.array(p[2]).T for p in plates]).transpose(1, 2, 0)  # 3 x 4 x n
    c.add_parameter("FORCE_PLATFORM", "CORNERS", corners)
    c.add_parameter("FORCE_PLATFORM", "ORIGIN", np.array([p[3] for p in plates]).T)
    add_int_parameter(c, "FORCE_PLATFORM", "CHANNEL", np.array(channels).T)
    cal = np.zeros((6, 6, len(plates)))
    for i, p in enumerate(plates):
        cal[:, :, i] = cal4 if p[0] == 4 else np.eye(6)
    c.add_parameter("FORCE_PLATFORM", "CAL_MATRIX", cal)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    c.write(path)
    data = open(path, "rb").read()
    print("wrote", path, len(data), "bytes")
    if not provenance:
        return
    with open(os.path.join(OUT, "PROVENANCE.tsv"), "w") as f:
        f.write("file\tsource_repository\tcommit\tpath\thow\tcredits\tbytes\tsha256\n")
        f.write(
            f"{NAME}\topensim-org/opensim-models\t20a888b9655e73fb84963d6e03eee3752cf6074b\t"
            "Pipelines/Rajagopal/ExpData/{motion_capture_walk.trc,grf_walk.mot,emg_walk_raw.anc}\t"
            "written by scripts/make_c3d_testfile.py with ezc3d " + ezc3d.__version__ + ": frames 1-160, 12 markers, EMG TA/SOL/GAS/VL, "
            "three force plates (types 2, 4, 3) whose signals reproduce the .mot's loads\t"
            "data of opensim-org/opensim-models (Apache-2.0; Rajagopal et al. 2016 walking trial)\t"
            f"{len(data)}\t{hashlib.sha256(data).hexdigest()}\n"
        )


if __name__ == "__main__":
    main()
