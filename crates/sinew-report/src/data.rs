//! Reading a study's output folder: `results.csv`, `best.toml`, `study.toml` and
//! `series_<motion>.json`, as written by `sinew study`.

use crate::{io_err, ReportError, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The per-motion columns of one `results.csv` row.
#[derive(Clone, Debug, Default)]
pub struct MotionColumns {
    /// The objective's value with the design (`<motion>_<objective>`).
    pub value: f64,
    /// The objective's value without a device (`<motion>_<objective>_baseline`).
    pub baseline: f64,
    /// The normalized score on this motion (`<motion>_score`, 1 = no device).
    pub score: f64,
    /// Effort with the design over effort without (`<motion>_effort_ratio`).
    pub effort_ratio: f64,
    /// Frames static optimization did not solve (`<motion>_failed_frames`).
    pub failed_frames: f64,
}

/// One evaluated design (a row of `results.csv`).
#[derive(Clone, Debug, Default)]
pub struct Design {
    /// Design id (grid index, or evaluation order for GA/CMA-ES).
    pub id: usize,
    /// Variable values, in the order of [`Results::variables`].
    pub x: Vec<f64>,
    /// Overall normalized score (1 = no device, lower is better).
    pub score: f64,
    /// Per-motion columns, in the order of [`Results::motions`].
    pub motions: Vec<MotionColumns>,
}

impl Design {
    /// Failed frames summed over the motions.
    pub fn failed_frames(&self) -> f64 {
        self.motions.iter().map(|m| m.failed_frames).sum()
    }
}

/// `results.csv`.
#[derive(Clone, Debug, Default)]
pub struct Results {
    /// Design variable names.
    pub variables: Vec<String>,
    /// Motion names.
    pub motions: Vec<String>,
    /// The objective kind (the part after `<motion>_` of the objective column).
    pub objective: String,
    /// Rows, sorted by design id.
    pub designs: Vec<Design>,
}

impl Results {
    /// Parses the text of `results.csv`.
    pub fn parse(text: &str) -> Result<Results> {
        // The file line of a record: its position counts from the end of the previous record,
        // blank lines included, so they are skipped here.
        let line_at = |p: &csv::Position| {
            let bytes = text.as_bytes();
            let start = (p.byte() as usize).min(bytes.len());
            let start = start + bytes[start..].iter().take_while(|b| matches!(b, b'\n' | b'\r')).count();
            bytes[..start].iter().filter(|b| **b == b'\n').count() + 1
        };
        let invalid = |e: csv::Error| {
            let line = e.position().map(|p| format!(" line {}", line_at(p))).unwrap_or_default();
            ReportError::Invalid(format!("results.csv{line}: {e}"))
        };
        let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text.as_bytes());
        // Lines with nothing but blanks are skipped (the csv reader skips empty ones).
        let mut records = reader.records().filter(|r| !matches!(r, Ok(rec) if rec.len() == 1 && rec[0].trim().is_empty()));
        let first = records.next().ok_or_else(|| ReportError::Invalid("results.csv is empty".into()))?.map_err(invalid)?;
        let header: Vec<String> = first.iter().map(str::to_string).collect();
        if header.first().map(String::as_str) != Some("design") {
            return Err(ReportError::Invalid("results.csv: the first column must be `design`".to_string()));
        }
        let si = header.iter().position(|h| h == "score").ok_or_else(|| ReportError::Invalid("results.csv: no `score` column".into()))?;
        let variables = header[1..si].to_vec();
        let rest = &header[si + 1..];
        if !rest.len().is_multiple_of(5) {
            return Err(ReportError::Invalid(format!("results.csv: expected 5 columns per motion after `score`, found {}", rest.len())));
        }
        let mut motions = Vec::new();
        let mut objective = String::new();
        for g in rest.chunks(5) {
            let m = g[2].strip_suffix("_score").ok_or_else(|| ReportError::Invalid(format!("results.csv: column `{}` should be `<motion>_score`", g[2])))?;
            let o = g[0].strip_prefix(&format!("{m}_")).unwrap_or(&g[0]);
            objective = o.to_string();
            motions.push(m.to_string());
        }
        let mut designs = Vec::new();
        for rec in records {
            let rec = rec.map_err(invalid)?;
            let line = rec.position().map_or(0, line_at);
            let f: Vec<&str> = rec.iter().collect();
            if f.len() != header.len() {
                return Err(ReportError::Invalid(format!("results.csv line {line}: {} fields, the header has {}", f.len(), header.len())));
            }
            let num = |s: &str| -> f64 { parse_f64(s) };
            let id: usize =
                f[0].trim().parse().map_err(|_| ReportError::Invalid(format!("results.csv line {line}: design id `{}` is not a whole number", f[0])))?;
            let x = f[1..si].iter().map(|s| num(s)).collect();
            let score = num(f[si]);
            let motions = f[si + 1..]
                .chunks(5)
                .map(|g| MotionColumns { value: num(g[0]), baseline: num(g[1]), score: num(g[2]), effort_ratio: num(g[3]), failed_frames: num(g[4]) })
                .collect();
            designs.push(Design { id, x, score, motions });
        }
        designs.sort_by_key(|d| d.id);
        Ok(Results { variables, motions, objective, designs })
    }

    /// Designs with a finite score, best first (ties: lower id first).
    pub fn ranked(&self) -> Vec<&Design> {
        let mut v: Vec<&Design> = self.designs.iter().filter(|d| d.score.is_finite()).collect();
        v.sort_by(|a, b| a.score.partial_cmp(&b.score).unwrap().then(a.id.cmp(&b.id)));
        v
    }
}

