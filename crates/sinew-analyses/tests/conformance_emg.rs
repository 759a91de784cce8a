//! EMG processing against SciPy: the Rajagopal walking trial's raw EMG (`emg_walk_raw.anc`,
//! testdata) processed by the seed-001 and Rajagopal recipes must equal
//! `scipy.signal.butter` + `filtfilt` (default padding) on the same data. The references in
//! `tests/data/emg/` were written by `scripts/make_emg_reference.py`.
//!
//! Tolerances:
//! - filter coefficients: 1e-14 relative to the largest coefficient (sinew reproduces NumPy's
//!   complex arithmetic; on this machine they are bit-identical);
//! - seed 001 (2nd-order filters): band-passed signal, envelopes and peaks 1e-9 in the file's unit
//!   (A/D counts, envelopes up to ~2000), peak-normalized envelopes 1e-12;
//! - Rajagopal recipe (band-pass `butter(6)`: a 12th-order polynomial filter): peak-normalized
//!   envelopes (the recipe's output) 1e-9; envelopes in counts 1e-9 relative to the channel's
//!   peak. The cause of the difference is SciPy's own initial state: `lfilter_zi` solves a
//!   12 x 12 system of condition number 1.4e8 with LAPACK, so SciPy's `zi` is only good to
//!   1.9e-10 (relative), and replacing it with the exact solution changes SciPy's band-passed
//!   signal by up to 1.7e-7 counts (measured with mpmath at 50 digits). sinew's `zi` (nalgebra
//!   LU) differs from LAPACK's by rounding of that size.

use sinew_analyses::emg::{process, read_signals, EmgRecipe, Normalization};
use sinew_model::math::butterworth::butter;
use std::path::{Path, PathBuf};

const CHANNELS: [&str; 10] = ["SOL", "GAS", "TA", "MH", "BF", "VL", "VM", "RF", "GMAX", "GMED"];

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/emg")
}

fn anc() -> PathBuf {
    sinew_model::reference::opensim_models().join("Pipelines/Rajagopal/ExpData/emg_walk_raw.anc")
}

struct Reference {
    rows: Vec<usize>,
    columns: Vec<Vec<f64>>,
    peaks: Vec<f64>,
}

fn read_reference(name: &str) -> Reference {
    let text = std::fs::read_to_string(data_dir().join(name)).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&head[2..], CHANNELS);
    let mut r = Reference { rows: vec![], columns: vec![vec![]; CHANNELS.len()], peaks: vec![] };
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        if f[0] == "peak" {
            r.peaks = f[2..].iter().map(|v| v.parse().unwrap()).collect();
            continue;
        }
        r.rows.push(f[0].parse().unwrap());
        for (j, v) in f[2..].iter().enumerate() {
            r.columns[j].push(v.parse().unwrap());
        }
    }
    assert_eq!(r.peaks.len(), CHANNELS.len());
    r
}

/// `(recipe, filter, "b"|"a")` → coefficients, from `coefficients.csv`.
fn coefficients() -> std::collections::BTreeMap<(String, String, String), Vec<f64>> {
    let text = std::fs::read_to_string(data_dir().join("coefficients.csv")).unwrap();
    let mut m = std::collections::BTreeMap::new();
    for l in text.lines().filter(|l| !l.starts_with('#')) {
        let f: Vec<&str> = l.split(',').collect();
        m.insert((f[0].to_string(), f[1].to_string(), f[2].to_string()), f[3..].iter().map(|v| v.parse().unwrap()).collect());
    }
    m
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs() / scale).fold(0.0, f64::max)
}

