//! What OpenSim's AnalyzeTool builds from a setup before its analyses run: the model with the
//! setup's `force_set_files` (`replace_force_set`), the external loads, the states (from a
//! `coordinates_file`, filtered and splined, or a `states_file`), and the static-optimization
//! settings of a `StaticOptimization` analysis. `sinew run-tool` and the conformance tests
//! share these, so the tests run exactly what the command runs.

use crate::external_loads::ExternalLoads;
use crate::motion::{map_table_with, MissingCoordinate, MotionError, States};
use crate::preprocess::PreparedMotion;
use crate::setup::{AnalysisSetup, AnalyzeInput, AnalyzeSetup};
use crate::so::SoSettings;
use sinew_model::io::osim::{load_osim_with, update_model_forces, LoadOptions};
use sinew_model::io::table::Table;
use sinew_model::{Error, Model};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Errors of [`analyze_states`] and friends.
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    /// A model, force-set, external-loads or table file is invalid.
    #[error(transparent)]
    Model(#[from] Error),
    /// The motion does not fit the model.
    #[error(transparent)]
    Motion(#[from] MotionError),
}

/// The setup file's folder (`.` for a bare file name): where OpenSim runs the tool.
pub fn setup_dir(file: &Path) -> PathBuf {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The setup's model: `model_file` read with `options`, then `replace_force_set` and
/// `force_set_files` applied (`AbstractTool::updateModelForces`).
pub fn analyze_model(s: &AnalyzeSetup, options: &LoadOptions) -> Result<Model, Error> {
    let mut model = load_osim_with(&s.model_file, options)?;
    update_model_forces(&mut model, s.replace_force_set, &s.force_set_files)?;
    Ok(model)
}

/// The setup's `external_loads_file` for `model` (its data file looked up from the setup's folder,
/// then next to the XML), if any.
pub fn analyze_external_loads(s: &AnalyzeSetup, model: &Model) -> Result<Option<ExternalLoads>, Error> {
    match &s.external_loads_file {
        Some(p) => Ok(Some(ExternalLoads::load(p, model, &setup_dir(&s.file))?)),
        None => Ok(None),
    }
}

/// The analysis states, as AnalyzeTool forms them: a `coordinates_file` is filtered (if a cutoff
/// is given), padded and splined with speeds from the spline (missing coordinates zero); a
/// `states_file` is used as given and must hold a speed for every coordinate it gives.
pub fn analyze_states(model: &Model, s: &AnalyzeSetup) -> Result<States, AnalyzeError> {
    match &s.input {
        AnalyzeInput::Coordinates { path, lowpass_hz } => {
            let table = Table::read(path)?;
            let mapped = map_table_with(model, &table, path, true)?;
            Ok(PreparedMotion::new(model, &mapped, *lowpass_hz, MissingCoordinate::Zero, path)?.states(model))
        }
        AnalyzeInput::States(path) => {
            let table = Table::read(path)?;
            let mapped = map_table_with(model, &table, path, true)?;
            let missing: Vec<&str> =
                (0..model.nq()).filter(|&c| mapped.values[c].is_some() && mapped.speeds[c].is_none()).map(|c| model.coordinates[c].name.as_str()).collect();
            if !missing.is_empty() {
                return Err(MotionError {
                    path: path.clone(),
                    message: format!("states_file has no speed column for {} (OpenSim would use the default speeds); give them, or use coordinates_file to have the speeds computed", missing.join(", ")),
                }
                .into());
            }
            Ok(mapped.states(model, MissingCoordinate::Zero, path)?)
        }
    }
}

/// Static-optimization settings of a `StaticOptimization` analysis of the setup (`None` for
/// other analyses): exponent, physiology, step interval, the tool's time range and loads.
pub fn so_settings(s: &AnalyzeSetup, analysis: &AnalysisSetup, external_loads: Option<Arc<ExternalLoads>>) -> Option<SoSettings> {
    let AnalysisSetup::StaticOptimization { activation_exponent, use_muscle_physiology, step_interval, .. } = analysis else { return None };
    Some(SoSettings {
        exponent: *activation_exponent,
        time_range: Some(s.time_range_s),
        use_muscle_physiology: *use_muscle_physiology,
        step_interval: *step_interval,
        external_loads,
        ..Default::default()
    })
}
