//! `sinew.Study`: a device design study from its TOML, evaluated design by design from Python
//! (so any optimizer can drive `evaluate`) or run whole as `sinew study` runs it.
//!
//! The [`Engine`] owns its compiled [`Study`] (shared through an `Arc`), so a `Study` object
//! is just the engine.

use crate::{array1, array2, err};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sinew_design::output::write_results;
use sinew_design::run::{feasible, run_study};
use sinew_design::runner::{DesignResult, Engine, Evaluation};
use sinew_design::study::Study;
use std::path::{Path, PathBuf};

/// A design study: model, motions, devices bound to design variables, objective and search.
#[pyclass(module = "sinew", frozen, name = "Study")]
pub struct PyStudy {
    /// The compiled study with its per-motion caches and no-device baselines.
    engine: Engine,
}

/// Where a study's text comes from.
enum Source {
    /// A file.
    File(PathBuf),
    /// The text itself, named by a path whose folder resolves relative paths.
    Text(String, PathBuf),
}

/// A `str` is a path if it is one line naming an existing file or ending in `.toml`; an
/// `os.PathLike` is always a path; anything else is TOML text.
fn source(arg: &Bound<'_, PyAny>, base_dir: Option<PathBuf>) -> PyResult<Source> {
    if let Ok(text) = arg.extract::<String>() {
        let one_line = !text.contains('\n');
        if one_line && (text.trim_end().ends_with(".toml") || Path::new(&text).is_file()) {
            return Ok(Source::File(PathBuf::from(text)));
        }
        let name = base_dir.map(|d| d.join("<string>")).unwrap_or_else(|| PathBuf::from("<string>"));
        return Ok(Source::Text(text, name));
    }
    Ok(Source::File(arg.extract::<PathBuf>()?))
}

/// A serde value (metrics) as a Python object.
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    Ok(match v {
        serde_json::Value::Null => py.None().into_bound(py),
        serde_json::Value::Bool(b) => b.into_bound_py_any(py)?,
        serde_json::Value::Number(n) => n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?,
        serde_json::Value::String(s) => s.into_bound_py_any(py)?,
        serde_json::Value::Array(a) => PyList::new(py, a.iter().map(|x| json_to_py(py, x)).collect::<PyResult<Vec<_>>>()?)?.into_any(),
        serde_json::Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// One motion's evaluation: every metric and the failed frame count.
fn evaluation_dict<'py>(py: Python<'py>, e: &Evaluation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let metrics = serde_json::to_value(e.metrics).map_err(err)?;
    d.set_item("metrics", json_to_py(py, &metrics)?)?;
    d.set_item("failed_frames", e.failed_frames)?;
    Ok(d)
}

impl PyStudy {
    fn engine(&self) -> &Engine {
        &self.engine
    }

    fn study(&self) -> &Study {
        &self.engine.study
    }

    /// Checks a design vector: one finite value per variable, inside its range.
    fn check_x(&self, x: &[f64]) -> PyResult<()> {
        let vars = &self.study().variables;
        if x.len() != vars.len() {
            return Err(err(format!(
                "{}: the design has {} values but the study has {} variables ({})",
                self.study().file.display(),
                x.len(),
                vars.len(),
                vars.iter().map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ")
            )));
        }
        for (v, &xi) in vars.iter().zip(x) {
            if !(v.lower..=v.upper).contains(&xi) {
                return Err(err(format!("{}: variable '{}' = {xi} is outside its range [{}, {}]", self.study().file.display(), v.name, v.lower, v.upper)));
            }
        }
        Ok(())
    }

    /// A design's result as a dict: score, per-motion scores, metrics and failed frames.
    fn design_dict<'py>(&self, py: Python<'py>, r: &DesignResult) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("x", r.x.clone())?;
        d.set_item("score", r.score)?;
        d.set_item("feasible", feasible(self.study(), &r.x))?;
        let motions = PyDict::new(py);
        for (mi, m) in self.engine().motions.iter().enumerate() {
            let e = evaluation_dict(py, &r.evaluations[mi])?;
            e.set_item("score", r.scores[mi])?;
            motions.set_item(&m.name, e)?;
        }
        d.set_item("motions", motions)?;
        Ok(d)
    }
}

