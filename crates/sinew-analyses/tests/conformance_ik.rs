//! Marker inverse kinematics against OpenSim 4.6's InverseKinematicsTool on the pipelines' IK
//! setups (gait2354, gait2392, Hamner running, Leg39 swing). References are written by
//! `scripts/make_ik_reference.py` into `tests/data/ik/` (cases in `cases.tsv`):
//! OpenSim at accuracy 1e-12 (`converged`), at 1e-8 (`tight`) and at the setup's own accuracy.
//!
//! Tolerances:
//! - against OpenSim converged: coordinates within 1e-5 rad (or m), per-frame marker RMS error
//!   within 1e-7 m (the tolerances); total squared and max marker errors within 1e-6
//!   (m^2, m) and model marker locations within 1e-5 m (sinew's: along gait2354's flat
//!   lumbar_rotation direction the two optima differ by 2e-6 rad while their goal values agree
//!   to 1e-17, which moves the worst marker by 1e-7 m);
//! - against OpenSim at 1e-8: every coordinate within 1e-5 of OpenSim's, and every per-frame
//!   marker RMS error within 1e-7 m of OpenSim's, each beyond the distance OpenSim itself still
//!   travels between 1e-8 and 1e-12 (its LBFGS stops early along flat directions: leg39's knee
//!   moves 8e-5 rad, its RMS 2.6e-7 m);
//! - at the setup's own accuracy: within 0.2 (degrees or m, file units) RMS per column of OpenSim's
//!   own-accuracy motion (OpenSim's testInverseKinematics tolerance), where OpenSim's own run is
//!   itself within 0.2 of its converged answer; otherwise of OpenSim converged (and the gap
//!   OpenSim's own run leaves is printed).

use sinew_analyses::ik::tool::{run_inverse_kinematics, IkRun, IkSettings};
use sinew_analyses::setup::ToolSetup;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_model::io::trc::MarkerTrajectories;
use sinew_model::reference::{opensim_models, repo_root};
use sinew_model::{Model, MotionType};
use std::path::PathBuf;

fn data() -> PathBuf {
    repo_root().join("crates/sinew-analyses/tests/data/ik")
}

struct Case {
    name: String,
    setup: PathBuf,
    model: PathBuf,
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(data().join("cases.tsv")).expect("tests/data/ik/cases.tsv");
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Case { name: f[0].into(), setup: opensim_models().join(f[1]), model: opensim_models().join(f[2]) }
        })
        .collect()
}

fn solve(case: &Case, accuracy: Option<f64>) -> (Model, IkRun) {
    let ToolSetup::InverseKinematics(s) = ToolSetup::read(&case.setup).unwrap() else { panic!("{}: not an IK setup", case.setup.display()) };
    let model = load_osim(&case.model).unwrap();
    let markers = MarkerTrajectories::read(s.marker_file.as_ref().unwrap()).unwrap();
    let settings = IkSettings {
        tasks: s.tasks.clone(),
        accuracy: accuracy.unwrap_or(s.accuracy),
        constraint_weight: s.constraint_weight,
        time_range_s: s.time_range_s,
        report_marker_locations: true,
        setup_file: Some(s.file.clone()),
    };
    let run = run_inverse_kinematics(&model, &markers, None, &settings).unwrap();
    (model, run)
}

/// Reference rows matched to our frames: (our frame, reference row).
fn matched(run: &IkRun, r: &Table) -> Vec<(usize, usize)> {
    let out: Vec<(usize, usize)> = r
        .time
        .iter()
        .enumerate()
        .map(|(ri, &t)| {
            let f = run.time_s.iter().position(|x| (x - t).abs() < 1e-6).unwrap_or_else(|| panic!("no frame at reference time {t}"));
            (f, ri)
        })
        .collect();
    assert!(!out.is_empty());
    out
}

