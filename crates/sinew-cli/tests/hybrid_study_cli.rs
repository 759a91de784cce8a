//! `sinew study` on a hybrid study (`examples/studies/thigh_exo_strap_stiffness_hybrid_seed003.toml`,
//! data in `crates/sinew-simulation/tests/data/hybrid/` from `scripts/make_hybrid_exo_model.py`):
//! results.csv has one row per grid point, and the designs at the exo file's own stiffness
//! (k = 1e6 N/m) score exactly as `sinew hybrid --sweep` of the same controller gains.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn table(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines().map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>());
    (lines.next().unwrap(), lines.collect())
}

#[test]
fn hybrid_study_matches_hybrid_sweep() {
    let out = std::env::temp_dir().join(format!("sinew_hybrid_study_{}", std::process::id()));
    let study = root().join("examples/studies/thigh_exo_strap_stiffness_hybrid_seed003.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["study".as_ref(), study.as_os_str(), "--out".as_ref(), out.join("study").as_os_str()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (head, rows) = table(&out.join("study/results.csv"));
    assert_eq!(rows.len(), 12);
    assert!(rows.iter().all(|r| r.last().unwrap() == "ok"));
    let col = |name: &str| head.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}: {head:?}"));
    let d = root().join("crates/sinew-simulation/tests/data/hybrid");
    let arg = |f: &str| d.join(f).display().to_string();
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["hybrid", "--model", &arg("thigh_exo_free.osim"), "--motion", &arg("hip_swing.mot"), "--exo", &arg("exo_straps.toml")])
        .args(["--free", "exo_rx,exo_ry,exo_rz,exo_tx,exo_ty,exo_tz", "--t-final", "0.5", "--fixed-step", "2e-4"])
        .args(["--sweep", "exo_interference=0,0.05,0.1", "--out", &out.join("sweep").display().to_string()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (sh, sweep) = table(&out.join("sweep/thigh_exo_free_hybrid_sweep.csv"));
    let sc = |name: &str| sh.iter().position(|h| h == name).unwrap();
    let stiff: Vec<&Vec<String>> = rows.iter().filter(|r| r[col("k")].parse::<f64>().unwrap() == 1e6).collect();
    assert_eq!(stiff.len(), 3);
    let num = |s: &str| s.parse::<f64>().unwrap();
    for (r, s) in stiff.iter().zip(&sweep) {
        assert_eq!(num(&r[col("gain")]), num(&s[sc("gain")]));
        assert_eq!(num(&r[col("muscle_effort")]), num(&s[sc("effort_integral")]), "gain {}", s[0]);
        assert_eq!(num(&r[col("score")]), num(&s[sc("lower_peak_fx_n")]), "gain {}", s[0]);
        assert_eq!(num(&r[col("lower_peak_force_y_n")]), num(&s[sc("lower_peak_fy_n")]), "gain {}", s[0]);
        println!("gain {}: peak lower fx {} N (study) = {} N (sweep)", s[0], r[col("score")], s[sc("lower_peak_fx_n")]);
    }
    std::fs::remove_dir_all(&out).ok();
}
