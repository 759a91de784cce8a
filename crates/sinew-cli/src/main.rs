//! `sinew`: biomechanics-aware design of exosuits and exoskeletons, on OpenSim models.
//!
//! A thin command-line layer over the sinew library crates: argument parsing,
//! progress output and file writing only.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Command-line interface.
#[derive(Parser)]
#[command(name = "sinew", version, about = "Biomechanics-aware exosuit and exoskeleton design on OpenSim models")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a model's bodies, joints, coordinates, constraints, muscles, wrap objects and devices.
    Inspect(cmd::inspect::Args),
    /// Muscle path lengths and moment arms over a motion (OpenSim MuscleAnalysis files).
    MuscleAnalysis(cmd::muscle_analysis::Args),
    /// Net joint moments and forces of a motion (OpenSim InverseDynamicsTool; constraints ignored, muscles excluded).
    InverseDynamics(cmd::inverse_dynamics::Args),
    /// Joint angles from marker trajectories (OpenSim InverseKinematicsTool: .mot, marker errors, marker locations).
    InverseKinematics(cmd::inverse_kinematics::Args),
    /// Muscle activations and forces at least effort per frame (OpenSim StaticOptimization).
    StaticOptimization(cmd::static_optimization::Args),
    /// Loads each joint transmits, from the accelerations the applied forces produce (OpenSim JointReaction).
    JointReaction(cmd::joint_reaction::Args),
    /// Forward simulation as OpenSim's ForwardTool (muscle states, contact, controls; writes <name>_states.sto).
    Forward(cmd::forward::Args),
    /// Metabolic probes of the model (Umberger2010) on each state row, as OpenSim's ProbeReporter writes them.
    Metabolics(cmd::metabolics::Args),
    /// Hybrid inverse/forward dynamics (seed 003): prescribed coordinates recruited from muscles, free ones and exoskeleton straps integrated.
    Hybrid(cmd::hybrid::Args),
    /// Run an OpenSim InverseDynamicsTool or AnalyzeTool setup file (StaticOptimization, JointReaction, MuscleAnalysis).
    RunTool(cmd::run_tool::Args),
    /// Scale a generic model to a subject and place its markers (OpenSim ScaleTool setup).
    Scale(cmd::scale::Args),
    /// OpenSense IMU Placer: calibrate <body>_imu frames on a model from an orientation file (OpenSim IMUPlacer setup).
    ImuPlacer(cmd::imu::PlacerArgs),
    /// OpenSense IMU inverse kinematics: joint angles from IMU orientations (OpenSim IMUInverseKinematicsTool setup).
    ImuIk(cmd::imu::IkArgs),
    /// Time model load, MuscleAnalysis, inverse dynamics and static optimization per frame (JSON on stdout).
    Bench(cmd::bench::Args),
    /// Evaluate a device design study (devices, objective, grid/GA/CMA-ES search) from a TOML file.
    Study(cmd::study::Args),
    /// Plots and a self-contained HTML report (report.html) of a study's output folder.
    Report(cmd::report::Args),
    /// EMG envelopes (band-pass, rectify, low-pass, delay, MVC/peak normalization) and their comparison with simulated activations.
    Emg(cmd::emg::Args),
    /// A standalone 3-D view (view.html): the model over a motion, or a study output's best design and no device.
    View(cmd::view::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Inspect(a) => cmd::inspect::run(a),
        Command::MuscleAnalysis(a) => cmd::muscle_analysis::run(a),
        Command::InverseDynamics(a) => cmd::inverse_dynamics::run(a),
        Command::InverseKinematics(a) => cmd::inverse_kinematics::run(a),
        Command::StaticOptimization(a) => cmd::static_optimization::run(a),
        Command::Study(a) => cmd::study::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::JointReaction(a) => cmd::joint_reaction::run(a),
        Command::RunTool(a) => cmd::run_tool::run(a),
        Command::Forward(a) => cmd::forward::run(a),
        Command::Metabolics(a) => cmd::metabolics::run(a),
        Command::Hybrid(a) => cmd::hybrid::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Scale(a) => cmd::scale::run(a),
        Command::ImuPlacer(a) => cmd::imu::run_placer(a),
        Command::ImuIk(a) => cmd::imu::run_ik(a),
        Command::Emg(a) => cmd::emg::run(a),
        Command::View(a) => cmd::view::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", error_text(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes, each cause once: a cause whose text the message already contains
/// (a library error that prints its OS error) is not repeated.
fn error_text(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let t = cause.to_string();
        if !msg.contains(&t) {
            if !msg.is_empty() {
                msg.push_str(": ");
            }
            msg.push_str(&t);
        }
    }
    msg
}
