//! The one module that writes a study's output folder: `results.csv`, `best.toml` (a runnable
//! single-design study), `series_<motion>.json`, `interfaces_<motion>.csv`, `emg_<motion>.csv`
//! (a motion with `emg`), `study.toml`. Each
//! file's content is also available through a function writing to any `io::Write`.

use crate::run::{Row, StudyRun};
use crate::runner::{Engine, Series};
use crate::spec::ObjectiveKind;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A file of the output folder could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Creating or writing `path` failed.
    #[error("{}: cannot write: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The study text could not be turned into `best.toml`.
    #[error("best.toml: {0}")]
    Best(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io { path: path.to_path_buf(), source }
}

/// A design variable's value as written: the shortest text that reads back as the evaluated
/// value (grid values are already clean decimals, see [`crate::search::grid::grid_axis`]), so
/// every row of `results.csv` can be re-evaluated exactly.
pub fn design_value(x: f64) -> String {
    // `+ 0.0` writes a negative zero as 0.
    format!("{}", x + 0.0)
}

/// The header of `results.csv`.
pub fn csv_header(engine: &Engine) -> String {
    let study = &engine.study;
    let mut h = String::from("design");
    for v in &study.variables {
        h.push(',');
        h.push_str(&v.name);
    }
    h.push_str(",score");
    let k = study.objective.kind.name();
    for m in &engine.motions {
        h.push_str(&format!(",{0}_{k},{0}_{k}_baseline,{0}_score,{0}_effort_ratio,{0}_failed_frames", m.name));
    }
    h
}

/// One line of `results.csv`.
pub fn csv_row(engine: &Engine, row: &Row) -> String {
    let study = &engine.study;
    let mut s = format!("{}", row.id);
    for v in &row.result.x {
        s.push(',');
        s.push_str(&design_value(*v));
    }
    s.push_str(&format!(",{}", row.result.score));
    for (mi, m) in engine.motions.iter().enumerate() {
        let e = &row.result.evaluations[mi];
        let (val, base) = match study.objective.kind {
            ObjectiveKind::Weighted => (row.result.scores[mi], 1.0),
            ObjectiveKind::Metric(k) => (e.metrics.get(k), m.baseline.metrics.get(k)),
        };
        let er = crate::objective::ratio(e.metrics.effort, m.baseline.metrics.effort);
        s.push_str(&format!(",{val},{base},{},{er},{}", row.result.scores[mi], e.failed_frames));
    }
    s
}

/// Writes `results.csv` (rows sorted by design id).
pub fn write_results_csv(engine: &Engine, run: &StudyRun, w: &mut dyn Write) -> std::io::Result<()> {
    let mut rows: Vec<&Row> = run.rows.iter().collect();
    rows.sort_by_key(|r| r.id);
    writeln!(w, "{}", csv_header(engine))?;
    for r in rows {
        writeln!(w, "{}", csv_row(engine, r))?;
    }
    Ok(())
}

/// The study's objective baseline per motion: the metric without any device (or 1 for a
/// weighted objective of ratios), as `(motion, value)`.
pub fn objective_baselines(engine: &Engine) -> Vec<(String, f64)> {
    engine
        .motions
        .iter()
        .map(|m| {
            let v = match engine.study.objective.kind {
                ObjectiveKind::Weighted => 1.0,
                ObjectiveKind::Metric(k) => m.baseline.metrics.get(k),
            };
            (m.name.clone(), v)
        })
        .collect()
}

/// Writes `series_<motion>.json` for motion `mi`: the per-frame series of the no-device
/// baseline and of the design `x`; returns the design's series (for the interfaces file).
pub fn write_series_json(engine: &Engine, x: &[f64], mi: usize, w: &mut dyn Write) -> std::io::Result<Option<Series>> {
    let devices = engine.study.devices_at(&engine.tree, x);
    let base = engine.evaluate_motion(&[], mi, true);
    let best = engine.evaluate_motion(&devices, mi, true);
    let doc = serde_json::json!({
        "motion": engine.motions[mi].name,
        "design": x,
        "variables": engine.study.variables.iter().map(|v| v.name.clone()).collect::<Vec<_>>(),
        "baseline": base.series,
        "best": best.series,
        "baseline_metrics": base.metrics,
        "best_metrics": best.metrics,
    });
    serde_json::to_writer(&mut *w, &doc).map_err(std::io::Error::other)?;
    Ok(best.series)
}