/// Reference motion in rad/m: [column][row], in model coordinate order.
fn motion_si(model: &Model, r: &Table) -> Vec<Vec<f64>> {
    model
        .coordinates
        .iter()
        .map(|c| {
            let col = r.column(&c.name).unwrap_or_else(|| panic!("reference has no column {}", c.name));
            let k = if r.in_degrees && c.motion_type == MotionType::Rotational { std::f64::consts::PI / 180.0 } else { 1.0 };
            col.iter().map(|v| v * k).collect()
        })
        .collect()
}

fn read(case: &str, run: &str, kind: &str) -> Table {
    Table::read(&data().join(format!("{case}_{run}{kind}"))).unwrap()
}

#[test]
fn ik_matches_opensim_converged_and_at_1e8() {
    let mut failures = Vec::new();
    for case in cases() {
        let (model, run) = solve(&case, Some(1e-10));
        let conv = read(&case.name, "converged", ".mot");
        let tight = read(&case.name, "tight", ".mot");
        let (qc, qt) = (motion_si(&model, &conv), motion_si(&model, &tight));
        let (mut dq_conv, mut dq_tight_excess, mut gap_1e8, mut dq_tight_raw) = ((0.0f64, String::new()), 0.0f64, 0.0f64, 0.0f64);
        assert_eq!(conv.time.len(), tight.time.len());
        for (f, ri) in matched(&run, &conv) {
            for k in 0..model.nq() {
                let d = (run.q[f][k] - qc[k][ri]).abs();
                if d > dq_conv.0 {
                    dq_conv = (d, format!("{} at t = {}", model.coordinates[k].name, run.time_s[f]));
                }
                let gap = (qt[k][ri] - qc[k][ri]).abs();
                gap_1e8 = gap_1e8.max(gap);
                dq_tight_excess = dq_tight_excess.max((run.q[f][k] - qt[k][ri]).abs() - gap);
                dq_tight_raw = dq_tight_raw.max((run.q[f][k] - qt[k][ri]).abs());
            }
        }
        let ec = read(&case.name, "converged", "_ik_marker_errors.sto");
        let et = read(&case.name, "tight", "_ik_marker_errors.sto");
        let (rms_c, rms_t) = (ec.column("marker_error_RMS").unwrap(), et.column("marker_error_RMS").unwrap());
        let (tot_c, max_c) = (ec.column("total_squared_error").unwrap(), ec.column("marker_error_max").unwrap());
        let (mut d_rms_conv, mut d_other, mut rms_excess_tight, mut rms_gap, mut rms_tight_raw) = (0.0f64, 0.0f64, f64::NEG_INFINITY, 0.0f64, 0.0f64);
        for (f, ri) in matched(&run, &ec) {
            let e = run.marker_errors[f];
            d_rms_conv = d_rms_conv.max((e[1] - rms_c[ri]).abs());
            d_other = d_other.max((e[0] - tot_c[ri]).abs()).max((e[2] - max_c[ri]).abs());
            let gap = (rms_t[ri] - rms_c[ri]).abs();
            rms_gap = rms_gap.max(gap);
            rms_excess_tight = rms_excess_tight.max((e[1] - rms_t[ri]).abs() - gap);
            rms_tight_raw = rms_tight_raw.max((e[1] - rms_t[ri]).abs());
        }
        // Model marker locations (OpenSim converged).
        let loc = read(&case.name, "converged", "_ik_model_marker_locations.sto");
        let mut d_loc = 0.0f64;
        for (f, ri) in matched(&run, &loc) {
            for (m, name) in run.marker_names.iter().enumerate() {
                for (a, ax) in ["_tx", "_ty", "_tz"].iter().enumerate() {
                    let col = loc.column(&format!("{name}{ax}")).unwrap_or_else(|| panic!("no column {name}{ax}"));
                    d_loc = d_loc.max((run.marker_locations_m[f][m][a] - col[ri]).abs());
                }
            }
        }
        println!(
            "{:9} {} frames, {} markers: vs OpenSim 1e-12: max |dq| {:.2e} ({}), max |d RMS| {:.2e} m, total/max {:.2e}, locations {:.2e} m; \
             vs OpenSim 1e-8: max |dq| {:.2e}, max |d RMS| {:.2e} m; OpenSim's own gap to 1e-12 {:.2e} (RMS {:.2e} m), our excess over it {:.2e} (RMS {:.2e} m)",
            case.name,
            run.time_s.len(),
            run.marker_names.len(),
            dq_conv.0,
            dq_conv.1,
            d_rms_conv,
            d_other,
            d_loc,
            dq_tight_raw,
            rms_tight_raw,
            gap_1e8,
            rms_gap,
            dq_tight_excess,
            rms_excess_tight
        );
        if dq_conv.0 > 1e-5 {
            failures.push(format!("{}: coordinates {:.2e} from OpenSim converged ({})", case.name, dq_conv.0, dq_conv.1));
        }
        if d_rms_conv > 1e-7 || d_other > 1e-6 {
            failures.push(format!("{}: marker errors {:.2e} / {:.2e} from OpenSim converged", case.name, d_rms_conv, d_other));
        }
        if d_loc > 1e-5 {
            failures.push(format!("{}: marker locations {d_loc:.2e} m from OpenSim converged", case.name));
        }
        if dq_tight_excess > 1e-5 {
            failures.push(format!("{}: coordinates {dq_tight_excess:.2e} beyond OpenSim 1e-8's own gap", case.name));
        }
        if rms_excess_tight > 1e-7 {
            failures.push(format!("{}: marker RMS {rms_excess_tight:.2e} m from OpenSim at 1e-8 beyond its own gap", case.name));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// RMS over matched rows of (ours - reference) per coordinate, in file units (deg or m).
fn rms_per_column(model: &Model, run: &IkRun, r: &Table) -> Vec<(f64, String)> {
    let q = motion_si(model, r);
    let rows = matched(run, r);
    model
        .coordinates
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let scale = if c.motion_type == MotionType::Rotational { 180.0 / std::f64::consts::PI } else { 1.0 };
            let s: f64 = rows.iter().map(|&(f, ri)| ((run.q[f][k] - q[k][ri]) * scale).powi(2)).sum();
            ((s / rows.len() as f64).sqrt(), c.name.clone())
        })
        .collect()
}

#[test]
fn ik_at_the_setups_own_accuracy_within_opensims_test_tolerance() {
    let mut failures = Vec::new();
    for case in cases() {
        let (model, run) = solve(&case, None);
        let own = read(&case.name, "own", ".mot");
        let conv = read(&case.name, "converged", ".mot");
        let worst = |v: Vec<(f64, String)>| v.into_iter().fold((0.0, String::new()), |a, b| if b.0 > a.0 { b } else { a });
        // How far OpenSim's own-accuracy run is from its converged answer.
        let conv_si = motion_si(&model, &conv);
        let own_si = motion_si(&model, &own);
        let mut own_gap = (0.0f64, String::new());
        for (k, c) in model.coordinates.iter().enumerate() {
            let scale = if c.motion_type == MotionType::Rotational { 180.0 / std::f64::consts::PI } else { 1.0 };
            let s: f64 = own_si[k].iter().zip(&conv_si[k]).map(|(a, b)| ((a - b) * scale).powi(2)).sum();
            let r = (s / own.time.len() as f64).sqrt();
            if r > own_gap.0 {
                own_gap = (r, c.name.clone());
            }
        }
        let vs_own = worst(rms_per_column(&model, &run, &own));
        let vs_conv = worst(rms_per_column(&model, &run, &conv));
        println!(
            "{:9} own accuracy: RMS per column vs OpenSim own {:.3e} ({}), vs OpenSim converged {:.3e} ({}); OpenSim own vs converged {:.3e} ({})",
            case.name, vs_own.0, vs_own.1, vs_conv.0, vs_conv.1, own_gap.0, own_gap.1
        );
        let (against, value) = if own_gap.0 <= 0.2 { ("own", vs_own) } else { ("converged", vs_conv) };
        if value.0 > 0.2 {
            failures.push(format!("{}: {} RMS {:.3} vs OpenSim {against}", case.name, value.1, value.0));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
