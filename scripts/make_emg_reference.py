#!/usr/bin/env python3
"""EMG processing reference for crates/sinew-analyses/tests/conformance_emg.rs.

Reads the raw EMG of testdata's Rajagopal walking trial (emg_walk_raw.anc, 2000 Hz) with its
own small parser, and processes the ten EMG channels with scipy.signal.butter + filtfilt
(default padding: padtype='odd', padlen=3*max(len(a), len(b))) by two recipes:

- seed001: band-pass 30-450 Hz, rectification, low-pass 6 Hz, zero-phase 2nd-order Butterworth;
- rajagopal: band-pass 50-500 Hz butter(6), rectification, low-pass 7.5 Hz butter(4), zero-phase.

Writes to crates/sinew-analyses/tests/data/emg/:
- coefficients.csv: b and a of each filter (`recipe,filter,b|a,values...`, 17 digits);
- <recipe>_envelope.csv: every 10th sample (row index, time, envelope per channel, unnormalized),
  then the per-channel peak over all samples; 17 significant digits;
- seed001_bandpassed_SOL.csv: the band-passed SOL channel, every 10th sample.

Run from the repository root: python3 scripts/make_emg_reference.py
"""
import os
import sys

import numpy as np
import scipy
from scipy import signal

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ANC = os.path.join(ROOT, "testdata", "opensim-models", "Pipelines", "Rajagopal", "ExpData", "emg_walk_raw.anc")
OUT = os.path.join(ROOT, "crates", "sinew-analyses", "tests", "data", "emg")
CHANNELS = ["SOL", "GAS", "TA", "MH", "BF", "VL", "VM", "RF", "GMAX", "GMED"]
STEP = 10

RECIPES = {
    "seed001": {"band": (2, 30.0, 450.0), "low": (2, 6.0)},
    "rajagopal": {"band": (6, 50.0, 500.0), "low": (4, 7.5)},
}


def read_anc(path):
    with open(path) as f:
        lines = [l.rstrip("\r\n") for l in f]
    name_i = next(i for i, l in enumerate(lines) if l.split("\t")[0] == "Name")
    labels = [x for x in lines[name_i].split("\t")[1:] if x != ""]
    rate = None
    for l in lines[:name_i]:
        f = l.split("\t")
        for k, v in zip(f[0::2], f[1::2]):
            if k == "PreciseRate:":
                rate = float(v)
    rows = [[float(x) for x in l.split("\t") if x != ""] for l in lines[name_i + 3:] if l.strip()]
    data = np.array(rows)
    return rate, labels, data[:, 0], data[:, 1:]


def main():
    rate, labels, t, data = read_anc(ANC)
    os.makedirs(OUT, exist_ok=True)
    coeffs = [f"# scipy {scipy.__version__}, rate {rate!r} Hz"]
    for name, r in RECIPES.items():
        n, lo, hi = r["band"]
        bb, ab = signal.butter(n, [lo, hi], btype="bandpass", fs=rate)
        nl, fl = r["low"]
        bl, al = signal.butter(nl, fl, btype="lowpass", fs=rate)
        for filt, b, a in [("band", bb, ab), ("low", bl, al)]:
            coeffs.append(f"{name},{filt},b," + ",".join(repr(float(v)) for v in b))
            coeffs.append(f"{name},{filt},a," + ",".join(repr(float(v)) for v in a))
        env = []
        for c in CHANNELS:
            x = data[:, labels.index(c)]
            y = signal.filtfilt(bb, ab, x)
            if name == "seed001" and c == "SOL":
                with open(os.path.join(OUT, "seed001_bandpassed_SOL.csv"), "w") as f:
                    f.write("row,time,SOL\n")
                    for i in range(0, len(y), STEP):
                        f.write(f"{i},{float(t[i])!r},{float(y[i])!r}\n")
            env.append(signal.filtfilt(bl, al, np.abs(y)))
        env = np.array(env)
        with open(os.path.join(OUT, f"{name}_envelope.csv"), "w") as f:
            f.write("row,time," + ",".join(CHANNELS) + "\n")
            for i in range(0, env.shape[1], STEP):
                f.write(f"{i},{float(t[i])!r}," + ",".join(repr(float(v)) for v in env[:, i]) + "\n")
            f.write("peak,," + ",".join(repr(float(v)) for v in env.max(axis=1)) + "\n")
    with open(os.path.join(OUT, "coefficients.csv"), "w") as f:
        f.write("\n".join(coeffs) + "\n")
    print("wrote", OUT)


if __name__ == "__main__":
    sys.exit(main())
