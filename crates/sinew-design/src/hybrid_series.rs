//! Outputs of a hybrid study beyond `results.csv` (seed 003's time series, for the report):
//! `best.toml` (the best design's variables and scores) and, per run, a CSV time series
//! `series_<case>.csv` with one row per report time: `time_s`; per strap the force on the
//! exoskeleton (`<strap>_force_{x,y,z}_n`, N, in the human segment's frame) and the relative
//! displacement (`<strap>_disp_{x,y,z}_m`, m); per controller its torque
//! (`<controller>_torque_nm`); per requested joint reaction (`[hybrid] reactions`, on the
//! child, in ground) the force (`<label>_f{x,y,z}_n`) and its magnitude (`<label>_fmag_n`);
//! per recruited actuator its activation (`act_<name>`). The cases are `best` (the best
//! design) and `no_device` (the human alone: the model without `exo_bodies`, no straps or
//! controllers, only the free coordinates the human model has; without `exo_bodies`, the
//! study's model with no straps or controllers, e.g. an ideal device's "without").

use crate::hybrid_study::{HybridDesign, HybridStudy};
use sinew_analyses::joint_reaction::ReactionRequest;
use sinew_analyses::motion::MissingCoordinate;
use sinew_analyses::preprocess::PreparedMotion;
use sinew_simulation::hybrid::reactions::hybrid_joint_reactions;
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridResult, HybridSpec};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The human-alone run of a study whose exoskeleton comes from an `.osim` fragment: the model
/// file with the same actuator files, the motion prepared the same way, the study's settings
/// with the free coordinates the human model has (by name) and the external loads rebound.
pub(crate) fn no_device_run(
    model_path: &Path,
    actuator_files: &[PathBuf],
    motion_path: &Path,
    lowpass_hz: Option<f64>,
    external_file: Option<&Path>,
    with_exo: &HybridModel,
    spec: &HybridSpec,
) -> Result<(HybridModel, PreparedMotion, HybridSpec), String> {
    let mut model = sinew_model::io::osim::load_osim(model_path).map_err(|e| e.to_string())?;
    sinew_model::io::osim::update_model_forces(&mut model, false, actuator_files).map_err(|e| e.to_string())?;
    let t = sinew_model::io::table::Table::read(motion_path).map_err(|e| e.to_string())?;
    let m = sinew_analyses::motion::map_table_with(&model, &t, motion_path, true).map_err(|e| e.to_string())?;
    let motion = PreparedMotion::new(&model, &m, lowpass_hz, MissingCoordinate::Zero, motion_path).map_err(|e| e.to_string())?;
    let free = spec.free.iter().filter_map(|&c| model.coord_id(&with_exo.model.coordinates[c].name).map(|c| c.idx())).collect();
    let external = match external_file {
        Some(p) => {
            let dir = p.parent().unwrap_or(Path::new("."));
            Some(std::sync::Arc::new(sinew_analyses::external_loads::ExternalLoads::load(p, &model, dir).map_err(|e| e.to_string())?))
        }
        None => None,
    };
    let spec = HybridSpec { free, so: sinew_analyses::so::SoSettings { external_loads: external, ..spec.so.clone() }, ..spec.clone() };
    Ok((HybridModel::new(model), motion, spec))
}