fn parse_f64(s: &str) -> f64 {
    let t = s.trim();
    match t.to_ascii_lowercase().as_str() {
        "" => f64::NAN,
        "nan" => f64::NAN,
        "inf" | "+inf" | "infinity" => f64::INFINITY,
        "-inf" | "-infinity" => f64::NEG_INFINITY,
        _ => t.parse().unwrap_or(f64::NAN),
    }
}

/// A value that may be serialized as `null` (NaN and infinities are written as `null` in JSON).
fn nan_or<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

#[derive(Deserialize)]
struct F(#[serde(deserialize_with = "nan_or")] f64);

fn v1<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Vec<f64>, D::Error> {
    Ok(Vec::<F>::deserialize(d)?.into_iter().map(|f| f.0).collect())
}
fn v2<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Vec<Vec<f64>>, D::Error> {
    Ok(Vec::<Vec<F>>::deserialize(d)?.into_iter().map(|r| r.into_iter().map(|f| f.0).collect()).collect())
}
fn v3<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Vec<Vec<Vec<f64>>>, D::Error> {
    Ok(Vec::<Vec<Vec<F>>>::deserialize(d)?.into_iter().map(|r| r.into_iter().map(|c| c.into_iter().map(|f| f.0).collect()).collect()).collect())
}

/// Per frame, device, slot and component.
type Nested4 = Vec<Vec<Vec<Vec<f64>>>>;

fn v4<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Nested4, D::Error> {
    Ok(Vec::<Vec<Vec<Vec<F>>>>::deserialize(d)?
        .into_iter()
        .map(|r| r.into_iter().map(|c| c.into_iter().map(|v| v.into_iter().map(|f| f.0).collect()).collect()).collect())
        .collect())
}

/// The per-frame series of one design on one motion.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct Series {
    /// Time, s.
    #[serde(deserialize_with = "v1")]
    pub time: Vec<f64>,
    /// Controls per frame (actuators, then SO-controlled devices).
    #[serde(deserialize_with = "v2")]
    pub controls: Vec<Vec<f64>>,
    /// Names of the controls.
    pub control_names: Vec<String>,
    /// Per frame and device: force, length, speed, power.
    #[serde(deserialize_with = "v3")]
    pub device: Vec<Vec<Vec<f64>>>,
    /// Device names.
    pub device_names: Vec<String>,
    /// Joint reaction force per frame (x, y, z), N; empty when the objective needs none.
    #[serde(deserialize_with = "v2")]
    pub reaction: Vec<Vec<f64>>,
    /// Per device, its interface slots (path points, wrap surfaces); empty for other devices.
    pub interface_names: Vec<Vec<String>>,
    /// Per frame, device and slot: force (ground x, y, z), N.
    #[serde(deserialize_with = "v4")]
    pub interfaces: Vec<Vec<Vec<Vec<f64>>>>,
    /// Per device and slot: contact area (m^2), where the study gives one.
    pub interface_areas_m2: Vec<Vec<Option<f64>>>,
    /// Total muscle metabolic rate per frame (the study's Umberger2010 probe on the SO
    /// activations), W; empty in outputs written before it was recorded.
    #[serde(deserialize_with = "v1")]
    pub metabolic_total_w: Vec<f64>,
    /// Per frame, device and slot: normal force of contact-cuff nodes, N (empty elsewhere); a
    /// slot with one has pressure = normal force / area.
    #[serde(deserialize_with = "v3")]
    pub interface_normals_n: Vec<Vec<Vec<f64>>>,
}

