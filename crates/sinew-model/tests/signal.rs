//! Agreement of sinew's data splines, motion filter and table I/O with OpenSim 4.6.
//!
//! * `tests/data/signal_reference.txt` holds OpenSim's numbers (written by
//!   `scripts/make_signal_reference.py`): `GCVSpline` values and derivatives at,
//!   between and just outside the knots, and `Storage::pad` + `lowpassIIR` output.
//! * The end-to-end and round-trip tests read the repository's `testdata/opensim-reference`;
//!   they fail when it is missing.
//!
//! Run with `--nocapture` to see the measured maxima.

use sinew_model::io::table::Table;
use sinew_model::math::data_spline::DataSpline;
use sinew_model::math::filter::{lowpass_iir, min_time_step, pad_odd, preprocess_like_opensim, resample, resample_step};
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------
// reference file

struct SplineCase {
    name: String,
    degree: usize,
    x: Vec<f64>,
    y: Vec<f64>,
    /// (t, [value, d1, d2, d3])
    evals: Vec<(f64, [f64; 4])>,
}

struct FilterCase {
    name: String,
    cutoff: f64,
    in_t: Vec<f64>,
    in_cols: Vec<(String, Vec<f64>)>,
    out_t: Vec<f64>,
    out_cols: Vec<(String, Vec<f64>)>,
}

fn nums(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|v| v.parse::<f64>().unwrap()).collect()
}

fn load_reference() -> (Vec<SplineCase>, Vec<FilterCase>) {
    // SINEW_SIGNAL_REFERENCE may point at another file of the same format (e.g.
    // a larger one made for a stress run).
    let path = match std::env::var_os("SINEW_SIGNAL_REFERENCE") {
        Some(p) => PathBuf::from(p),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/signal_reference.txt"),
    };
    let text = std::fs::read_to_string(&path).unwrap();
    let mut splines: Vec<SplineCase> = Vec::new();
    let mut filters: Vec<FilterCase> = Vec::new();
    let mut in_filter = false;
    for line in text.lines() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let (key, rest) = line.split_once(' ').unwrap_or((line, ""));
        match key {
            "spline" => {
                in_filter = false;
                let f: Vec<&str> = rest.split_whitespace().collect();
                splines.push(SplineCase { name: f[0].into(), degree: f[1].parse().unwrap(), x: vec![], y: vec![], evals: vec![] });
            }
            "x" => splines.last_mut().unwrap().x = nums(rest),
            "y" => splines.last_mut().unwrap().y = nums(rest),
            "eval" => {
                let v = nums(rest);
                splines.last_mut().unwrap().evals.push((v[0], [v[1], v[2], v[3], v[4]]));
            }
            "filter" => {
                in_filter = true;
                let f: Vec<&str> = rest.split_whitespace().collect();
                filters.push(FilterCase { name: f[0].into(), cutoff: f[1].parse().unwrap(), in_t: vec![], in_cols: vec![], out_t: vec![], out_cols: vec![] });
            }
            "end" => in_filter = false,
            "in_t" if in_filter => filters.last_mut().unwrap().in_t = nums(rest),
            "out_t" if in_filter => filters.last_mut().unwrap().out_t = nums(rest),
            k if in_filter && k.starts_with("in_") => {
                filters.last_mut().unwrap().in_cols.push((k[3..].into(), nums(rest)));
            }
            k if in_filter && k.starts_with("out_") => {
                filters.last_mut().unwrap().out_cols.push((k[4..].into(), nums(rest)));
            }
            k => panic!("unexpected key {k} in {}", path.display()),
        }
    }
    assert!(!splines.is_empty() && !filters.is_empty());
    (splines, filters)
}

/// max |a − b| / max |b| over a series (relative to the series' scale).
fn scaled_err(a: &[f64], b: &[f64]) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let abs = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    (abs, if scale > 0.0 { abs / scale } else { abs })
}

// ---------------------------------------------------------------------------
// splines

#[test]
fn gcvspline_matches_opensim() {
    let (splines, _) = load_reference();
    let mut worst = [0.0f64; 4];
    for case in &splines {
        let s = match case.degree {
            5 => DataSpline::natural_quintic(&case.x, &case.y).unwrap(),
            3 => DataSpline::natural_cubic(&case.x, &case.y).unwrap(),
            d => panic!("degree {d}"),
        };
        for (order, w) in worst.iter_mut().enumerate() {
            let ours: Vec<f64> = case.evals.iter().map(|(t, _)| s.eval(*t, order)).collect();
            let theirs: Vec<f64> = case.evals.iter().map(|(_, v)| v[order]).collect();
            let (abs, rel) = scaled_err(&ours, &theirs);
            println!("spline {:24} d{order}: max |diff| {abs:.3e}, relative to scale {rel:.3e}", case.name);
            *w = w.max(rel);
            assert!(rel <= 1e-12, "{} derivative {order}: relative error {rel:e}", case.name);
        }
    }
    println!("spline worst relative error by derivative order 0..3: {:.3e} {:.3e} {:.3e} {:.3e}", worst[0], worst[1], worst[2], worst[3]);
}

// ---------------------------------------------------------------------------
// filter

