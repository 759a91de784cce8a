//! `sinew muscle-analysis --model M --motion F --out DIR`.

use anyhow::{Context, Result};
use sinew_analyses::motion::MissingCoordinate;
use sinew_analyses::muscle_analysis::{all_coordinates, run_muscle_analysis, MomentArmMethod, MuscleAnalysisOptions};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::table::Table;
use std::path::PathBuf;

/// Arguments.
#[derive(clap::Args)]
pub struct Args {
    /// Model and motion (coordinates `.mot` or states `.sto`; speeds are taken from `/speed`
    /// columns when present, else from a natural quintic spline of the values, as OpenSim).
    #[command(flatten)]
    pub io: super::common::ModelMotion,
    /// Output folder (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// Decimals written (OpenSim's default is 8).
    #[arg(long, default_value_t = 8)]
    pub precision: usize,
    /// Moment arms as minus the length derivative instead of OpenSim's generalized-force method.
    #[arg(long)]
    pub length_derivative: bool,
}

/// Runs the analysis and writes the files.
pub fn run(a: Args) -> Result<()> {
    let (model, motion) = a.io.load()?;
    let states = motion.states(&model, MissingCoordinate::Zero, &a.io.motion)?;
    let tree = Tree::new(&model);
    let paths = PathSet::new(&model, &tree);
    // Every coordinate, locked ones included, as OpenSim's MuscleAnalysis with `all`.
    let coords = all_coordinates(&model);
    let method = if a.length_derivative { MomentArmMethod::LengthDerivative } else { MomentArmMethod::GeneralizedForce };
    let t0 = std::time::Instant::now();
    let ma = run_muscle_analysis(&model, &tree, &paths, &states, &MuscleAnalysisOptions { coords: coords.clone(), method, muscles_only: true });
    let dt = t0.elapsed().as_secs_f64();
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let write = |quantity: &str, rows: &[Vec<f64>]| -> Result<PathBuf> {
        let path = a.out.join(format!("{}_MuscleAnalysis_{quantity}.sto", model.name));
        let ncol = ma.names.len();
        let table = Table {
            name: quantity.to_string(),
            header: Vec::new(),
            in_degrees: false,
            labels: ma.names.clone(),
            time: ma.time.clone(),
            columns: (0..ncol).map(|j| rows.iter().map(|r| r[j]).collect()).collect(),
        };
        // Moment arms may be NaN where the constraints leave a coordinate no motion (as OpenSim).
        table.write_storage_allowing_nan(&path, a.precision)?;
        Ok(path)
    };
    let p = write("Length", &ma.length_m)?;
    println!("wrote {}", p.display());
    for (ci, &c) in coords.iter().enumerate() {
        let p = write(&format!("MomentArm_{}", model.coordinates[c].name), &ma.moment_arm_m[ci])?;
        println!("wrote {}", p.display());
    }
    println!(
        "{} frames x {} muscles x {} coordinates in {:.1} ms ({:.1} us/frame)",
        ma.time.len(),
        ma.names.len(),
        coords.len(),
        dt * 1e3,
        dt * 1e6 / ma.time.len().max(1) as f64
    );
    Ok(())
}