impl Series {
    /// The time course of control `name`, if present.
    pub fn control(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.control_names.iter().position(|n| n == name)?;
        Some(self.controls.iter().map(|r| r.get(j).copied().unwrap_or(f64::NAN)).collect())
    }

    /// Per device and interface slot: (device name, slot name, peak |F| in N, time of the peak in s,
    /// mean |F| in N over the frames, peak pressure in kPa if the slot has a contact area: peak
    /// normal force / area for contact-cuff nodes, peak |F| / area otherwise).
    pub fn interface_peaks(&self) -> Vec<(String, String, f64, f64, f64, Option<f64>)> {
        let mut out = Vec::new();
        for (di, names) in self.interface_names.iter().enumerate() {
            for (k, n) in names.iter().enumerate() {
                let mags: Vec<f64> = self
                    .interfaces
                    .iter()
                    .map(|fr| fr.get(di).and_then(|d| d.get(k)).map_or(f64::NAN, |f| f.iter().map(|c| c * c).sum::<f64>().sqrt()))
                    .collect();
                let (mut peak, mut at) = (0.0f64, f64::NAN);
                for (fi, m) in mags.iter().enumerate() {
                    if *m > peak || at.is_nan() {
                        peak = peak.max(*m);
                        at = self.time.get(fi).copied().unwrap_or(f64::NAN);
                    }
                }
                let mean = if mags.is_empty() { f64::NAN } else { mags.iter().sum::<f64>() / mags.len() as f64 };
                let area = self.interface_areas_m2.get(di).and_then(|a| a.get(k)).copied().flatten();
                let normals: Vec<f64> = self.interface_normals_n.iter().filter_map(|fr| fr.get(di).and_then(|d| d.get(k)).copied()).collect();
                let pressing = if normals.is_empty() { peak } else { normals.iter().copied().fold(0.0f64, f64::max) };
                out.push((self.device_names.get(di).cloned().unwrap_or_default(), n.clone(), peak, at, mean, area.map(|a| pressing / a * 1e-3)));
            }
        }
        out
    }

    /// Component `k` (0 force, 1 length, 2 speed, 3 power) of device `name`, if present.
    pub fn device(&self, name: &str, k: usize) -> Option<Vec<f64>> {
        let j = self.device_names.iter().position(|n| n == name)?;
        Some(self.device.iter().map(|r| r.get(j).and_then(|d| d.get(k)).copied().unwrap_or(f64::NAN)).collect())
    }
}

/// `series_<motion>.json`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct MotionSeries {
    /// Motion name.
    pub motion: String,
    /// The design's variable values.
    #[serde(deserialize_with = "v1")]
    pub design: Vec<f64>,
    /// Variable names.
    pub variables: Vec<String>,
    /// The no-device run.
    pub baseline: Series,
    /// The best design's run.
    pub best: Series,
    /// Metrics of the no-device run.
    pub baseline_metrics: BTreeMap<String, Option<f64>>,
    /// Metrics of the best design's run.
    pub best_metrics: BTreeMap<String, Option<f64>>,
}

/// A device of the study file (name and kind), for units.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    /// Name.
    pub name: String,
    /// Kind (`cable`, `exotendon`, `joint_assist`, `body_force`, ...).
    pub kind: String,
}

/// A design variable of the study file.
#[derive(Clone, Debug)]
pub struct VariableInfo {
    /// Name.
    pub name: String,
    /// Range, if given.
    pub range: Option<[f64; 2]>,
    /// Grid steps, if given.
    pub steps: Option<usize>,
    /// Unit guessed from the study-file key the variable is used in (`location_m` -> m).
    pub unit: Option<String>,
}

