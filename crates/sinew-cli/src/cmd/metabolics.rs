//! `sinew metabolics`: every metabolic probe of a model's `<ProbeSet>` evaluated on each row
//! of a states file, written as OpenSim's ProbeReporter writes `<name>_ProbeReporter_probes.sto`.

use super::common::out_dir;
use anyhow::{Context, Result};
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_simulation::metabolics::states::{evaluate_states, ProbeTable};
use sinew_simulation::metabolics::ProbeSet;
use std::path::PathBuf;

/// Metabolic probes (Umberger2010MuscleMetabolicsProbe) of the model on each state row.
#[derive(clap::Args)]
#[command(after_help = "States: one column per state variable, by OpenSim path (/jointset/<joint>/<coord>/value, \
.../speed, /forceset/<muscle>/activation, .../fiber_length) or by the pre-4.0 names (<coord>, <coord>_u, \
<muscle>.activation, <muscle>.fiber_length), as ForwardTool and CMC write them. Controls: one column per muscle \
(excitation), linear in time; without --controls the excitations are 0 (a model without controllers). \
Fibre velocities come from each muscle's state derivative (compliant tendons) or the path (rigid tendons), as OpenSim 4.6 realizes them.")]
pub struct Args {
    /// The `.osim` model (its `<ProbeSet>` is evaluated).
    #[arg(long)]
    pub model: PathBuf,
    /// States file (`.sto`).
    #[arg(long)]
    pub states: PathBuf,
    /// Controls file (`.sto`), e.g. CMC's `<name>_controls.sto`.
    #[arg(long)]
    pub controls: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Base name of the output file (default: the model's name).
    #[arg(long)]
    pub name: Option<String>,
    /// Decimals written.
    #[arg(long, default_value_t = 8)]
    pub precision: usize,
}

/// Runs `sinew metabolics`.
pub fn run(a: Args) -> Result<()> {
    let model = load_osim(&a.model)?;
    super::common::warn_model(&model);
    let text = std::fs::read_to_string(&a.model).with_context(|| format!("reading {}", a.model.display()))?;
    let probes = ProbeSet::from_osim(&text, &a.model.display().to_string(), &model)?;
    if probes.probes.is_empty() {
        anyhow::bail!("{}: the model has no enabled probe in its <ProbeSet>", a.model.display());
    }
    let states = Table::read(&a.states)?;
    let controls = match &a.controls {
        Some(f) => Some((Table::read(f)?, f.display().to_string())),
        None => None,
    };
    let table = evaluate_states(&model, &probes, &states, &a.states.display().to_string(), controls.as_ref().map(|(t, f)| (t, f.as_str())))?;
    out_dir(&a.out)?;
    let name = a.name.clone().unwrap_or_else(|| model.name.clone());
    let path = a.out.join(format!("{name}_ProbeReporter_probes.sto"));
    probe_reporter_table(&table).write_storage(&path, a.precision)?;
    let mean = table.rows.iter().map(|r| r[0]).sum::<f64>() / table.rows.len().max(1) as f64;
    println!("wrote {} ({} rows; mean {} {mean:.3} W)", path.display(), table.rows.len(), table.labels[0]);
    Ok(())
}

/// ProbeReporter's storage: name `ModelProbes`, its description, time then the probe labels.
fn probe_reporter_table(t: &ProbeTable) -> Table {
    let header = [
        "ModelProbes",
        "",
        "This file contains the probes on a model during a simulation.",
        "",
        "The units used are dependent on the type of probe component",
        "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).",
        "",
    ];
    Table {
        name: "ModelProbes".into(),
        header: header.iter().map(|s| s.to_string()).collect(),
        in_degrees: false,
        labels: t.labels.clone(),
        time: t.time_s.clone(),
        columns: (0..t.labels.len()).map(|c| t.rows.iter().map(|r| r[c]).collect()).collect(),
    }
}
