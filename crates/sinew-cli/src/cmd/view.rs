//! `sinew view --model M [--motion F] [--study-output DIR] [--meshes DIR] --out view.html`: a
//! standalone page with the 3-D view (the report's viewer): the model over a motion (or in its
//! default pose), or a study output folder's view frames (no device and the best design).

use anyhow::{bail, Context, Result};
use sinew_analyses::motion::{MissingCoordinate, States};
use sinew_design::view_frames::{geometry_dir_beside, write_meshes, ViewFrames};
use sinew_kinematics::path::PathSet;
use sinew_kinematics::Tree;
use sinew_model::io::osim::load_osim;
use std::path::PathBuf;

/// Arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The `.osim` model.
    #[arg(long)]
    pub model: PathBuf,
    /// Coordinates (`.mot`) or states (`.sto`) to play; without it (and without
    /// `--study-output`) the model is shown in its default pose.
    #[arg(long)]
    pub motion: Option<PathBuf>,
    /// A study output folder: its `view_frames_<motion>.bin` (written by `sinew study`) are shown.
    #[arg(long)]
    pub study_output: Option<PathBuf>,
    /// Folder of the model's `.vtp` meshes (default: `Geometry/` beside the model, if present).
    #[arg(long)]
    pub meshes: Option<PathBuf>,
    /// The page to write.
    #[arg(long)]
    pub out: PathBuf,
}

/// Computes (or reads) the frames and writes the page.
pub fn run(a: Args) -> Result<()> {
    let model = load_osim(&a.model)?;
    let mut views: Vec<(String, Vec<u8>, PathBuf)> = Vec::new();
    if let Some(dir) = &a.study_output {
        for (motion, path) in sinew_report::viewer::view_files(dir) {
            let b = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
            views.push((motion, b, path));
        }
        if views.is_empty() {
            bail!("{}: no view_frames_<motion>.bin (written by `sinew study`)", dir.display());
        }
    } else {
        let tree = Tree::new(&model);
        let paths = PathSet::new(&model, &tree);
        let (states, name) = match &a.motion {
            Some(m) => {
                let table = sinew_model::io::table::Table::read(m)?;
                let mapped = sinew_analyses::motion::map_table_with(&model, &table, m, true)?;
                (mapped.states(&model, MissingCoordinate::Default, m)?, m.file_stem().and_then(|s| s.to_str()).unwrap_or("motion").to_string())
            }
            None => {
                let q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
                (States { time: vec![0.0], u: vec![vec![0.0; q.len()]], q: vec![q] }, "default pose".to_string())
            }
        };
        let rows: Vec<usize> = (0..states.len()).collect();
        let v = ViewFrames::of_model(&model, &tree, &paths, &states, &rows, &name);
        views.push((name, v.to_bytes(&model), a.motion.clone().unwrap_or_else(|| a.model.clone())));
    }
    let mesh_dir = a.meshes.clone().or_else(|| geometry_dir_beside(&a.model));
    let mut meshes: Option<(Vec<u8>, PathBuf)> = None;
    if let Some(dir) = &mesh_dir {
        if !dir.is_dir() {
            bail!("--meshes {}: not a folder", dir.display());
        }
        let refs = sinew_model::io::vtp::model_meshes(&a.model)?;
        let mut b = Vec::new();
        let skipped = write_meshes(&model, &refs, dir, &mut b)?;
        if !skipped.is_empty() {
            let more = if skipped.len() > 3 { format!(" (and {} more)", skipped.len() - 3) } else { String::new() };
            eprintln!("warning: {} meshes not drawn: {}{more}", skipped.len(), skipped[..skipped.len().min(3)].join("; "));
        }
        println!("meshes: {} of {} read from {}", refs.len() - skipped.len(), refs.len(), dir.display());
        meshes = Some((b, dir.clone()));
    } else if let Some(dir) = &a.study_output {
        let p = dir.join("view_meshes.bin");
        if let Ok(b) = std::fs::read(&p) {
            meshes = Some((b, p));
        }
    }
    let title = format!("{} — {}", model.name, views.iter().map(|v| v.0.as_str()).collect::<Vec<_>>().join(", "));
    let html = sinew_report::viewer::standalone_html(&title, &views, meshes.as_ref().map(|(b, p)| (b.as_slice(), p.as_path())))?;
    std::fs::write(&a.out, html).with_context(|| format!("writing {}", a.out.display()))?;
    println!("wrote {}", a.out.display());
    Ok(())
}