/// What the report needs from `study.toml`.
#[derive(Clone, Debug, Default)]
pub struct StudyInfo {
    /// The file's text.
    pub text: String,
    /// `[study] name`.
    pub name: Option<String>,
    /// `[study] model`.
    pub model: Option<String>,
    /// `[search] kind` (default grid).
    pub search: String,
    /// `[objective] kind`.
    pub objective: Option<String>,
    /// `[objective] joint`.
    pub joint: Option<String>,
    /// `[objective] frame`.
    pub frame: Option<String>,
    /// `[objective] ratio` (default true: scores are ratios to the no-device baseline).
    pub ratio: bool,
    /// `[objective] terms` of a weighted objective: (metric, weight).
    pub terms: Vec<(String, f64)>,
    /// Variables.
    pub variables: Vec<VariableInfo>,
    /// Devices.
    pub devices: Vec<DeviceInfo>,
    /// Motion names.
    pub motions: Vec<String>,
}

impl StudyInfo {
    /// Reads what it can from the study file's text (unknown keys are ignored).
    pub fn parse(text: &str) -> StudyInfo {
        let doc: toml::Table = text.parse().unwrap_or_default();
        let s = |t: Option<&toml::Value>, k: &str| t.and_then(|t| t.get(k)).and_then(|v| v.as_str()).map(str::to_string);
        let num = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
        let study = doc.get("study");
        let search = doc.get("search");
        let objective = doc.get("objective");
        let arr = |k: &str| doc.get(k).and_then(|v| v.as_array()).cloned().unwrap_or_default();
        let variables = arr("variable")
            .iter()
            .filter_map(|v| {
                let name = v.get("name")?.as_str()?.to_string();
                let range = v.get("range").and_then(|r| r.as_array()).and_then(|r| if r.len() == 2 { Some([num(&r[0])?, num(&r[1])?]) } else { None });
                let steps = v.get("steps").and_then(|s| s.as_integer()).map(|s| s as usize);
                let unit = unit_of(text, &name);
                Some(VariableInfo { name, range, steps, unit })
            })
            .collect();
        let devices = arr("device")
            .iter()
            .filter_map(|d| {
                Some(DeviceInfo { name: d.get("name")?.as_str()?.to_string(), kind: d.get("kind").and_then(|k| k.as_str()).unwrap_or("").to_string() })
            })
            .collect();
        let terms = objective
            .and_then(|o| o.get("terms"))
            .and_then(|t| t.as_array())
            .map(|t| t.iter().filter_map(|p| p.as_array().filter(|p| p.len() == 2).and_then(|p| Some((p[0].as_str()?.to_string(), num(&p[1])?)))).collect())
            .unwrap_or_default();
        let ratio = objective.and_then(|o| o.get("ratio")).and_then(|r| r.as_bool()).unwrap_or(true);
        let motions = arr("motion").iter().filter_map(|m| m.get("name")?.as_str().map(str::to_string)).collect();
        StudyInfo {
            text: text.to_string(),
            name: s(study, "name"),
            model: s(study, "model"),
            search: s(search, "kind").unwrap_or_else(|| "grid".into()),
            objective: s(objective, "kind"),
            joint: s(objective, "joint"),
            frame: s(objective, "frame"),
            ratio,
            terms,
            variables,
            devices,
            motions,
        }
    }

    /// The variable named `name`.
    pub fn variable(&self, name: &str) -> Option<&VariableInfo> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The kind of device `name` (empty if unknown).
    pub fn device_kind(&self, name: &str) -> &str {
        self.devices.iter().find(|d| d.name == name).map(|d| d.kind.as_str()).unwrap_or("")
    }

    /// True for searches whose rows are in evaluation order (GA, CMA-ES).
    pub fn is_iterative(&self) -> bool {
        matches!(self.search.as_str(), "ga" | "cmaes")
    }
}

/// The unit of variable `name`, from the key of the first `"$name"` use (`location_m` -> m,
/// `stiffness_npm` -> N/m, ...).
fn unit_of(text: &str, name: &str) -> Option<String> {
    let needle = format!("\"${name}\"");
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("");
        let Some(pos) = line.find(&needle) else { continue };
        let before = &line[..pos];
        let eq = before.rfind('=')?;
        let key = before[..eq].trim_end();
        let key: String = key.chars().rev().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect::<Vec<_>>().into_iter().rev().collect();
        let suffix = key.rsplit('_').next().unwrap_or("");
        let unit = match suffix {
            "m" => "m",
            "mm" => "mm",
            "npm" => "N/m",
            "n" => "N",
            "nm" => "N m",
            "kg" => "kg",
            "kgm2" => "kg m²",
            "rad" => "rad",
            "deg" => "deg",
            "s" => "s",
            "w" => "W",
            _ => return None,
        };
        return Some(unit.to_string());
    }
    None
}

