#!/usr/bin/env python3
"""Writes the two extra motions of the seed-000 three-motion study (issue 15): shoulder abduction
and scaption of the thorax-locked thoracoscapular model, as minimum-jerk elevations.

Each motion has the reference flexion motion's layout (``tsm_flexion_motion.mot``: 0-4 s at
100 Hz, radians, the same columns): every coordinate is held at the flexion motion's first row
except

* ``shoulder_elv``: minimum-jerk from the flexion motion's start value (-0.785 rad) up to a peak
  in 0-2 s and back in 2-4 s (``q0 + (q1 - q0) (10 s^3 - 15 s^4 + 6 s^5)``, ``s`` the phase
  time / 2 s); the peak is the flexion motion's (2.094 rad = 120 deg) for abduction and
  1.571 rad = 90 deg for scaption;
* ``plane_elv``: the plane of elevation, constant: 0 rad (abduction, the frontal plane of this
  model) and 0.61 rad = 35 deg (scaption, the scapular plane). The flexion motion has 1.33 rad.

Why scaption stops at 90 deg: with the scapula held (as in the flexion motion) the model's
muscles cannot hold the arm above about 100 deg in the scapular plane; without a device 57 of
401 frames of a 120 deg scaption fail static optimization, a 90 deg one solves every frame.

The clavicle and scapula coordinates stay constant, as in the flexion motion, so the AC
constraint holds as there. Usage (from the repository root; overwrites the two files):

    python3 examples/motions/make_shoulder_motions.py
"""
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SRC = REPO / "testdata" / "opensim-reference" / "thoracoscapular" / "tsm_flexion_motion.mot"
OUT = Path(__file__).resolve().parent
# motion -> (plane_elv, peak shoulder_elv or None for the flexion motion's peak), rad
PLANES = {"abduction": (0.0, None), "scaption": (0.6108652381980153, 1.5707963267948966)}


def read_mot(path):
    lines = path.read_text().splitlines()
    end = next(i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader")
    names = lines[end + 1].split("\t")
    rows = [[float(v) for v in ln.split()] for ln in lines[end + 2:] if ln.strip()]
    return names, rows


def min_jerk(s):
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def main():
    names, rows = read_mot(SRC)
    elv, plane = names.index("shoulder_elv"), names.index("plane_elv")
    q0 = rows[0][elv]
    for motion, (plane_rad, peak) in PLANES.items():
        q1 = peak if peak is not None else max(r[elv] for r in rows)
        out = []
        for r in rows:
            t = r[0]
            row = list(rows[0])
            row[0] = t
            s = min_jerk(t / 2.0) if t <= 2.0 else min_jerk((4.0 - t) / 2.0)
            row[elv] = q0 + (q1 - q0) * s
            row[plane] = plane_rad
            out.append(row)
        text = [f"tsm_{motion}_motion", "version=1", f"nRows={len(out)}", f"nColumns={len(names)}", "inDegrees=no", "endheader", "\t".join(names)]
        text += ["\t".join(f"{v:.10f}" if k == 0 else repr(v) for k, v in enumerate(r)) for r in out]
        path = OUT / f"tsm_{motion}_motion.mot"
        path.write_text("\n".join(text) + "\n")
        print(f"wrote {path.relative_to(REPO)}: {len(out)} rows, shoulder_elv {q0:.4f} -> {q1:.4f} rad, plane_elv {plane_rad:.4f} rad")


if __name__ == "__main__":
    main()
