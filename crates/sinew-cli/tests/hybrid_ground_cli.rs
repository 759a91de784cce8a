//! `sinew hybrid --exo` with a ground declaration (issue 14 item 4), end to end:
//! - Hamner running (`testdata/opensim-models/Pipelines/Hamner`), every coordinate prescribed,
//!   reserves on every coordinate, no GRF: with `ground = "equivalent_force"` the pelvis reserves
//!   (the residuals) vanish in the frames with a foot near the ground and stay large in flight;
//!   without the ground they are body-weight sized in stance;
//! - a contact sphere on a body the model lacks is an error naming the file, line and element.

use std::path::{Path, PathBuf};
use std::process::Command;

fn hamner() -> PathBuf {
    sinew_model::reference::opensim_models().join("Pipelines/Hamner")
}

fn run(exo: Option<&Path>, out: &Path) -> std::process::Output {
    let d = hamner();
    let mut args: Vec<String> = vec![
        "hybrid".into(),
        "--model".into(),
        d.join("outputReference/subject02_registered.osim").display().to_string(),
        "--motion".into(),
        d.join("outputReference/ResultsIK/subject02_running_ik.mot").display().to_string(),
        "--reserves".into(),
        "auto".into(),
        "--t-initial".into(),
        "0.75".into(),
        "--t-final".into(),
        "1.0".into(),
        "--out".into(),
        out.display().to_string(),
    ];
    if let Some(e) = exo {
        args.push("--exo".into());
        args.push(e.display().to_string());
    }
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(&args).output().unwrap()
}

const PELVIS: [&str; 6] = ["pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz"];

fn pelvis_residuals(out: &Path) -> Vec<f64> {
    let t = sinew_model::io::table::Table::read(&out.join("FullBodyModel_Hamner2010_v2_0_hybrid_activation.sto"))
        .or_else(|_| {
            let f = std::fs::read_dir(out).unwrap().map(|e| e.unwrap().path()).find(|p| p.to_string_lossy().ends_with("_hybrid_activation.sto")).unwrap();
            sinew_model::io::table::Table::read(&f)
        })
        .unwrap();
    (0..t.time.len()).map(|k| PELVIS.iter().map(|c| t.column(&format!("reserve_{c}")).unwrap()[k].abs()).fold(0.0, f64::max)).collect()
}

#[test]
fn equivalent_force_ground_zeroes_the_pelvis_residuals_in_stance() {
    let dir = std::env::temp_dir().join(format!("sinew_hybrid_ground_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("ground.toml");
    std::fs::write(
        &toml,
        "ground = \"equivalent_force\"\n[equivalent_force]\nfeet = [\"calcn_r\", \"calcn_l\"]\n\
         contact_points_m = [[[0.0, -0.01, 0.0], [0.17, -0.01, 0.0]], [[0.0, -0.01, 0.0], [0.17, -0.01, 0.0]]]\nstance_height_m = 0.035\n",
    )
    .unwrap();
    let (with, without) = (dir.join("with"), dir.join("without"));
    let o = run(Some(&toml), &with);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(None, &without);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (pelvis_residuals(&with), pelvis_residuals(&without));
    assert_eq!(a.len(), b.len());
    // Left-foot stance 0.767-0.983 s in this window: residuals vanish with the predicted force.
    let zeroed = a.iter().filter(|r| **r < 1e-6).count();
    let big_without = b.iter().filter(|r| **r > 500.0).count();
    println!("Hamner 0.75-1.0 s, {} frames: pelvis residual < 1e-6 with the equivalent force in {zeroed}; > 500 without it in {big_without}", a.len());
    println!(
        "  with: {:?}\n  without: {:?}",
        a.iter().map(|v| format!("{v:.1e}")).collect::<Vec<_>>(),
        b.iter().map(|v| format!("{v:.0}")).collect::<Vec<_>>()
    );
    assert!(zeroed >= 10, "{a:?}");
    assert!(big_without >= 5, "{b:?}");
    for (x, y) in a.iter().zip(&b) {
        // Where the force applies, the residual is ~0; elsewhere (flight) it is unchanged.
        assert!(*x < 1e-6 || (x - y).abs() < 1e-6 * (1.0 + y), "{x} vs {y}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn contact_sphere_on_a_missing_body_is_an_error_with_file_and_line() {
    let dir = std::env::temp_dir().join(format!("sinew_hybrid_ground_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("bad_ground.toml");
    std::fs::write(&toml, "ground = \"spheres\"\n[[contact_sphere]]\nname = \"heel\"\nbody = \"hoof_r\"\ncentre_m = [0, 0, 0]\nradius_m = 0.03\n").unwrap();
    let o = run(Some(&toml), &dir.join("out"));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{err}");
    assert!(err.contains("bad_ground.toml:2") && err.contains("contact_sphere 'heel'") && err.contains("no body 'hoof_r'"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