/// Everything in a study's output folder.
#[derive(Clone, Debug, Default)]
pub struct StudyOutput {
    /// The folder.
    pub dir: PathBuf,
    /// `results.csv`.
    pub results: Results,
    /// `study.toml` (empty if absent).
    pub study: StudyInfo,
    /// The `[best]` table of `best.toml`, if present.
    pub best: Option<toml::Table>,
    /// `series_<motion>.json` files, in the order of the results' motions where possible.
    pub series: Vec<MotionSeries>,
}

impl StudyOutput {
    /// Reads the folder `dir` (only `results.csv` is required).
    pub fn load(dir: &Path) -> Result<StudyOutput> {
        let rpath = dir.join("results.csv");
        let text = std::fs::read_to_string(&rpath).map_err(io_err(&rpath))?;
        let results = Results::parse(&text).map_err(|e| ReportError::Parse { path: rpath.clone(), message: e.to_string() })?;
        let study = std::fs::read_to_string(dir.join("study.toml")).map(|t| StudyInfo::parse(&t)).unwrap_or_default();
        let best = std::fs::read_to_string(dir.join("best.toml"))
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .and_then(|t| t.get("best").and_then(|b| b.as_table()).cloned());
        let mut series = Vec::new();
        let mut names: Vec<String> = results.motions.clone();
        if let Ok(rd) = std::fs::read_dir(dir) {
            let mut extra: Vec<String> = rd
                .filter_map(|e| e.ok())
                .filter_map(|e| e.file_name().to_str().and_then(|n| n.strip_prefix("series_")).and_then(|n| n.strip_suffix(".json")).map(str::to_string))
                .filter(|n| !names.contains(n))
                .collect();
            extra.sort();
            names.extend(extra);
        }
        for m in names {
            let p = dir.join(format!("series_{m}.json"));
            let Ok(t) = std::fs::read_to_string(&p) else { continue };
            let mut s: MotionSeries = serde_json::from_str(&t).map_err(|e| ReportError::Parse { path: p.clone(), message: e.to_string() })?;
            if s.motion.is_empty() {
                s.motion = m;
            }
            series.push(s);
        }
        Ok(StudyOutput { dir: dir.to_path_buf(), results, study, best, series })
    }

    /// The best design: the `[best] design` of best.toml if it is in the results, else the lowest score.
    pub fn best_design(&self) -> Option<&Design> {
        let id = self.best.as_ref().and_then(|b| b.get("design")).and_then(|v| v.as_integer());
        id.and_then(|id| self.results.designs.iter().find(|d| d.id as i64 == id)).or_else(|| self.results.ranked().first().copied())
    }

    /// The score of "no device" (the level the device must beat): 1 for ratio objectives, the
    /// sum of the weights for weighted ones, the mean baseline value for raw (`ratio = false`)
    /// objectives; None when it cannot be told from the files.
    pub fn no_device_score(&self) -> Option<f64> {
        let st = &self.study;
        let weighted = st.objective.as_deref() == Some("weighted") || self.results.objective == "weighted";
        match (st.ratio, weighted) {
            (true, false) => Some(1.0),
            (true, true) => (!st.terms.is_empty()).then(|| st.terms.iter().map(|t| t.1).sum()),
            (false, false) => {
                let d = self.results.designs.first()?;
                let b: Vec<f64> = d.motions.iter().map(|m| m.baseline).collect();
                let v = b.iter().sum::<f64>() / b.len().max(1) as f64;
                v.is_finite().then_some(v)
            }
            (false, true) => {
                if st.terms.is_empty() || self.series.len() != self.results.motions.len() {
                    return None;
                }
                let per: Vec<f64> = self
                    .series
                    .iter()
                    .map(|s| st.terms.iter().map(|(k, w)| w * s.baseline_metrics.get(k).copied().flatten().unwrap_or(f64::NAN)).sum())
                    .collect();
                let v = per.iter().sum::<f64>() / per.len().max(1) as f64;
                v.is_finite().then_some(v)
            }
        }
    }

