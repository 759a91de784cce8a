//! The study report's metabolic-rate and EMG-against-activation figures (issue 16, part 3):
//! - `examples/studies/elbow_exotendon_metabolic.toml` (objective `metabolic_energy`): the report
//!   has `metabolic_rate`, and the energies its caption gives are the integrals of the drawn rates
//!   (checked against the study's own `flexion_metabolic_energy_baseline`);
//! - `examples/studies/rajagopal_walk_emg.toml` (the Rajagopal walking trial's marker IK with its
//!   raw EMG, `[[motion]] emg`/`emg_map`): `emg_walk.csv` holds the envelopes at the motion's
//!   frames, equal to what `sinew emg --recipe rajagopal --motion` writes for the same times, and
//!   the report has `emg_walk`;
//! - a study with neither (`elbow_cable_grid.toml`) has none of these figures;
//! - an EMG map naming a channel the EMG file lacks fails the study with the file and channel named.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_report_plots_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sinew(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap();
    let (out, err) = (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned());
    println!("{out}\n{err}");
    (o.status.success(), out, err)
}

fn study(example: &str, tag: &str) -> (PathBuf, String) {
    let out = temp(tag);
    let file = repo().join("examples/studies").join(example);
    let (ok, _, err) = sinew(&["study", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{example}: {err}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    (out, html)
}

/// The value of column `name` in the first data row of `results.csv`-like text.
fn csv_value(text: &str, name: &str) -> f64 {
    let mut l = text.lines();
    let head: Vec<&str> = l.next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    l.next().unwrap().split(',').nth(k).unwrap().parse().unwrap()
}

#[test]
fn metabolic_study_report_has_the_metabolic_rate() {
    let (out, html) = study("elbow_exotendon_metabolic.toml", "met");
    assert!(html.contains("id=\"plot-metabolic_rate\""), "metabolic_rate figure missing");
    assert!(out.join("plots/metabolic_rate.svg").is_file() && out.join("plots/metabolic_rate.png").is_file());
    assert!(!html.contains("id=\"plot-emg_"), "no EMG figure without EMG");
    // The caption's no-device energy (4 significant digits) is the study's baseline metric.
    let caption = html.split("id=\"plot-metabolic_rate\"").nth(1).unwrap();
    let no_device: f64 = caption.split("no device ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    let results = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let base = csv_value(&results, "flexion_metabolic_energy_baseline");
    println!("no-device metabolic energy: report {no_device} J, results.csv {base} J");
    assert!(base > 1.0 && ((no_device - base) / base).abs() < 1e-3, "{no_device} vs {base}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn emg_study_report_has_emg_against_activation() {
    let (out, html) = study("rajagopal_walk_emg.toml", "emg");
    assert!(html.contains("id=\"plot-emg_walk\""), "emg_walk figure missing");
    assert!(out.join("plots/emg_walk.svg").is_file());
    assert!(!html.contains("id=\"plot-metabolic_rate\""), "no metabolic figure for an effort study");
    let svg = std::fs::read_to_string(out.join("plots/emg_walk.svg")).unwrap();
    for m in ["soleus_r", "tibant_r", "glmed3_r"] {
        assert!(svg.contains(m), "{m} panel missing");
    }
    // emg_walk.csv: one row per frame of the motion, the map's 14 muscle columns, and the same
    // envelopes `sinew emg` writes at those times.
    let csv = std::fs::read_to_string(out.join("emg_walk.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(head.len(), 15, "{head:?}");
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 101);
    assert!((rows[0][0] - 0.5).abs() < 1e-9 && (rows[100][0] - 1.5).abs() < 1e-9);
    let motion = out.join("times.sto");
    let mut sto = format!("times\nversion=1\nnRows={}\nnColumns=2\ninDegrees=no\nendheader\ntime\tx\n", rows.len());
    for r in &rows {
        sto.push_str(&format!("{}\t0\n", r[0]));
    }
    std::fs::write(&motion, sto).unwrap();
    let anc = repo().join("testdata/opensim-models/Pipelines/Rajagopal/ExpData/emg_walk_raw.anc");
    let map = repo().join("examples/emg/rajagopal_walk_map.csv");
    let cli = out.join("cli");
    let (ok, _, err) = sinew(&[
        "emg",
        "--emg",
        anc.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
        "--recipe",
        "rajagopal",
        "--motion",
        motion.to_str().unwrap(),
        "--precision",
        "12",
        "--out",
        cli.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let t = sinew_model::io::table::Table::read(&cli.join("emg_walk_raw_envelopes_at_motion.sto")).unwrap();
    let mut worst = 0.0f64;
    for (k, h) in head.iter().enumerate().skip(1) {
        let ch = h.split(':').nth(1).unwrap();
        let j = t.labels.iter().position(|l| l == ch).unwrap_or_else(|| panic!("{ch} not in the CLI's envelopes"));
        for (i, r) in rows.iter().enumerate() {
            worst = worst.max((r[k] - t.columns[j][i]).abs());
        }
    }
    println!("emg_walk.csv vs sinew emg --motion: max |difference| {worst:e}");
    assert!(worst < 1e-9, "{worst}");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn plain_study_report_has_neither_figure() {
    let (out, html) = study("elbow_cable_grid.toml", "plain");
    assert!(!html.contains("id=\"plot-metabolic_rate\"") && !html.contains("id=\"plot-emg_"));
    assert!(!out.join("plots/metabolic_rate.svg").exists());
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn emg_map_naming_an_unknown_channel_fails_naming_file_and_channel() {
    let d = temp("bad");
    std::fs::create_dir_all(&d).unwrap();
    let ex = repo().join("examples/studies");
    let text = std::fs::read_to_string(ex.join("rajagopal_walk_emg.toml")).unwrap();
    // Paths made absolute (the study is moved), and a map with a channel the .anc lacks.
    let text = text.replace("\"../", &format!("\"{}/../", ex.display()));
    std::fs::write(d.join("map.csv"), "channel,muscles\nSOL,soleus_r\nXYZ9,tibant_r\n").unwrap();
    let text = text.replace(&format!("emg_map = \"{}/../emg/rajagopal_walk_map.csv\"", ex.display()), "emg_map = \"map.csv\"");
    assert!(text.contains("emg_map = \"map.csv\""));
    let file = d.join("bad.toml");
    std::fs::write(&file, &text).unwrap();
    let (ok, _, err) = sinew(&["study", file.to_str().unwrap(), "--out", d.join("out").to_str().unwrap()]);
    assert!(!ok && !err.contains("panicked"), "{err}");
    assert!(err.contains("bad.toml:") && err.contains("emg_walk_raw.anc") && err.contains("XYZ9"), "{err}");
    // emg without emg_map is a problem at its line too.
    let text2 = text.replace("emg_map = \"map.csv\"\n", "");
    std::fs::write(&file, &text2).unwrap();
    let (ok, _, err) = sinew(&["study", file.to_str().unwrap(), "--out", d.join("out").to_str().unwrap()]);
    assert!(!ok && err.contains("emg needs emg_map"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}
