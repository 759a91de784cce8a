"""Shared helpers of the `sinew` Python package tests: the repository paths, the `sinew` CLI the
results are compared with, and a reader for the `.sto` files it writes.

The CLI is `$SINEW_BIN`, else `target/release/sinew` of this checkout (`cargo build --release -p
sinew-cli`); a missing binary or data file fails the test (nothing is skipped).
"""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
ARM26 = ROOT / "testdata" / "opensim-reference" / "arm26"
ELBOW = ROOT / "examples" / "elbow"
STUDIES = ROOT / "examples" / "studies"
# Digits after the decimal point the CLI writes: every value above ~1e-40 in magnitude then reads
# back as the exact double it printed (Rust prints the exact decimal expansion), so the file
# holds the CLI's numbers bit for bit.
EXACT_PRECISION = 60


def sinew_bin() -> Path:
    path = Path(os.environ.get("SINEW_BIN", ROOT / "target" / "release" / "sinew"))
    assert path.is_file(), f"the sinew CLI is missing at {path} (cargo build --release -p sinew-cli, or set SINEW_BIN)"
    return path


def run_cli(*args) -> str:
    """Runs the CLI, fails the test with its stderr on a non-zero exit, returns stdout."""
    p = subprocess.run([str(sinew_bin()), *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 0, f"sinew {' '.join(map(str, args))} failed ({p.returncode}):\n{p.stderr}"
    return p.stdout


def read_sto(path):
    """(labels without time, time array, values array frames x labels) of a Storage file."""
    lines = Path(path).read_text().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    labels = lines[end + 1].split("\t")
    assert labels[0] == "time", labels
    rows = np.array([[float(x) for x in l.split()] for l in lines[end + 2:] if l.strip()], dtype=float)
    return labels[1:], rows[:, 0], rows[:, 1:]


def assert_bitwise(name, ours, theirs):
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert ours.shape == theirs.shape, f"{name}: shape {ours.shape} vs CLI {theirs.shape}"
    diff = np.abs(ours - theirs).max() if ours.size else 0.0
    print(f"{name}: {ours.size} values, max |python - CLI| = {diff:.3e}")
    assert np.array_equal(ours, theirs), f"{name}: differs from the CLI by up to {diff}"


@pytest.fixture(scope="session")
def arm26():
    import sinew

    return sinew.Model.load(ARM26 / "arm26.osim", muscle_type="Thelen2003Muscle_Deprecated")