/// Writes one run's time series (see the module documentation) to `w`.
pub fn write_series_csv(
    hm: &HybridModel,
    spec: &HybridSpec,
    device: &Device,
    r: &HybridResult,
    reactions: &[ReactionRequest],
    w: &mut dyn Write,
) -> std::io::Result<()> {
    let jr = if reactions.is_empty() { None } else { hybrid_joint_reactions(hm, spec, device, r, reactions).ok() };
    let mut head = vec!["time_s".to_string()];
    for s in &r.strap_names {
        head.extend(["x", "y", "z"].map(|a| format!("{s}_force_{a}_n")));
        head.extend(["x", "y", "z"].map(|a| format!("{s}_disp_{a}_m")));
    }
    head.extend(r.controller_names.iter().map(|c| format!("{c}_torque_nm")));
    if jr.is_some() {
        for q in reactions {
            head.extend(["x", "y", "z"].map(|a| format!("{}_f{a}_n", q.label)));
            head.push(format!("{}_fmag_n", q.label));
        }
    }
    head.extend(r.actuator_names.iter().map(|a| format!("act_{a}")));
    writeln!(w, "{}", head.join(","))?;
    for i in 0..r.time_s.len() {
        let mut row = vec![format!("{}", r.time_s[i])];
        for s in &r.straps[i] {
            row.extend(s.force_on_exo_n.iter().chain(&s.displacement_m).map(|v| format!("{v:.9e}")));
        }
        row.extend(r.controller_torque_nm[i].iter().map(|v| format!("{v:.9e}")));
        if let Some(jr) = &jr {
            for k in 0..reactions.len() {
                let f = &jr.rows[i][9 * k..9 * k + 3];
                row.extend(f.iter().map(|v| format!("{v:.9e}")));
                row.push(format!("{:.9e}", (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()));
            }
        }
        row.extend(r.activation[i].iter().map(|v| format!("{v:.9e}")));
        writeln!(w, "{}", row.join(","))?;
    }
    Ok(())
}

impl HybridStudy {
    /// The best design (lowest finite score; the first on ties), if any run succeeded.
    pub fn best<'d>(&self, designs: &'d [HybridDesign]) -> Option<&'d HybridDesign> {
        designs.iter().filter(|d| d.score.is_finite()).min_by(|a, b| a.score.total_cmp(&b.score))
    }

    /// Re-runs the best design and the no-device case and writes `best.toml`,
    /// `series_best.csv` and `series_no_device.csv` into `dir`. Returns the files written.
    pub fn write_series(&self, designs: &[HybridDesign], dir: &Path) -> std::io::Result<Vec<PathBuf>> {
        let mut files = Vec::new();
        let Some(best) = self.best(designs) else { return Ok(files) };
        let p = dir.join("best.toml");
        let mut f = std::io::BufWriter::new(std::fs::File::create(&p)?);
        writeln!(f, "# The best design of hybrid study '{}' (lowest {:?} score).", self.name, self.metric)?;
        writeln!(f, "id = {}", best.id)?;
        writeln!(f, "score = {:e}", best.score)?;
        if let Some(e) = best.metabolic_energy_j {
            writeln!(f, "metabolic_energy_j = {e:e}")?;
        }
        if let Some(e) = best.peak_joint_reaction_n {
            writeln!(f, "peak_joint_reaction_n = {e:e}")?;
        }
        if let Ok(o) = &best.objectives {
            writeln!(f, "muscle_effort = {:e}", o.effort_integral)?;
        }
        writeln!(f, "\n[variables]")?;
        for (v, x) in self.variables.iter().zip(&best.x) {
            writeln!(f, "{} = {x:e}", v.name)?;
        }
        f.flush()?;
        files.push(p);
        let device = self.device_at(&best.x);
        let own = self.design_model(&best.x);
        let best_model = own.as_ref().unwrap_or(&self.model);
        let run = run_hybrid(best_model, Some(&self.motion), &self.spec, &device, &sinew_simulation::Controls::zero(0), None).map_err(std::io::Error::other)?;
        let p = dir.join("series_best.csv");
        let mut f = std::io::BufWriter::new(std::fs::File::create(&p)?);
        write_series_csv(best_model, &self.spec, &device, &run, &self.series_reactions, &mut f)?;
        f.flush()?;
        files.push(p);
        // Without exo_bodies the human alone is the study's model with no straps or controllers.
        let (hm, motion, spec) = match &self.no_device {
            Some((hm, motion, spec)) => (hm, motion, spec),
            None => (&self.model, &self.motion, &self.spec),
        };
        {
            let run = match run_hybrid(hm, Some(motion), spec, &Device::default(), &sinew_simulation::Controls::zero(0), None) {
                Ok(r) => r,
                Err(e) => {
                    // The grid's results stand; the failed no-device run is noted in best.toml.
                    let mut f = std::fs::OpenOptions::new().append(true).open(dir.join("best.toml"))?;
                    writeln!(f, "\n# The no-device run failed, so there is no series_no_device.csv: {}", e.to_string().replace('\n', " "))?;
                    return Ok(files);
                }
            };
            let reactions: Vec<ReactionRequest> = self
                .series_reactions
                .iter()
                .filter_map(|r| {
                    let name = &self.model.model.joints[r.joint.idx()].name;
                    sinew_analyses::joint_reaction_analysis::reaction_requests(&hm.model, std::slice::from_ref(name), &[], &[]).ok().and_then(|mut v| v.pop())
                })
                .collect();
            let p = dir.join("series_no_device.csv");
            let mut f = std::io::BufWriter::new(std::fs::File::create(&p)?);
            write_series_csv(hm, spec, &Device::default(), &run, &reactions, &mut f)?;
            f.flush()?;
            files.push(p);
        }
        Ok(files)
    }
}