    /// Axis label of variable `i`: its name and unit.
    pub fn variable_label(&self, i: usize) -> String {
        let name = &self.results.variables[i];
        match self.study.variable(name).and_then(|v| v.unit.as_deref()) {
            Some(u) => format!("{name} ({u})"),
            None => name.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_results_csv() {
        let t = "design,a,b,score,walk_effort,walk_effort_baseline,walk_score,walk_effort_ratio,walk_failed_frames\n1,0.5,2,NaN,1,2,NaN,0.5,3\n0,0.1,-1,0.8,1.6,2,0.8,0.8,0\n";
        let r = Results::parse(t).unwrap();
        assert_eq!(r.variables, ["a", "b"]);
        assert_eq!(r.motions, ["walk"]);
        assert_eq!(r.objective, "effort");
        assert_eq!(r.designs.len(), 2);
        assert_eq!(r.designs[0].id, 0);
        assert!(r.designs[1].score.is_nan());
        assert_eq!(r.designs[1].motions[0].failed_frames, 3.0);
        assert_eq!(r.ranked().len(), 1);
    }

    #[test]
    fn parses_quoted_fields_crlf_and_blank_lines_and_names_the_bad_line() {
        let t = "design,\"a,b\",score,walk_effort,walk_effort_baseline,walk_score,walk_effort_ratio,walk_failed_frames\r\n\r\n0,\"0.5\",0.8,1.6,2,0.8,0.8,0\r\n  \n";
        let r = Results::parse(t).unwrap();
        assert_eq!(r.variables, ["a,b"]);
        assert_eq!(r.designs.len(), 1);
        assert_eq!(r.designs[0].x, [0.5]);
        let bad = "design,a,score,walk_effort,walk_effort_baseline,walk_score,walk_effort_ratio,walk_failed_frames\n0,1,1,1,1,1,1,0\n\n1,2,1\n";
        let e = Results::parse(bad).err().unwrap().to_string();
        assert!(e.contains("line 4: 3 fields, the header has 8"), "{e}");
    }

    #[test]
    fn no_device_level() {
        let csv = "design,a,score,m_effort,m_effort_baseline,m_score,m_effort_ratio,m_failed_frames\n0,1,3,3,4,3,0.75,0\n";
        let mut o = StudyOutput { results: Results::parse(csv).unwrap(), ..Default::default() };
        o.study = StudyInfo::parse("[objective]\nkind = \"effort\"\n");
        assert_eq!(o.no_device_score(), Some(1.0));
        o.study = StudyInfo::parse("[objective]\nkind = \"effort\"\nratio = false\n");
        assert_eq!(o.no_device_score(), Some(4.0));
        o.study = StudyInfo::parse("[objective]\nkind = \"weighted\"\nterms = [[\"effort\", 0.5], [\"joint_reaction_peak\", 2]]\n");
        assert_eq!(o.no_device_score(), Some(2.5));
    }

    #[test]
    fn units_from_keys() {
        let t = "[[device]]\nrest_length_m = \"$rl\"\nstiffness_npm = \"$k\"\npoint = [ { body = \"a\", location_m = [\"$x\", 0.0, 0.0] } ]\nfoo = \"$y\"\n";
        assert_eq!(unit_of(t, "rl").as_deref(), Some("m"));
        assert_eq!(unit_of(t, "k").as_deref(), Some("N/m"));
        assert_eq!(unit_of(t, "x").as_deref(), Some("m"));
        assert_eq!(unit_of(t, "y"), None);
        assert_eq!(unit_of(t, "zz"), None);
    }

    #[test]
    fn series_with_nulls() {
        let t = r#"{"motion":"m","design":[1.0],"variables":["a"],"baseline":{"time":[0,0.1],"controls":[[0.1,null],[0.2,0.3]],"control_names":["m1","m2"],"device":[[],[]],"device_names":[],"reaction":[]},"best":{"time":[0,0.1],"controls":[[0.1],[0.2]],"control_names":["m1"],"device":[[[1,2,3,4]],[[5,6,7,8]]],"device_names":["d"],"reaction":[]},"baseline_metrics":{"effort":1.0},"best_metrics":{"effort":null}}"#;
        let s: MotionSeries = serde_json::from_str(t).unwrap();
        assert!(s.baseline.controls[0][1].is_nan());
        assert_eq!(s.best.device("d", 3).unwrap(), vec![4.0, 8.0]);
        assert_eq!(s.baseline.control("m2").unwrap()[1], 0.3);
        assert_eq!(s.best_metrics["effort"], None);
    }
}