#[test]
fn butterworth_coefficients_equal_scipy() {
    let c = coefficients();
    let rate = 2000.0;
    let k = |r: &str, f: &str, x: &str| &c[&(r.to_string(), f.to_string(), x.to_string())];
    for name in EmgRecipe::NAMES {
        let r = EmgRecipe::named(name).unwrap();
        let bp = r.band_pass.unwrap();
        let lp = r.low_pass.unwrap();
        let tb = butter(bp.order, bp.band, rate).unwrap();
        let tl = butter(lp.order, lp.band, rate).unwrap();
        let e = [
            max_rel(&tb.b, k(name, "band", "b")),
            max_rel(&tb.a, k(name, "band", "a")),
            max_rel(&tl.b, k(name, "low", "b")),
            max_rel(&tl.a, k(name, "low", "a")),
        ];
        println!("{name}: coefficient differences (relative to the largest) band b {:.2e} a {:.2e}, low b {:.2e} a {:.2e}", e[0], e[1], e[2], e[3]);
        assert!(e.iter().all(|&x| x < 1e-14), "{name}: {e:?}");
    }
}

#[test]
fn seed001_band_pass_equals_scipy_filtfilt() {
    let s = read_signals(&anc()).unwrap().select(&["SOL".to_string()]).unwrap();
    let r = EmgRecipe::seed001();
    let bp = r.band_pass.unwrap();
    let y = butter(bp.order, bp.band, s.rate_hz).unwrap().filtfilt(&s.columns[0]).unwrap();
    let text = std::fs::read_to_string(data_dir().join("seed001_bandpassed_SOL.csv")).unwrap();
    let mut worst = 0.0f64;
    let mut n = 0;
    for l in text.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        let (row, v): (usize, f64) = (f[0].parse().unwrap(), f[2].parse().unwrap());
        worst = worst.max((y[row] - v).abs());
        n += 1;
    }
    println!("seed001 band-passed SOL: {n} samples, max |sinew - scipy| = {worst:.3e} counts");
    assert!(n > 400);
    assert!(worst < 1e-9, "{worst}");
}

/// `abs_tol`: envelopes and peaks in counts (None: relative to the peak, `rel_tol`);
/// `norm_tol`: peak-normalized envelopes.
fn check_recipe(name: &str, abs_tol: Option<f64>, rel_tol: f64, norm_tol: f64) {
    let signals = read_signals(&anc()).unwrap();
    assert_eq!(signals.rate_hz, 2000.0);
    let s = signals.select(&CHANNELS.map(String::from)).unwrap();
    let recipe = EmgRecipe::named(name).unwrap();
    let env = process(&s, &recipe, &Normalization::None).unwrap();
    let norm = process(&s, &recipe, &Normalization::Peak).unwrap();
    let r = read_reference(&format!("{name}_envelope.csv"));
    let (mut worst, mut worst_rel, mut worst_norm, mut worst_peak) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for j in 0..CHANNELS.len() {
        let peak = env.columns[j].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        worst_peak = worst_peak.max((peak - r.peaks[j]).abs());
        worst_rel = worst_rel.max((peak - r.peaks[j]).abs() / r.peaks[j]);
        for (k, &row) in r.rows.iter().enumerate() {
            let d = (env.columns[j][row] - r.columns[j][k]).abs();
            worst = worst.max(d);
            worst_rel = worst_rel.max(d / r.peaks[j]);
            worst_norm = worst_norm.max((norm.columns[j][row] - r.columns[j][k] / r.peaks[j]).abs());
            assert!(env.time_s[row] == s.time_s[row]);
        }
    }
    println!(
        "{name}: {} channels x {} samples: max |envelope - scipy| = {worst:.3e} counts ({worst_rel:.3e} of the peak), peaks {worst_peak:.3e}, peak-normalized {worst_norm:.3e}",
        CHANNELS.len(),
        r.rows.len()
    );
    match abs_tol {
        Some(tol) => assert!(worst < tol && worst_peak < tol, "{worst} {worst_peak}"),
        None => assert!(worst_rel < rel_tol, "{worst_rel}"),
    }
    assert!(worst_norm < norm_tol, "{worst_norm}");
}

#[test]
fn seed001_envelopes_equal_scipy() {
    check_recipe("seed001", Some(1e-9), 0.0, 1e-12);
}

#[test]
fn rajagopal_envelopes_equal_scipy() {
    check_recipe("rajagopal", None, 1e-9, 1e-9);
}
