//! A motion's EMG: `[[motion]] emg = "trial.anc|.csv|.sto|.c3d"` with `emg_map = "map.csv"`
//! (`channel,muscle[;muscle...]` lines, as `sinew emg --map` reads) and an optional
//! `emg_recipe` (`seed001`, the default, or `rajagopal`; see `sinew_analyses::emg::EmgRecipe`).
//!
//! The study reads the map's channels from the file and turns them into envelopes normalized to
//! each channel's peak (`sinew_analyses::emg::process`) when it is loaded; an unknown channel,
//! a muscle the model does not have, or a motion frame outside the EMG's times is a problem of
//! the study file. The output writer resamples the envelopes to the motion's frames and writes
//! `emg_<motion>.csv` ([`write_emg_csv`]): a header `time,emg:<channel>:<muscle>,...` (one
//! column per channel and mapped muscle, in map order) and one row per frame; the report plots
//! each column against the muscle's activation with the best design and with no device.

use sinew_analyses::emg::compare::MuscleMap;
use sinew_analyses::emg::{process, read_signals, EmgError, EmgRecipe, Envelopes, Normalization};
use std::path::Path;
use std::sync::Arc;

/// A motion's EMG envelopes and the muscles each channel stands for.
#[derive(Clone, Debug)]
pub struct MotionEmg {
    /// The envelopes at the EMG samples (normalized to each channel's peak), in map order.
    pub envelopes: Envelopes,
    /// The channel → muscles map.
    pub map: MuscleMap,
}

impl MotionEmg {
    /// Reads the map `map_path` and the map's channels of `emg_path`, checks the muscles against
    /// `muscles` (the model's, read from `model_path`) and processes the envelopes with `recipe`.
    /// Errors name the file and the channel, line or muscle.
    pub fn load(emg_path: &Path, map_path: &Path, recipe: &EmgRecipe, muscles: &[String], model_path: &Path) -> Result<MotionEmg, EmgError> {
        let map = MuscleMap::read(map_path)?;
        map.check_muscles(muscles, model_path)?;
        let signals = read_signals(emg_path)?.select(&map.channels())?;
        let envelopes = process(&signals, recipe, &Normalization::Peak)?;
        Ok(MotionEmg { envelopes, map })
    }

    /// Checks that every time of `times` (the motion's frames, named `times_from`) lies within
    /// the envelopes' times.
    pub fn check_times(&self, times: &[f64], times_from: &Path) -> Result<(), EmgError> {
        self.envelopes.resample(times, times_from).map(|_| ())
    }
}

/// Reads the EMG of motion `ms` (whose frames `sm` holds) for the study checker: a problem at
/// the `emg`/`emg_map`/`emg_recipe` key if anything is wrong; `None` if the motion has no EMG.
pub(crate) fn read_motion_emg(
    cx: &mut crate::check::Checker,
    model: &sinew_model::Model,
    model_path: &Path,
    dir: &Path,
    ms: &crate::spec::MotionSpec,
    sm: &crate::study::StudyMotion,
) -> Option<Arc<MotionEmg>> {
    let (emg, map) = match (&ms.emg, &ms.emg_map) {
        (None, None) => {
            if let Some(r) = &ms.emg_recipe {
                cx.at(r, format!("motion '{}': emg_recipe needs emg = \"trial.anc\" and emg_map = \"map.csv\"", ms.name));
            }
            return None;
        }
        (Some(e), Some(m)) => (e, m),
        (Some(e), None) => {
            cx.at(e, format!("motion '{}': emg needs emg_map = \"map.csv\" (channel,muscle lines)", ms.name));
            return None;
        }
        (None, Some(m)) => {
            cx.at(m, format!("motion '{}': emg_map needs emg = \"trial.anc\"", ms.name));
            return None;
        }
    };
    let recipe = match &ms.emg_recipe {
        None => EmgRecipe::seed001(),
        Some(r) => match EmgRecipe::named(r.get_ref()) {
            Some(x) => x,
            None => {
                cx.at(r, format!("motion '{}': unknown emg_recipe `{}` (known: {})", ms.name, r.get_ref(), EmgRecipe::NAMES.join(", ")));
                return None;
            }
        },
    };
    let muscles: Vec<String> = model.forces.iter().filter(|f| matches!(f.kind, sinew_model::model::ForceKind::Muscle { .. })).map(|f| f.name.clone()).collect();
    let loaded = MotionEmg::load(&dir.join(emg.get_ref()), &dir.join(map.get_ref()), &recipe, &muscles, model_path);
    let m = match loaded {
        Ok(m) => m,
        Err(e) => {
            cx.at(emg, format!("motion '{}': emg: {e}", ms.name));
            return None;
        }
    };
    let times: Vec<f64> = match sm.time_range {
        Some((a, b)) => sm.states.time.iter().copied().filter(|t| *t >= a - 1e-12 && *t <= b + 1e-12).collect(),
        None => sm.states.time.clone(),
    };
    if let Err(e) = m.check_times(&times, Path::new(&format!("motion '{}'", ms.name))) {
        cx.at(emg, format!("motion '{}': emg: {e}", ms.name));
        return None;
    }
    Some(Arc::new(m))
}

