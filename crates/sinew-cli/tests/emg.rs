//! `sinew emg` end to end: the Rajagopal raw EMG (.anc, and the same samples in the C3D test
//! file) to envelopes and a comparison with activations, and the bad inputs of issue 12 (NaN
//! rows, an absent channel, a cutoff above Nyquist, an empty file, a map naming an unknown
//! muscle), each an error naming the file, the line and the channel or muscle.

use std::path::{Path, PathBuf};
use std::process::Command;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_emg_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn anc() -> PathBuf {
    sinew_model::reference::opensim_models().join("Pipelines/Rajagopal/ExpData/emg_walk_raw.anc")
}

fn run(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("emg").args(args).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn fails(args: &[&str]) -> String {
    let (ok, out, err) = run(args);
    assert!(!ok, "expected failure of {args:?}: {out}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

/// An activation file over 0.5..1.5 s with two analytic curves: `tibant_r` a bump at 1.0 s,
/// `soleus_r` a ramp from 0.4 to 0.6.
fn activations(dir: &Path) -> PathBuf {
    let p = dir.join("act.sto");
    let mut s = String::from("Static Optimization\nversion=1\nnRows=101\nnColumns=3\ninDegrees=no\nendheader\ntime\ttibant_r\tsoleus_r\n");
    for i in 0..=100 {
        let t = 0.5 + i as f64 * 0.01;
        s.push_str(&format!("{t:.4}\t{:.8}\t{:.8}\n", (-((t - 1.0) / 0.1f64).powi(2)).exp(), 0.3 + 0.2 * t));
    }
    std::fs::write(&p, s).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn anc_to_envelopes_and_comparison() {
    let d = temp_dir("anc");
    let act = activations(&d);
    let map = d.join("map.csv");
    std::fs::write(&map, "channel,muscles\nTA,tibant_r\nSOL,soleus_r;tibant_r\n").unwrap();
    let anc = anc();
    let (ok, out, err) = run(&["--emg", s(&anc), "--map", s(&map), "--activations", s(&act), "--motion", s(&act), "--delay", "0.05", "--out", s(&d)]);
    assert!(ok, "{err}");
    assert!(out.contains("tibant_r"), "{out}");
    let env = sinew_model::io::table::Table::read(&d.join("emg_walk_raw_envelopes.sto")).unwrap();
    assert_eq!(env.labels, ["TA", "SOL"]);
    assert!((env.time[0] - 0.05).abs() < 1e-12);
    let peak = env.columns[0].iter().cloned().fold(f64::MIN, f64::max);
    assert!((peak - 1.0).abs() < 1e-8, "{peak}");
    let at = sinew_model::io::table::Table::read(&d.join("emg_walk_raw_envelopes_at_motion.sto")).unwrap();
    assert_eq!(at.time.len(), 101);
    let cmp = std::fs::read_to_string(d.join("emg_walk_raw_emg_comparison.csv")).unwrap();
    let lines: Vec<&str> = cmp.lines().collect();
    assert_eq!(lines.len(), 4, "{cmp}");
    assert!(lines[1].starts_with("TA,tibant_r,101,"), "{cmp}");
    // The constant-plus-ramp activation has an onset only if it rises through 25 % of its peak
    // from below: it starts above, so the field is empty.
    let f: Vec<&str> = lines[2].split(',').collect();
    assert_eq!(f[1], "soleus_r");
    assert_eq!(f[6], "");
    let pairs = std::fs::read_to_string(d.join("emg_walk_raw_emg_vs_activation.csv")).unwrap();
    assert!(pairs.starts_with("time,emg:TA:tibant_r,activation:tibant_r,emg:SOL:soleus_r"), "{}", &pairs[..80]);
}

#[test]
fn c3d_analog_gives_the_anc_envelopes() {
    // The C3D test file carries the .anc's first 3200 TA samples: its analog channel and a
    // .csv of the same samples give the same envelope (to the 8 decimals written).
    let d = temp_dir("c3d");
    let c3d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-model/tests/data/c3d/rajagopal_walk.c3d");
    let short = d.join("short.csv");
    let a = sinew_model::io::anc::AncData::read(&anc()).unwrap();
    let ta = a.channel_index("TA").unwrap();
    let mut text = String::from("time,TA\n");
    for k in 0..3200 {
        text.push_str(&format!("{},{}\n", k as f64 / 2000.0, a.columns[ta][k]));
    }
    std::fs::write(&short, text).unwrap();
    for (f, _) in [(s(&c3d), 0), (s(&short), 1)] {
        let (ok, _, err) = run(&["--emg", f, "--channels", "TA", "--normalize", "none", "--out", s(&d)]);
        assert!(ok, "{err}");
    }
    let x = sinew_model::io::table::Table::read(&d.join("rajagopal_walk_envelopes.sto")).unwrap();
    let y = sinew_model::io::table::Table::read(&d.join("short_envelopes.sto")).unwrap();
    assert_eq!(x.time.len(), 3200);
    let worst = x.columns[0].iter().zip(&y.columns[0]).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-8, "{worst}");
}

#[test]
fn bad_inputs_name_file_line_and_channel() {
    let d = temp_dir("bad");
    // NaN row.
    let nan = d.join("nan.csv");
    let mut text = String::from("time,A\n");
    for k in 0..100 {
        text.push_str(&format!("{},{}\n", k as f64 / 1000.0, if k == 41 { "NaN".to_string() } else { format!("{}", k % 7) }));
    }
    std::fs::write(&nan, &text).unwrap();
    let e = fails(&["--emg", s(&nan), "--out", s(&d)]);
    assert!(e.contains("nan.csv:43") && e.contains("`A`"), "{e}");
    // Absent channel.
    let ok_csv = d.join("ok.csv");
    std::fs::write(&ok_csv, text.replace("NaN", "3")).unwrap();
    let e = fails(&["--emg", s(&ok_csv), "--channels", "B", "--out", s(&d)]);
    assert!(e.contains("ok.csv") && e.contains("`B`"), "{e}");
    // Cutoff above Nyquist (1000 Hz sampling: 450 Hz band edge is fine, 600 Hz is not).
    let e = fails(&["--emg", s(&ok_csv), "--band-pass", "30", "600", "--out", s(&d)]);
    assert!(e.contains("ok.csv") && e.contains("`A`") && e.contains("Nyquist"), "{e}");
    // Empty file.
    let empty = d.join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    let e = fails(&["--emg", s(&empty), "--out", s(&d)]);
    assert!(e.contains("empty.csv:1") && e.contains("empty"), "{e}");
    let empty_sto = d.join("empty.sto");
    std::fs::write(&empty_sto, "").unwrap();
    let e = fails(&["--emg", s(&empty_sto), "--out", s(&d)]);
    assert!(e.contains("empty.sto"), "{e}");
    // Unknown muscle in the map.
    let act = activations(&d);
    let map = d.join("map.csv");
    std::fs::write(&map, "TA,tibant_r\nSOL,soleus_x\n").unwrap();
    let e = fails(&["--emg", s(&anc()), "--map", s(&map), "--activations", s(&act), "--out", s(&d)]);
    assert!(e.contains("map.csv:2") && e.contains("`soleus_x`") && e.contains("`SOL`") && e.contains("act.sto"), "{e}");
    // Unknown recipe, bad normalization.
    let e = fails(&["--emg", s(&ok_csv), "--recipe", "nope", "--out", s(&d)]);
    assert!(e.contains("nope"), "{e}");
    // A motion frame outside the EMG's times.
    let e = fails(&["--emg", s(&ok_csv), "--band-pass", "30", "450", "--motion", s(&act), "--out", s(&d)]);
    assert!(e.contains("act.sto:") && e.contains("outside"), "{e}");
}

#[test]
fn study_report_plots_emg_against_activation() {
    let d = temp_dir("report");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["study", s(&root.join("examples/studies/elbow_cable_grid.toml")), "--out", s(&d), "--no-report"])
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let act = activations(&d);
    let map = d.join("map.csv");
    std::fs::write(&map, "TA,tibant_r\nSOL,soleus_r\n").unwrap();
    let (ok, _, err) = run(&["--emg", s(&anc()), "--map", s(&map), "--activations", s(&act), "--out", s(&d)]);
    assert!(ok, "{err}");
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(["report", s(&d)]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(d.join("report.html")).unwrap();
    assert!(html.contains("id=\"plot-emg_vs_activation\""));
    assert!(d.join("plots/emg_vs_activation.png").is_file());
}

#[test]
fn example_map_names_rajagopal_muscles_and_an_unknown_one_is_refused() {
    let d = temp_dir("model");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let map = root.join("examples/emg/rajagopal_walk_map.csv");
    let model = sinew_model::reference::opensim_models().join("Models/Rajagopal/Rajagopal2016.osim");
    let (ok, _, err) = run(&["--emg", s(&anc()), "--map", s(&map), "--model", s(&model), "--recipe", "rajagopal", "--out", s(&d)]);
    assert!(ok, "{err}");
    let env = sinew_model::io::table::Table::read(&d.join("emg_walk_raw_envelopes.sto")).unwrap();
    assert_eq!(env.labels.len(), 10);
    let bad = d.join("bad_map.csv");
    std::fs::write(&bad, "SOL,soleus_r\nTA,tibialis_anterior\n").unwrap();
    let e = fails(&["--emg", s(&anc()), "--map", s(&bad), "--model", s(&model), "--out", s(&d)]);
    assert!(e.contains("bad_map.csv:2") && e.contains("`tibialis_anterior`") && e.contains("Rajagopal2016.osim"), "{e}");
}

#[test]
fn nan_row_in_a_sto_is_named() {
    let d = temp_dir("nansto");
    let p = d.join("emg.sto");
    let mut text = String::from("emg\nversion=1\nnRows=50\nnColumns=2\ninDegrees=no\nendheader\ntime\tA\n");
    for k in 0..50 {
        text.push_str(&format!("{}\t{}\n", k as f64 / 1000.0, if k == 7 { "nan".into() } else { format!("{}", k % 5) }));
    }
    std::fs::write(&p, text).unwrap();
    let e = fails(&["--emg", s(&p), "--out", s(&d)]);
    assert!(e.contains("emg.sto:15") && e.contains("A"), "{e}");
}
