//! `sinew emg`: EMG envelopes from raw channels, and their comparison with simulated activations.

use super::common::out_dir;
use anyhow::{bail, Context, Result};
use sinew_analyses::emg::compare::{compare, paired_series, write_csv, write_pairs_csv, MuscleMap};
use sinew_analyses::emg::{process, read_mvc, read_signals, EmgRecipe, Normalization, Stage};
use sinew_model::io::table::Table;
use sinew_model::math::butterworth::FilterBand;
use std::path::PathBuf;

/// Arguments.
#[derive(clap::Args)]
#[command(after_help = "Filters are zero-phase Butterworth filters (scipy.signal.butter + filtfilt with its default \
padding). Recipes: seed001 = band-pass 30-450 Hz, rectify, low-pass 6 Hz, all 2nd order; rajagopal = band-pass \
50-500 Hz butter(6), rectify, low-pass 7.5 Hz butter(4). --band-pass/--low-pass override the recipe's stages.\n\
Outputs in --out: <stem>_envelopes.sto (at the EMG samples, times moved by --delay), with --motion \
<stem>_envelopes_at_motion.sto (at the motion's frames), with --activations <stem>_emg_comparison.csv \
(per muscle: Pearson r, RMS difference, onsets) and <stem>_emg_vs_activation.csv (the series the study \
report plots).")]
pub struct Args {
    /// Raw EMG: .sto/.mot, .csv (`time,<channel>,...`), .anc or .c3d (analog channels).
    #[arg(long)]
    emg: PathBuf,
    /// Channels to process (comma separated); default: the map's channels, else all.
    #[arg(long)]
    channels: Option<String>,
    /// Named recipe: seed001 or rajagopal.
    #[arg(long, default_value = "seed001")]
    recipe: String,
    /// Band-pass edges, Hz (overrides the recipe's band-pass).
    #[arg(long, num_args = 2, value_names = ["LO", "HI"])]
    band_pass: Option<Vec<f64>>,
    /// Order of --band-pass (scipy's N; the filter has 2N poles).
    #[arg(long, default_value_t = 2)]
    band_pass_order: usize,
    /// Skip the band-pass (signals already filtered).
    #[arg(long)]
    no_band_pass: bool,
    /// Low-pass cutoff of the rectified signal, Hz (overrides the recipe's).
    #[arg(long)]
    low_pass: Option<f64>,
    /// Order of --low-pass.
    #[arg(long, default_value_t = 2)]
    low_pass_order: usize,
    /// Subtract each channel's mean before filtering.
    #[arg(long)]
    remove_mean: bool,
    /// Electromechanical delay, s: envelope times are moved later by it.
    #[arg(long, default_value_t = 0.0)]
    delay: f64,
    /// MVC values (`channel,value` lines, in the envelope's unit): envelopes are divided by them.
    #[arg(long)]
    mvc: Option<PathBuf>,
    /// Normalization when no --mvc is given: `peak` (each channel to its maximum) or `none`.
    #[arg(long, default_value = "peak")]
    normalize: String,
    /// Channel → muscles map (`channel,muscle[;muscle...]` lines); default: channel names are muscle names.
    #[arg(long)]
    map: Option<PathBuf>,
    /// Model whose muscles the map must name (checked before processing).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Simulated activations (e.g. a static-optimization `_activation.sto`) to compare with.
    #[arg(long)]
    activations: Option<PathBuf>,
    /// Motion whose frames the envelopes are resampled to (every frame must lie within the EMG's times).
    #[arg(long)]
    motion: Option<PathBuf>,
    /// Onset threshold, as a fraction of each signal's peak.
    #[arg(long, default_value_t = 0.25)]
    onset_threshold: f64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Decimals written in the .sto files.
    #[arg(long, default_value_t = 8)]
    precision: usize,
}

fn split(s: &str) -> Vec<String> {
    s.split(',').map(str::trim).filter(|x| !x.is_empty()).map(String::from).collect()
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let mut recipe = EmgRecipe::named(&a.recipe).with_context(|| format!("unknown --recipe `{}` (known: {})", a.recipe, EmgRecipe::NAMES.join(", ")))?;
    if let Some(b) = &a.band_pass {
        recipe.band_pass = Some(Stage { order: a.band_pass_order, band: FilterBand::BandPass(b[0], b[1]) });
    }
    if a.no_band_pass {
        recipe.band_pass = None;
    }
    if let Some(f) = a.low_pass {
        recipe.low_pass = Some(Stage { order: a.low_pass_order, band: FilterBand::LowPass(f) });
    }
    recipe.remove_mean = a.remove_mean;
    recipe.delay_s = a.delay;
    let norm = match (&a.mvc, a.normalize.as_str()) {
        (Some(p), _) => read_mvc(p)?,
        (None, "peak") => Normalization::Peak,
        (None, "none") => Normalization::None,
        (None, other) => bail!("unknown --normalize `{other}` (peak or none)"),
    };
    let map = a.map.as_deref().map(MuscleMap::read).transpose()?;
    if let (Some(m), Some(model_path)) = (&map, &a.model) {
        let model = sinew_model::io::osim::load_osim(model_path)?;
        let muscles: Vec<String> =
            model.forces.iter().filter(|f| matches!(f.kind, sinew_model::model::ForceKind::Muscle { .. })).map(|f| f.name.clone()).collect();
        m.check_muscles(&muscles, model_path)?;
    }
    let signals = read_signals(&a.emg)?;
    let channels = match (&a.channels, &map) {
        (Some(c), _) => split(c),
        (None, Some(m)) => m.channels(),
        (None, None) => signals.labels.clone(),
    };
    let signals = signals.select(&channels)?;
    let env = process(&signals, &recipe, &norm)?;
    out_dir(&a.out)?;
    let stem = a.emg.file_stem().and_then(|s| s.to_str()).unwrap_or("emg").to_string();
    let path = a.out.join(format!("{stem}_envelopes.sto"));
    env.to_table("EMG envelopes").write_storage(&path, a.precision)?;
    println!("wrote {}", path.display());
    if let Some(m) = &a.motion {
        let motion = Table::read(m)?;
        let r = env.resample(&motion.time, m)?;
        let path = a.out.join(format!("{stem}_envelopes_at_motion.sto"));
        r.to_table("EMG envelopes").write_storage(&path, a.precision)?;
        println!("wrote {}", path.display());
    }
    if let Some(act_path) = &a.activations {
        let act = Table::read(act_path)?;
        let map = map.unwrap_or_else(|| MuscleMap::identity(&env.labels));
        let rows = compare(&env, &act, act_path, &map, a.onset_threshold)?;
        let path = a.out.join(format!("{stem}_emg_comparison.csv"));
        let mut buf = Vec::new();
        write_csv(&rows, &mut buf)?;
        std::fs::write(&path, buf).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
        for r in &rows {
            let f = |v: Option<f64>| v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "-".into());
            println!(
                "  {:>10} -> {:<14} r {:>6}  rms {:>6}  onset emg {:>6} s  activation {:>6} s",
                r.channel,
                r.muscle,
                f(r.pearson_r),
                f(r.rms_difference),
                f(r.emg_onset_s),
                f(r.activation_onset_s)
            );
        }
        let (times, pairs) = paired_series(&env, &act, &map);
        let path = a.out.join(format!("{stem}_emg_vs_activation.csv"));
        let mut buf = Vec::new();
        write_pairs_csv(&times, &pairs, &mut buf)?;
        std::fs::write(&path, buf).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