/// Writes `emg_<motion>.csv`: the envelopes resampled to `times` (the motion's frames, s), one
/// column `emg:<channel>:<muscle>` per channel and mapped muscle.
pub fn write_emg_csv(emg: &MotionEmg, times: &[f64], times_from: &Path, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let r = emg.envelopes.resample(times, times_from).map_err(std::io::Error::other)?;
    let mut cols: Vec<(String, &Vec<f64>)> = Vec::new();
    for e in &emg.map.entries {
        let Some(j) = r.labels.iter().position(|l| *l == e.channel) else { continue };
        for m in &e.muscles {
            cols.push((format!("emg:{}:{m}", e.channel), &r.columns[j]));
        }
    }
    write!(w, "time")?;
    for (n, _) in &cols {
        write!(w, ",{n}")?;
    }
    writeln!(w)?;
    for (i, t) in times.iter().enumerate() {
        write!(w, "{t}")?;
        for (_, c) in &cols {
            write!(w, ",{}", c[i])?;
        }
        writeln!(w)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn signals() -> String {
        let mut s = String::from("time,BIC,TRI\n");
        for i in 0..400 {
            let t = i as f64 / 1000.0;
            s.push_str(&format!("{t},{},{}\n", (t * 900.0).sin() * (1.0 + t), (t * 700.0).cos()));
        }
        s
    }

    #[test]
    fn envelopes_per_muscle_and_unknown_channel() {
        let d = std::env::temp_dir().join(format!("sinew_design_emg_{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let emg = write(&d, "e.csv", &signals());
        let map = write(&d, "map.csv", "channel,muscles\nBIC,BIClong;BICshort\n");
        let muscles = vec!["BIClong".to_string(), "BICshort".to_string()];
        let m = MotionEmg::load(&emg, &map, &EmgRecipe::seed001(), &muscles, Path::new("m.osim")).unwrap();
        let mut out = Vec::new();
        write_emg_csv(&m, &[0.1, 0.2, 0.3], Path::new("motion"), &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with("time,emg:BIC:BIClong,emg:BIC:BICshort\n0.1,"), "{text}");
        assert_eq!(text.lines().count(), 4);
        assert!(m.check_times(&[0.1, 5.0], Path::new("motion")).is_err());
        // A map naming a channel the EMG file does not have.
        let bad = write(&d, "bad.csv", "channel,muscles\nBIC,BIClong\nXYZ,BICshort\n");
        match MotionEmg::load(&emg, &bad, &EmgRecipe::seed001(), &muscles, Path::new("m.osim")) {
            Err(e @ EmgError::MissingChannel { .. }) => {
                let s = e.to_string();
                assert!(s.contains("e.csv") && s.contains("XYZ"), "{s}");
            }
            other => panic!("expected a missing-channel error, got {other:?}"),
        }
        // A map naming a muscle the model does not have.
        let bad = write(&d, "bad2.csv", "channel,muscles\nBIC,nope\n");
        let e = MotionEmg::load(&emg, &bad, &EmgRecipe::seed001(), &muscles, Path::new("m.osim")).unwrap_err().to_string();
        assert!(e.contains("bad2.csv:2") && e.contains("nope"), "{e}");
        std::fs::remove_dir_all(&d).ok();
    }
}
