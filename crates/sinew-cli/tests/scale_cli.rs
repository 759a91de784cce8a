//! `sinew scale` and `sinew run-tool` on the gait2354 Scale setup (staged with its generic model
//! beside it, as the setup expects): the files the setup names are written, the written scaled
//! model re-reads with the setup's subject mass, and the two commands write the same bytes.

use sinew_model::reference::opensim_models;
use std::path::{Path, PathBuf};
use std::process::Command;

fn stage(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinew_scale_cli_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let p = opensim_models().join("Pipelines/Gait2354_Simbody");
    for f in ["subject01_Setup_Scale.xml", "gait2354_Scale_MarkerSet.xml", "subject01_static.trc"] {
        std::fs::copy(p.join(f), dir.join(f)).unwrap();
    }
    std::fs::copy(opensim_models().join("Models/Gait2354_Simbody/gait2354_simbody.osim"), dir.join("gait2354_simbody.osim")).unwrap();
    dir
}

fn run(args: &[&std::ffi::OsStr]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn scale_and_run_tool_write_the_setups_files() {
    let dir = stage("both");
    let setup = dir.join("subject01_Setup_Scale.xml");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let out = run(&["scale".as_ref(), setup.as_os_str(), "--out".as_ref(), a.as_os_str()]);
    run(&["run-tool".as_ref(), setup.as_os_str(), "--out".as_ref(), b.as_os_str()]);
    for f in ["subject01_scaledOnly.osim", "subject01_scaleSet_applied.xml", "subject01_simbody.osim", "subject01_static_output.mot"] {
        assert!(out.contains(f), "{out}");
        assert_eq!(read(&a.join(f)), read(&b.join(f)), "{f}");
    }
    let m = sinew_model::io::osim::load_osim(&a.join("subject01_scaledOnly.osim")).unwrap();
    let total: f64 = m.bodies.iter().map(|b| b.mass_kg).sum();
    assert!((total - 72.6).abs() < 1e-12, "total mass {total}");
    let placed = sinew_model::io::osim::load_osim(&a.join("subject01_simbody.osim")).unwrap();
    assert_eq!(placed.markers.len(), m.markers.len());
    assert!(placed.markers.iter().zip(&m.markers).any(|(p, q)| p.location_m != q.location_m), "the placer moved no marker");
    let _ = std::fs::remove_dir_all(&dir);
}
