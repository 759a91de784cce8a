//! `sinew imu-placer SETUP.xml` and `sinew imu-ik SETUP.xml`: OpenSense's IMU Placer and IMU
//! inverse kinematics from OpenSim 4.6 setup files (`<IMUPlacer>`, `<IMUInverseKinematicsTool>`),
//! also run by `sinew run-tool`.

use anyhow::{bail, Result};
use sinew_analyses::imu::setup::{ImuIkSetup, ImuPlacerSetup};
use sinew_analyses::imu::{ik, placer};
use sinew_analyses::setup::ToolSetup;
use std::path::{Path, PathBuf};

/// Arguments of `imu-placer`.
#[derive(clap::Args)]
#[command(after_help = "Calibrates <body>_imu frames on the model's bodies from the first row of \
orientation_file_for_calibration, at the model's default pose, as OpenSim 4.6's IMUPlacer does \
(sensor_to_opensim_rotations, heading correction from base_imu_label and base_heading_axis), and writes \
the model with those frames. Paths in the setup are relative to its folder.")]
pub struct PlacerArgs {
    /// The `<IMUPlacer>` setup file.
    pub setup: PathBuf,
    /// The model to calibrate (overrides the setup's model_file).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// The calibrated model to write (default: the setup's output_model_file, else
    /// `<model>_calibrated.osim` in the setup's folder).
    #[arg(long)]
    pub output_model: Option<PathBuf>,
}

/// Arguments of `imu-ik`.
#[derive(clap::Args)]
#[command(after_help = "Tracks the orientations_file with the model's <body>_imu frames (run imu-placer \
first), as OpenSim 4.6's IMUInverseKinematicsTool does: orientation_weights, time_range, \
sensor_to_opensim_rotations; translational coordinates locked and a fixed accuracy of 1e-4 (4.6 ignores \
the setup's accuracy). Writes the motion and, with report_errors, <output_motion_file>_orientationErrors.sto.")]
pub struct IkArgs {
    /// The `<IMUInverseKinematicsTool>` setup file.
    pub setup: PathBuf,
    /// The calibrated model (overrides the setup's model_file).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Write the results here instead of the setup's results_directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Solver accuracy (default: OpenSim 4.6's fixed 1e-4).
    #[arg(long)]
    pub accuracy: Option<f64>,
}

/// Runs `imu-placer`.
pub fn run_placer(a: PlacerArgs) -> Result<()> {
    let ToolSetup::ImuPlacer(s) = ToolSetup::read(&a.setup)? else { bail!("{}: not an <IMUPlacer> setup", a.setup.display()) };
    placer_setup(&s, a.model.as_deref(), a.output_model.as_deref())
}

/// Runs `imu-ik`.
pub fn run_ik(a: IkArgs) -> Result<()> {
    let ToolSetup::ImuInverseKinematics(s) = ToolSetup::read(&a.setup)? else { bail!("{}: not an <IMUInverseKinematicsTool> setup", a.setup.display()) };
    ik_setup(&s, a.model.as_deref(), a.out.as_deref(), a.accuracy)
}

/// Runs a parsed `<IMUPlacer>` setup and reports what it did.
pub fn placer_setup(s: &ImuPlacerSetup, model: Option<&Path>, output_model: Option<&Path>) -> Result<()> {
    for n in &s.notes {
        eprintln!("note: {n}");
    }
    let r = placer::run_setup(s, model, output_model)?;
    for w in &r.calibration.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(h) = r.calibration.heading_rad {
        println!("heading correction: {:.6} deg about ground Y", h.to_degrees());
    }
    for f in &r.calibration.frames {
        println!("{}: {} frame on its body", f.name, if f.existed { "updated" } else { "added" });
    }
    println!("wrote {}", r.output_model_file.display());
    Ok(())
}

/// Runs a parsed `<IMUInverseKinematicsTool>` setup and reports what it did.
pub fn ik_setup(s: &ImuIkSetup, model: Option<&Path>, out: Option<&Path>, accuracy: Option<f64>) -> Result<()> {
    for n in &s.notes {
        eprintln!("note: {n}");
    }
    let mut options = ik::ImuIkOptions::default();
    if let Some(acc) = accuracy {
        if !(acc > 0.0 && acc.is_finite()) {
            bail!("--accuracy {acc} must be a positive number");
        }
        options.accuracy = acc;
    }
    let r = ik::run_setup(s, model, out, &options)?;
    for w in &r.result.warnings {
        eprintln!("warning: {w}");
    }
    println!("IMU IK: {} frames, {} sensors ({})", r.result.time_s.len(), r.result.sensor_names.len(), r.result.sensor_names.join(", "));
    // Per-sensor orientation error over the frames where it was measured.
    for (k, name) in r.result.sensor_names.iter().enumerate() {
        let e: Vec<f64> = r.result.errors_rad.iter().map(|row| row[k]).filter(|v| v.is_finite()).collect();
        if e.is_empty() {
            continue;
        }
        let rms = (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt();
        let max = e.iter().fold(0.0f64, |m, v| m.max(*v));
        println!("  {name}: orientation error RMS {:.2} deg, max {:.2} deg over {} frames", rms.to_degrees(), max.to_degrees(), e.len());
    }
    for p in &r.written {
        println!("wrote {}", p.display());
    }
    Ok(())
}