/// The device interface forces of a series as CSV: time, then per device and slot (path points,
/// wrap surfaces, cuffs, contact-cuff nodes) the ground components and magnitude (N) it applies
/// there (`<device>/<slot>/fx_N, fy_N, fz_N, magnitude_N`); for contact-cuff nodes also
/// `normal_N` (along the exo cuff's inward normal, pressing on the limb) and `shear_N` (the
/// force's component across it); for slots with a contact area `pressure_kPa`, which is
/// normal force / area for contact nodes (as the `contact_pressure_peak` metric) and
/// magnitude / area for the other (single-force) cuffs.
pub fn write_interfaces_csv(se: &Series, w: &mut dyn Write) -> std::io::Result<()> {
    let area = |di: usize, k: usize| se.interface_areas_m2.get(di).and_then(|a| a.get(k)).copied().flatten();
    let has_normal = |di: usize| se.interface_normals_n.first().and_then(|f| f.get(di)).is_some_and(|v| !v.is_empty());
    write!(w, "time")?;
    for (di, names) in se.interface_names.iter().enumerate() {
        for (k, n) in names.iter().enumerate() {
            for c in ["fx", "fy", "fz", "magnitude"] {
                write!(w, ",{}/{n}/{c}_N", se.device_names[di])?;
            }
            if has_normal(di) {
                write!(w, ",{0}/{n}/normal_N,{0}/{n}/shear_N", se.device_names[di])?;
            }
            if area(di, k).is_some() {
                write!(w, ",{}/{n}/pressure_kPa", se.device_names[di])?;
            }
        }
    }
    writeln!(w)?;
    for (fi, t) in se.time.iter().enumerate() {
        write!(w, "{t}")?;
        for (di, dev) in se.interfaces[fi].iter().enumerate() {
            let normals = se.interface_normals_n.get(fi).and_then(|f| f.get(di)).filter(|_| has_normal(di));
            for (k, f) in dev.iter().enumerate() {
                let mag = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
                // (+ 0.0 writes a negative zero as 0)
                write!(w, ",{},{},{},{mag}", f[0] + 0.0, f[1] + 0.0, f[2] + 0.0)?;
                let normal = normals.map(|v| v.get(k).copied().unwrap_or(f64::NAN));
                if let Some(fnorm) = normal {
                    let shear = (mag * mag - fnorm * fnorm).max(0.0).sqrt();
                    write!(w, ",{},{shear}", fnorm + 0.0)?;
                }
                if let Some(a) = area(di, k) {
                    write!(w, ",{}", normal.unwrap_or(mag) / a * 1e-3 + 0.0)?;
                }
            }
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Replaces every `"$var"` string in a TOML item by its value.
fn substitute(item: &mut toml_edit::Item, values: &[(String, f64)]) {
    match item {
        toml_edit::Item::Value(v) => substitute_value(v, values),
        toml_edit::Item::Table(t) => t.iter_mut().for_each(|(_, i)| substitute(i, values)),
        toml_edit::Item::ArrayOfTables(a) => a.iter_mut().for_each(|t| t.iter_mut().for_each(|(_, i)| substitute(i, values))),
        toml_edit::Item::None => {}
    }
}

fn substitute_value(v: &mut toml_edit::Value, values: &[(String, f64)]) {
    match v {
        toml_edit::Value::String(s) => {
            if let Some((_, x)) = s.value().strip_prefix('$').and_then(|n| values.iter().find(|(m, _)| m == n)) {
                let decor = v.decor().clone();
                *v = toml_edit::Value::from(*x);
                *v.decor_mut() = decor;
            }
        }
        toml_edit::Value::Array(a) => a.iter_mut().for_each(|e| substitute_value(e, values)),
        toml_edit::Value::InlineTable(t) => t.iter_mut().for_each(|(_, e)| substitute_value(e, values)),
        _ => {}
    }
}

/// Writes `best.toml`: the study file with every `"$var"` replaced by the best design's value,
/// without its `[[variable]]`s (a grid search of the one design), with the model and motion
/// paths made absolute, and a `[best]` table recording the design id, scores and values. Run it
/// with `sinew study best.toml --out DIR`.
pub fn write_best_toml(engine: &Engine, row: &Row, w: &mut dyn Write) -> Result<(), OutputError> {
    let study = &engine.study;
    let mut doc: toml_edit::DocumentMut = study.text.parse().map_err(|e: toml_edit::TomlError| OutputError::Best(e.to_string()))?;
    let values: Vec<(String, f64)> = study.variables.iter().zip(&row.result.x).map(|(v, x)| (v.name.clone(), *x)).collect();
    for (_, item) in doc.iter_mut() {
        substitute(item, &values);
    }
    doc.remove("variable");
    doc.remove("best");
    let mut search = toml_edit::Table::new();
    search.insert("kind", toml_edit::value("grid"));
    doc.insert("search", toml_edit::Item::Table(search));
    let dir = study.file.parent().unwrap_or(Path::new("."));
    let absolute = |p: &str| {
        let j = dir.join(p);
        std::fs::canonicalize(&j).unwrap_or(j).display().to_string()
    };
    if let Some(m) = doc.get_mut("study").and_then(|s| s.get_mut("model")) {
        if let Some(p) = m.as_str().map(absolute) {
            *m = toml_edit::value(p);
        }
    }
    if let Some(ms) = doc.get_mut("motion").and_then(|m| m.as_array_of_tables_mut()) {
        for t in ms.iter_mut() {
            if let Some(p) = t.get("file").and_then(|f| f.as_str()).map(absolute) {
                t.insert("file", toml_edit::value(p));
            }
        }
    }
    let mut best = toml_edit::Table::new();
    best.insert("design", toml_edit::value(row.id as i64));
    best.insert("score", toml_edit::value(row.result.score));
    for (n, x) in &values {
        best.insert(n, toml_edit::value(*x));
    }
    for (mi, m) in engine.motions.iter().enumerate() {
        best.insert(&format!("{}_score", m.name), toml_edit::value(row.result.scores[mi]));
        best.insert(&format!("{}_failed_frames", m.name), toml_edit::value(row.result.evaluations[mi].failed_frames as i64));
    }
    best.decor_mut().set_prefix("\n# The best design of the study (not read by `sinew study`).\n");
    doc.insert("best", toml_edit::Item::Table(best));
    let header =
        format!("# Best design {} of study '{}' (score {}): the study with the design's values, runnable as is.\n", row.id, study.name, row.result.score);
    let bad = |e: std::io::Error| OutputError::Io { path: PathBuf::from("best.toml"), source: e };
    w.write_all(header.as_bytes()).map_err(bad)?;
    w.write_all(doc.to_string().as_bytes()).map_err(bad)?;
    Ok(())
}

/// Writes the output folder of a run: `results.csv`, `study.toml`, and for the best design
/// `best.toml`, `series_<motion>.json` and `interfaces_<motion>.csv`. Returns the files written.
pub fn write_results(engine: &Engine, run: &StudyRun, dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut written = Vec::new();
    let mut file = |name: &str, f: &mut dyn FnMut(&mut dyn Write) -> Result<(), OutputError>| -> Result<(), OutputError> {
        let p = dir.join(name);
        let mut w = std::io::BufWriter::new(std::fs::File::create(&p).map_err(io(&p))?);
        f(&mut w)?;
        w.flush().map_err(io(&p))?;
        written.push(p);
        Ok(())
    };
    let e = |name: &'static str| move |s: std::io::Error| OutputError::Io { path: PathBuf::from(name), source: s };
    file("results.csv", &mut |w| write_results_csv(engine, run, w).map_err(e("results.csv")))?;
    file("study.toml", &mut |w| w.write_all(engine.study.text.as_bytes()).map_err(e("study.toml")))?;
    if let Some(b) = run.best {
        let row = &run.rows[b];
        file("best.toml", &mut |w| write_best_toml(engine, row, w))?;
        for (mi, m) in engine.motions.iter().enumerate() {
            let mut series = None;
            file(&format!("series_{}.json", m.name), &mut |w| {
                series = write_series_json(engine, &row.result.x, mi, w).map_err(e("series.json"))?;
                Ok(())
            })?;
            // The motion's EMG envelopes at its frames (the study's `emg`), read by the report.
            if let (Some(emg), Some(se)) = (&engine.study.motions[mi].emg, &series) {
                let from = PathBuf::from(format!("motion '{}'", m.name));
                file(&format!("emg_{}.csv", m.name), &mut |w| crate::emg::write_emg_csv(emg, &se.time, &from, w).map_err(e("emg.csv")))?;
            }
            if let Some(se) = series.filter(|se| se.interface_names.iter().any(|n| !n.is_empty())) {
                file(&format!("interfaces_{}.csv", m.name), &mut |w| write_interfaces_csv(&se, w).map_err(e("interfaces.csv")))?;
            }
            // The 3-D view's frames (no device and the best design), read by the report.
            file(&format!("view_frames_{}.bin", m.name), &mut |w| {
                crate::view_frames::ViewFrames::of_study(engine, Some(&row.result.x), mi).write(&engine.study.model, w).map_err(e("view_frames.bin"))
            })?;
        }
        if let Some((model_file, geometry)) = study_model_file(engine).and_then(|f| crate::view_frames::geometry_dir_beside(&f).map(|g| (f, g))) {
            if let Ok(meshes) = sinew_model::io::vtp::model_meshes(&model_file) {
                file("view_meshes.bin", &mut |w| {
                    crate::view_frames::write_meshes(&engine.study.model, &meshes, &geometry, w).map(|_| ()).map_err(e("view_meshes.bin"))
                })?;
            }
        }
    }
    Ok(written)
}

/// The study's model file (`[study] model`, relative to the study file), if the text names one.
fn study_model_file(engine: &Engine) -> Option<PathBuf> {
    let doc: toml::Table = engine.study.text.parse().ok()?;
    let m = doc.get("study")?.get("model")?.as_str()?;
    Some(engine.study.file.parent().unwrap_or(Path::new(".")).join(m))
}

/// `subjects.csv` of a study over `[[subject]]`s: one line per subject and evaluated design
/// (`subject,design_id,score,failed_frames`), then the worst-case-best design
/// ([`crate::subject::robust_design`]) as `robust,<id>,<worst score>,<subject where it is worst>`.
pub fn write_subjects_csv(scores: &[crate::subject::SubjectScores], w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(w, "subject,design_id,score,failed_frames")?;
    for (name, rows) in scores {
        for (id, s, failed) in rows {
            writeln!(w, "{name},{id},{s:?},{failed}")?;
        }
    }
    if let Some((id, s, worst)) = crate::subject::robust_design(scores) {
        writeln!(w, "robust,{id},{s:?},{worst}")?;
    }
    Ok(())
}