#[pymethods]
impl PyStudy {
    /// Reads and compiles a study from a `.toml` path or from TOML text (relative paths in
    /// text start from `base_dir`, default the working directory), then builds its caches and
    /// no-device baselines.
    #[staticmethod]
    #[pyo3(signature = (source, base_dir = None))]
    fn from_toml(py: Python<'_>, source: &Bound<'_, PyAny>, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let src = self::source(source, base_dir)?;
        let engine = py
            .detach(|| -> Result<Engine, String> {
                let study = match src {
                    Source::File(p) => Study::load(&p),
                    Source::Text(t, p) => Study::from_toml_str(&t, &p),
                };
                let study = study.map_err(|e| format!("invalid study file:\n{e}"))?;
                Engine::new(study).map_err(|e| e.to_string())
            })
            .map_err(err)?;
        Ok(PyStudy { engine })
    }

    /// The study's name.
    #[getter]
    fn name(&self) -> String {
        self.study().name.clone()
    }

    /// The study file (`<string>` for text).
    #[getter]
    fn file(&self) -> PathBuf {
        self.study().file.clone()
    }

    /// Design variable names, in the order `evaluate` takes them.
    #[getter]
    fn variable_names(&self) -> Vec<String> {
        self.study().variables.iter().map(|v| v.name.clone()).collect()
    }

    /// `(lower, upper)` per variable (e.g. scipy's `bounds`).
    #[getter]
    fn bounds(&self) -> Vec<(f64, f64)> {
        self.study().variables.iter().map(|v| (v.lower, v.upper)).collect()
    }

    /// Grid steps per variable (`None` where not given).
    #[getter]
    fn steps(&self) -> Vec<Option<usize>> {
        self.study().variables.iter().map(|v| v.steps).collect()
    }

    /// Motion names.
    #[getter]
    fn motion_names(&self) -> Vec<String> {
        self.engine().motions.iter().map(|m| m.name.clone()).collect()
    }

    /// The objective kind (e.g. `joint_reaction_peak`); scores are ratios to the no-device
    /// baseline unless the study sets `ratio = false`.
    #[getter]
    fn objective(&self) -> String {
        self.study().objective.kind.name().to_string()
    }

    /// The no-device baseline per motion: `{motion: {"metrics": {...}, "failed_frames": n}}`.
    fn baseline<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for m in &self.engine().motions {
            d.set_item(&m.name, evaluation_dict(py, &m.baseline)?)?;
        }
        Ok(d)
    }

    /// The objective of design `x` (one value per variable, within its range; lower is better),
    /// as the study's search scores it.
    fn evaluate(&self, py: Python<'_>, x: Vec<f64>) -> PyResult<f64> {
        self.check_x(&x)?;
        Ok(py.detach(|| self.engine().evaluate(&x, false)).score)
    }

    /// Design `x` in full: `{"x", "score", "feasible", "motions": {motion: {"score", "metrics", "failed_frames"}}}`.
    fn evaluate_design<'py>(&self, py: Python<'py>, x: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        self.check_x(&x)?;
        let r = py.detach(|| self.engine().evaluate(&x, false));
        self.design_dict(py, &r)
    }

    /// Runs the study's own search (as `sinew study`), in parallel; with `out`, writes
    /// `results.csv`, `best.toml` and the series there as the CLI does (no report). Returns
    /// `{"strategy", "ids", "x" (designs x variables), "score", "excluded", "best"}`.
    #[pyo3(signature = (out = None))]
    fn run<'py>(&self, py: Python<'py>, out: Option<PathBuf>) -> PyResult<Bound<'py, PyDict>> {
        let engine = self.engine();
        let run = py
            .detach(|| -> Result<_, String> {
                let run = run_study(engine, None, &|_, _| {});
                if let Some(dir) = &out {
                    write_results(engine, &run, dir).map_err(|e| format!("writing results to {}: {e}", dir.display()))?;
                }
                Ok(run)
            })
            .map_err(err)?;
        let d = PyDict::new(py);
        d.set_item("strategy", run.strategy)?;
        d.set_item("ids", run.rows.iter().map(|r| r.id).collect::<Vec<_>>())?;
        let xs: Vec<Vec<f64>> = run.rows.iter().map(|r| r.result.x.clone()).collect();
        d.set_item("x", array2(py, &xs, self.study().variables.len())?)?;
        d.set_item("score", array1(py, &run.rows.iter().map(|r| r.result.score).collect::<Vec<_>>()))?;
        d.set_item("excluded", run.excluded)?;
        match run.best {
            Some(b) => {
                let best = self.design_dict(py, &run.rows[b].result)?;
                best.set_item("id", run.rows[b].id)?;
                d.set_item("best", best)?
            }
            None => d.set_item("best", py.None())?,
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let s = self.study();
        format!(
            "<sinew.Study '{}' from {}: {} variables, {} motions, objective {}>",
            s.name,
            s.file.display(),
            s.variables.len(),
            s.motions.len(),
            s.objective.kind.name()
        )
    }
}

/// Adds `Study` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStudy>()
}