#[test]
fn pad_and_lowpass_match_opensim() {
    let (_, filters) = load_reference();
    for case in &filters {
        let cols: Vec<Vec<f64>> = case.in_cols.iter().map(|(_, c)| c.clone()).collect();
        let (t, out) = preprocess_like_opensim(&case.in_t, &cols, Some(case.cutoff)).unwrap();
        assert_eq!(t.len(), case.out_t.len(), "{}: row count", case.name);
        let (ta, _) = scaled_err(&t, &case.out_t);
        println!("filter {:22} time: max |diff| {ta:.3e}", case.name);
        assert!(ta <= 1e-14, "{}: time differs by {ta:e}", case.name);
        for ((label, theirs), ours) in case.out_cols.iter().zip(&out) {
            let (abs, rel) = scaled_err(ours, theirs);
            println!("filter {:22} {label:16}: max |diff| {abs:.3e}, relative to scale {rel:.3e}", case.name);
            assert!(rel <= 1e-12, "{} {label}: relative error {rel:e}", case.name);
        }

        // The same through the individual steps.
        let n = case.in_t.len();
        let mut tp = pad_odd(&case.in_t, n / 2);
        let mut cp: Vec<Vec<f64>> = cols.iter().map(|c| pad_odd(c, n / 2)).collect();
        let mut dt = min_time_step(&tp);
        if let Some(step) = resample_step(&tp) {
            let r = resample(&tp, &cp, step).unwrap();
            (dt, tp, cp) = (r.dt, r.time, r.columns);
        }
        assert_eq!(tp, t);
        for (c, o) in cp.iter_mut().zip(&out) {
            lowpass_iir(dt, case.cutoff, c);
            assert_eq!(c, o);
        }
    }
}

// ---------------------------------------------------------------------------
// the repository's OpenSim reference data (testdata/opensim-reference)

fn shared_reference() -> PathBuf {
    sinew_model::reference::opensim_reference()
}

/// AnalyzeTool's state pipeline on arm26: IK motion (degrees) → pad, resample,
/// 6 Hz filter → deg→rad for the rotational coordinates → natural quintic
/// spline, u = its derivative at the sample times. Compared with
/// `arm26_states_used.sto` (printed with 20 decimals).
#[test]
fn arm26_states_used_reproduced() {
    let root = shared_reference();
    let ik = Table::read(&root.join("arm26/arm26_InverseKinematics.mot")).unwrap();
    assert!(ik.in_degrees, "a version-0 .mot is read as degrees");
    let states = Table::read(&root.join("arm26/results/muscle_analysis/arm26_states_used.sto")).unwrap();

    let coords = ["r_shoulder_elev", "r_elbow_flex"];
    let cols: Vec<Vec<f64>> = coords.iter().map(|c| ik.column(c).unwrap().to_vec()).collect();
    let (t, filtered) = preprocess_like_opensim(&ik.time, &cols, Some(6.0)).unwrap();
    let (ta, _) = scaled_err(&t, &states.time);
    println!("states_used time: max |diff| {ta:.3e} ({} rows)", t.len());
    assert!(ta <= 1e-15);

    let deg = std::f64::consts::PI / 180.0;
    for ((name, col), joint) in coords.iter().zip(&filtered).zip(["r_shoulder", "r_elbow"]) {
        let q: Vec<f64> = col.iter().map(|v| v * deg).collect();
        let spline = DataSpline::natural_quintic(&t, &q).unwrap();
        let u: Vec<f64> = t.iter().map(|&ti| spline.eval(ti, 1)).collect();
        let q_ref = states.column(&format!("/jointset/{joint}/{name}/value")).unwrap();
        let u_ref = states.column(&format!("/jointset/{joint}/{name}/speed")).unwrap();
        let (qa, qr) = scaled_err(&q, q_ref);
        let (ua, ur) = scaled_err(&u, u_ref);
        println!("states_used {name:16} q: max |diff| {qa:.3e} (rel {qr:.3e});  u: max |diff| {ua:.3e} (rel {ur:.3e})");
        assert!(qr <= 1e-12 && ur <= 1e-12, "{name}: q {qr:e}, u {ur:e}");
    }
}

/// Reading and rewriting OpenSim result files reproduces them byte for byte
/// (legacy Storage layout, 8 and 20 decimals, with and without description).
#[test]
fn storage_files_round_trip() {
    let root = shared_reference();
    let dir = std::env::temp_dir().join(format!("sinew-signal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let files = [
        ("arm26/results/muscle_analysis/arm26_states_used.sto", 20),
        ("arm26/results/muscle_analysis/arm26_MuscleAnalysis_Length.sto", 20),
        ("arm26/results/id_tool/arm26_InverseDynamics.sto", 8),
        ("arm26/results/so_full_millard/arm26_StaticOptimization_activation.sto", 20),
    ];
    for (rel, precision) in files {
        let src = root.join(rel);
        let table = Table::read(&src).unwrap();
        let out = dir.join(src.file_name().unwrap());
        table.write_storage(&out, precision).unwrap();
        let a = std::fs::read_to_string(&src).unwrap();
        let b = std::fs::read_to_string(&out).unwrap();
        assert_eq!(a, b, "{rel} rewritten differently");
        // And the numbers survive a second read.
        let again = Table::read(&out).unwrap();
        assert_eq!(again.time, table.time);
        assert_eq!(again.columns, table.columns);
        assert_eq!(again.labels, table.labels);
        println!("round trip {rel}: identical ({} rows x {} columns)", table.time.len(), table.labels.len());
    }
    std::fs::remove_dir_all(&dir).ok();
}
