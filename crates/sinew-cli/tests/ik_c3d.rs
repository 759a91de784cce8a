//! `sinew inverse-kinematics --markers trial.c3d`: the markers of a C3D file (here
//! `crates/sinew-model/tests/data/c3d/rajagopal_walk.c3d`, 12 markers of Rajagopal's
//! `motion_capture_walk.trc` in mm stored as f32, one marker flagged invalid in some frames; see
//! `scripts/make_c3d_testfile.py`) are tracked as the same trial's `.trc` rows would be: on the
//! Rajagopal model scaled by `sinew scale` (its walking Scale setup), the C3D's IK equals the IK of
//! the `.trc` restricted to the C3D's markers, frames and valid samples within 1e-5 rad (or m)
//! (f32 storage moves the markers by up to 6e-8 m).

use sinew_analyses::ik::tool::{run_inverse_kinematics, IkSettings};
use sinew_model::io::c3d::C3dTrial;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_model::io::trc::MarkerTrajectories;
use sinew_model::MotionType;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sinew(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap();
    println!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "sinew {args:?} failed");
}

#[test]
fn c3d_markers_track_as_the_trc_does() {
    let out = std::env::temp_dir().join(format!("sinew_ik_c3d_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let models = repo().join("testdata/opensim-models");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    sinew(&[
        "scale",
        &s(&models.join("Pipelines/Rajagopal/Scale/scale_setup_walk_scaleOnly.xml")),
        "--model",
        &s(&models.join("Models/Rajagopal/Rajagopal2016.osim")),
        "--out",
        &s(&out.join("scale")),
    ]);
    let model_file = out.join("scale/subject_scaled_walk.osim");
    let c3d_file = repo().join("crates/sinew-model/tests/data/c3d/rajagopal_walk.c3d");
    sinew(&["inverse-kinematics", "--model", &s(&model_file), "--markers", &s(&c3d_file), "--out", &s(&out.join("ik"))]);
    let mot = Table::read(&out.join("ik/rajagopal_walk_ik.mot")).unwrap();

    // The same trial from the .trc: the C3D's markers and frames, its invalid samples dropped.
    let c3d = C3dTrial::read(&c3d_file).unwrap().markers;
    let trc = MarkerTrajectories::read(&models.join("Pipelines/Rajagopal/ExpData/motion_capture_walk.trc")).unwrap();
    let cols: Vec<usize> = c3d.marker_names.iter().map(|n| trc.marker_index(n).unwrap()).collect();
    let n = c3d.time_s.len();
    let mut dropped = 0;
    let positions_m = (0..n)
        .map(|i| {
            cols.iter()
                .enumerate()
                .map(|(j, &k)| {
                    let c = c3d.positions_m[i][j];
                    dropped += c.is_none() as usize;
                    c.and(trc.positions_m[i][k])
                })
                .collect()
        })
        .collect();
    let from_trc = MarkerTrajectories {
        marker_names: c3d.marker_names.clone(),
        time_s: trc.time_s[..n].to_vec(),
        frame: trc.frame[..n].to_vec(),
        positions_m,
        ..trc.clone()
    };
    assert!(dropped > 0, "the flagged samples are missing in the C3D");
    let model = load_osim(&model_file).unwrap();
    let run = run_inverse_kinematics(&model, &from_trc, None, &IkSettings::default()).unwrap();
    assert_eq!(mot.time.len(), run.q.len());
    let mut worst = (0.0f64, String::new());
    for (c, name) in run.coordinate_names.iter().enumerate() {
        let col = mot.column(name).unwrap_or_else(|| panic!("no column {name}"));
        let rot = model.coordinates[model.coord_id(name).unwrap().idx()].motion_type == MotionType::Rotational;
        for (i, q) in run.q.iter().enumerate() {
            let v = if rot && mot.in_degrees { col[i].to_radians() } else { col[i] };
            if (v - q[c]).abs() > worst.0 {
                worst = ((v - q[c]).abs(), format!("{name} at row {i}"));
            }
        }
    }
    println!("C3D IK vs .trc IK: max {:.3e} ({}), {dropped} invalid samples dropped", worst.0, worst.1);
    assert!(worst.0 < 1e-5, "{worst:?}");
    let _ = std::fs::remove_dir_all(&out);
}
