"""Design studies from Python on examples/studies/elbow_cable_grid.toml (a 5 x 5 grid of cable
anchors on the project's elbow model): `study.evaluate` at every grid point equals the matching
row of the `results.csv` that `sinew study` writes, `study.run()` equals the CLI's run, and a
scipy optimizer driving `study.evaluate` over one design variable finds a design no worse than
the grid's best."""

import csv

import numpy as np
import pytest
import scipy.optimize

import sinew
from conftest import STUDIES, run_cli

STUDY = STUDIES / "elbow_cable_grid.toml"


@pytest.fixture(scope="module")
def study():
    return sinew.Study.from_toml(STUDY)


@pytest.fixture(scope="module")
def cli_rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("elbow_cable_grid")
    run_cli("study", STUDY, "--out", out, "--no-report")
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 25
    return rows


def test_properties(study):
    assert study.name == "elbow_cable_grid"
    assert study.variable_names == ["anchor_ventral", "anchor_distal"]
    assert study.bounds == [(0.01, 0.05), (-0.2, -0.04)]
    assert study.steps == [5, 5]
    assert study.motion_names == ["flexion"]
    assert study.objective == "joint_reaction_peak"


def test_evaluate_equals_results_csv(study, cli_rows):
    base = study.baseline()["flexion"]
    assert base["failed_frames"] == 0
    worst = 0.0
    for row in cli_rows:
        # results.csv prints the shortest text that reads back as the same double.
        x = [float(row[v]) for v in study.variable_names]
        score = study.evaluate(x)
        d = study.evaluate_design(x)
        m = d["motions"]["flexion"]
        worst = max(worst, abs(score - float(row["score"])))
        assert score == float(row["score"]) == d["score"]
        assert m["score"] == float(row["flexion_score"])
        assert m["metrics"]["joint_reaction_peak"] == float(row["flexion_joint_reaction_peak"])
        assert base["metrics"]["joint_reaction_peak"] == float(row["flexion_joint_reaction_peak_baseline"])
        assert m["failed_frames"] == int(row["flexion_failed_frames"])
        assert np.isclose(m["metrics"]["effort"] / base["metrics"]["effort"], float(row["flexion_effort_ratio"]), rtol=1e-15, atol=0)
    print(f"{len(cli_rows)} designs: max |evaluate - results.csv score| = {worst:.3e}")


def test_run_equals_cli(study, cli_rows, tmp_path):
    r = study.run(out=tmp_path)
    assert r["strategy"] == "grid" and r["excluded"] == 0
    by_id = {int(row["design"]): row for row in cli_rows}
    assert sorted(r["ids"]) == sorted(by_id)
    for i, x, s in zip(r["ids"], r["x"], r["score"]):
        assert s == float(by_id[i]["score"])
        assert list(x) == [float(by_id[i][v]) for v in study.variable_names]
    best = min(cli_rows, key=lambda row: (float(row["score"]), int(row["design"])))
    assert r["best"]["id"] == int(best["design"]) and r["best"]["score"] == float(best["score"])
    assert (tmp_path / "results.csv").read_text().splitlines()[0].startswith("design,anchor_ventral,anchor_distal,score")


def test_scipy_optimizes_one_variable(study, cli_rows):
    """The user's own optimizer on one design variable: L-BFGS-B over the forearm anchor's
    position along the forearm, the ventral offset held at the grid best's value."""
    best = min(cli_rows, key=lambda row: float(row["score"]))
    grid_best = float(best["score"])
    ventral = float(best["anchor_ventral"])
    (lo, hi) = study.bounds[1]
    calls = []

    def objective(z):
        calls.append(z[0])
        return study.evaluate([ventral, float(z[0])])

    res = scipy.optimize.minimize(objective, x0=[0.5 * (lo + hi)], bounds=[(lo, hi)], method="L-BFGS-B")
    print(f"scipy L-BFGS-B: anchor_distal = {res.x[0]:.6f}, score {res.fun:.9f} after {len(calls)} evaluations; grid best {grid_best:.9f} at {best['anchor_distal']}")
    assert res.fun <= grid_best, (res.fun, grid_best)
    assert lo <= res.x[0] <= hi


def test_from_text_equals_file(study):
    text = STUDY.read_text()
    s2 = sinew.Study.from_toml(text, base_dir=STUDIES)
    x = [0.03, -0.12]
    assert s2.evaluate(x) == study.evaluate(x)
    assert s2.baseline() == study.baseline()


def test_bad_study_names_file_and_line(study):
    text = STUDY.read_text()
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.strip() == 'name = "anchor_distal"') - 1
    bad = text.replace('range = [-0.20, -0.04]', 'range = [-0.04, -0.20]')
    with pytest.raises(sinew.SinewError) as e:
        sinew.Study.from_toml(bad, base_dir=STUDIES)
    print(e.value)
    assert f"<string>:{line}: variable 'anchor_distal': range" in str(e.value)
    with pytest.raises(sinew.SinewError, match="outside its range"):
        study.evaluate([0.3, -0.1])
    with pytest.raises(sinew.SinewError, match="2 variables"):
        study.evaluate([0.03])


def test_seed000_evaluate_equals_results_csv(tmp_path):
    """The issue's seed-000 example (exotendon on the thorax-locked thoracoscapular shoulder,
    21 x 21 grid, ~10 s for the CLI): every 10th design and the best equal their results.csv rows."""
    file = STUDIES / "shoulder_exotendon_seed000.toml"
    run_cli("study", file, "--out", tmp_path, "--no-report")
    with open(tmp_path / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 441
    study = sinew.Study.from_toml(file)
    best = min(rows, key=lambda row: (float(row["score"]), int(row["design"])))
    checked = rows[::10] + [best]
    for row in checked:
        x = [float(row[v]) for v in study.variable_names]
        d = study.evaluate_design(x)
        assert d["score"] == float(row["score"]), (row["design"], d["score"], row["score"])
        assert d["motions"]["flexion"]["metrics"]["effort"] == float(row["flexion_effort"])
        assert d["motions"]["flexion"]["failed_frames"] == int(row["flexion_failed_frames"])
    print(f"seed 000: {len(checked)} of {len(rows)} designs equal results.csv; best design {best['design']} score {best['score']}")
