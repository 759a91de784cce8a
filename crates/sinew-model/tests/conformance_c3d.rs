//! C3D import against ezc3d (the library OpenSim's `C3DFileAdapter` is built on). The test file
//! `tests/data/c3d/rajagopal_walk.c3d` is written by `scripts/make_c3d_testfile.py` from the
//! Rajagopal walking trial in testdata (markers, raw EMG, ground reactions turned into the
//! signals of three force plates of types 2, 4 and 3); the references beside it are ezc3d's
//! reading of it, written by `scripts/make_c3d_reference.py`.
//!
//! Tolerances: markers 1e-9 m; analog values 1e-9 (in the channel's unit); force-plate forces
//! 1e-9 N, centres of pressure 1e-9 m, free moments 1e-9 N·m (same f32 samples and parameters
//! in f64 arithmetic on both sides). Against the `.mot` the plates were made from (f32 storage
//! of the signals: moment channels up to ~3e5 N·mm carry 6e-8 relative rounding, ~2e-5 N·m):
//! forces 1e-3 N, COP 1e-6 m, free moment 5e-5 N·m.

use sinew_model::io::c3d::C3dTrial;
use sinew_model::io::table::Table;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d")
}

fn trial() -> C3dTrial {
    C3dTrial::read(&dir().join("rajagopal_walk.c3d")).unwrap()
}

/// Rows of a reference CSV: first column (index) and the values (`nan` → NaN).
fn read_csv(name: &str) -> (Vec<String>, Vec<(usize, Vec<f64>)>) {
    let text = std::fs::read_to_string(dir().join(name)).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').skip(1).map(String::from).collect();
    let rows = lines
        .map(|l| {
            let mut f = l.split(',');
            let i = f.next().unwrap().parse().unwrap();
            (i, f.map(|v| if v == "nan" { f64::NAN } else { v.parse().unwrap() }).collect())
        })
        .collect();
    (head, rows)
}

fn info(key: &str) -> String {
    let text = std::fs::read_to_string(dir().join("rajagopal_walk_info.txt")).unwrap();
    text.lines().find_map(|l| l.strip_prefix(&format!("{key} "))).unwrap().to_string()
}

#[test]
fn provenance_records_the_file() {
    let text = std::fs::read_to_string(dir().join("PROVENANCE.tsv")).unwrap();
    let row: Vec<&str> = text.lines().nth(1).unwrap().split('\t').collect();
    let bytes = std::fs::read(dir().join(row[0])).unwrap();
    assert_eq!(row[6].parse::<usize>().unwrap(), bytes.len());
    use sha2::Digest;
    let sha = sha2::Sha256::digest(&bytes);
    let hex: String = sha.iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(row[7], hex);
}

#[test]
fn markers_equal_ezc3d() {
    let t = trial();
    let m = &t.markers;
    assert_eq!(info("units"), "mm");
    assert_eq!(m.data_rate_hz, info("point_rate").parse::<f64>().unwrap());
    assert_eq!(m.time_s.len(), info("frames").parse::<usize>().unwrap());
    let (head, rows) = read_csv("rajagopal_walk_markers.csv");
    assert_eq!(head.len(), 3 * m.marker_names.len());
    for (j, name) in m.marker_names.iter().enumerate() {
        assert_eq!(head[3 * j], format!("{name}_x"));
    }
    let (mut worst, mut missing) = (0.0f64, 0);
    for (i, vals) in &rows {
        assert!((m.time_s[*i] - *i as f64 / 100.0).abs() < 1e-15);
        for j in 0..m.marker_names.len() {
            let r = &vals[3 * j..3 * j + 3];
            match m.positions_m[*i][j] {
                None => {
                    assert!(r.iter().all(|v| v.is_nan()), "frame {i} marker {j}: sinew None, ezc3d {r:?}");
                    missing += 1;
                }
                Some(p) => {
                    for a in 0..3 {
                        worst = worst.max((p[a] - r[a] * 1e-3).abs());
                    }
                }
            }
        }
    }
    println!("markers: {} frames x {} markers, {missing} missing (as ezc3d), max |sinew - ezc3d| = {worst:.3e} m", rows.len(), m.marker_names.len());
    // Marker 3 flagged invalid in 5 frames (residual -1) and marker 5 NaN in one.
    assert_eq!(missing, 6);
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn analog_equals_ezc3d() {
    let t = trial();
    let a = &t.analog;
    assert_eq!(a.rate_hz, info("analog_rate").parse::<f64>().unwrap());
    assert_eq!(a.time_s.len(), info("analog_samples").parse::<usize>().unwrap());
    let (head, rows) = read_csv("rajagopal_walk_analog.csv");
    assert_eq!(head, a.labels);
    let mut worst = 0.0f64;
    for (k, vals) in &rows {
        assert!((a.time_s[*k] - *k as f64 / 2000.0).abs() < 1e-15);
        for (j, v) in vals.iter().enumerate() {
            worst = worst.max((a.values[j][*k] - v).abs());
        }
    }
    println!("analog: {} channels x {} samples (every 10th), max |sinew - ezc3d| = {worst:.3e}", a.labels.len(), rows.len());
    assert!(worst < 1e-9, "{worst}");
    // The EMG samples are the .anc's raw values.
    let anc = sinew_model::io::anc::AncData::read(&sinew_model::reference::opensim_models().join("Pipelines/Rajagopal/ExpData/emg_walk_raw.anc")).unwrap();
    for ch in ["TA", "SOL", "GAS", "VL"] {
        let c = &a.values[a.channel_index(ch).unwrap()];
        let r = &anc.columns[anc.channel_index(ch).unwrap()];
        assert!(c.iter().zip(r).all(|(x, y)| x == y), "{ch}");
    }
}

#[test]
fn force_plates_equal_ezc3d() {
    let t = trial();
    assert_eq!(t.plates.iter().map(|p| p.plate_type).collect::<Vec<_>>(), [2, 4, 3]);
    let (_, rows) = read_csv("rajagopal_walk_platforms.csv");
    let (mut wf, mut wc, mut wt, mut wm, mut n) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0);
    for (k, vals) in &rows {
        for p in 0..3 {
            let r = &vals[12 * p..12 * p + 12];
            let Some(s) = t.plate_sample(p, *k, 1e-9).unwrap() else {
                // No vertical force: ezc3d's COP is undefined there.
                assert!(r[2].abs() < 1e-6 || r[6..9].iter().any(|v| !v.is_finite()), "plate {p} sample {k}: {r:?}");
                continue;
            };
            if r[2].abs() < 1.0 {
                continue; // COP ill-defined under 1 N
            }
            n += 1;
            for a in 0..3 {
                wf = wf.max((s.force_n[a] - r[a]).abs());
                wm = wm.max((s.moment_at_centre_nm[a] - r[3 + a] * 1e-3).abs());
                wc = wc.max((s.cop_m[a] - r[6 + a] * 1e-3).abs());
                wt = wt.max((s.free_moment_nm[a] - r[9 + a] * 1e-3).abs());
            }
        }
    }
    println!(
        "force plates: {n} plate samples with |Fz| >= 1 N: max |sinew - ezc3d| force {wf:.3e} N, moment {wm:.3e} N·m, COP {wc:.3e} m, free moment {wt:.3e} N·m"
    );
    assert!(n > 300);
    assert!(wf < 1e-9 && wm < 1e-9 && wc < 1e-9 && wt < 1e-9, "{wf} {wm} {wc} {wt}");
}

#[test]
fn grf_table_gives_back_the_mot_loads() {
    let t = trial();
    let g = t.grf_table(10.0).unwrap();
    let mot = Table::read(&sinew_model::reference::opensim_models().join("Pipelines/Rajagopal/ExpData/grf_walk.mot")).unwrap();
    assert_eq!(g.time.len(), 3200);
    let (mut wf, mut wc, mut wt) = (0.0f64, 0.0f64, 0.0f64);
    let mut n = 0;
    for (plate, side) in [(1, "r"), (2, "l"), (3, "r")] {
        let col = |l: &str| g.column(l).unwrap();
        let mc = |l: &str| mot.column(l).unwrap();
        for k in 0..g.time.len() {
            assert!((g.time[k] - mot.time[k]).abs() < 1e-9);
            if col(&format!("ground_force_{plate}_vy"))[k] == 0.0 {
                continue;
            }
            n += 1;
            for a in ["x", "y", "z"] {
                // The plate measures the load on it: minus the reaction on the body.
                wf = wf.max((col(&format!("ground_force_{plate}_v{a}"))[k] + mc(&format!("ground_force_{side}_v{a}"))[k]).abs());
                wc = wc.max((col(&format!("ground_force_{plate}_p{a}"))[k] - mc(&format!("ground_force_{side}_p{a}"))[k]).abs());
                wt = wt.max((col(&format!("ground_torque_{plate}_{a}"))[k] + mc(&format!("ground_torque_{side}_{a}"))[k]).abs());
            }
        }
    }
    println!("GRF table vs grf_walk.mot: {n} loaded samples: max force {wf:.3e} N, COP {wc:.3e} m, free moment {wt:.3e} N·m");
    assert!(n > 2000);
    assert!(wf < 1e-3 && wc < 1e-6 && wt < 5e-5, "{wf} {wc} {wt}");
}

#[test]
fn bad_c3d_inputs_are_errors() {
    let e = C3dTrial::from_bytes(&[], Path::new("empty.c3d")).unwrap_err().to_string();
    assert!(e.contains("empty.c3d"), "{e}");
    let bytes = std::fs::read(dir().join("rajagopal_walk.c3d")).unwrap();
    for cut in [100, 600, 5000] {
        let e = C3dTrial::from_bytes(&bytes[..cut], Path::new("cut.c3d"));
        if let Err(e) = e {
            assert!(e.to_string().contains("cut.c3d"));
        }
    }
    let e = C3dTrial::read(Path::new("/nonexistent/x.c3d")).unwrap_err().to_string();
    assert!(e.contains("x.c3d"), "{e}");
}
