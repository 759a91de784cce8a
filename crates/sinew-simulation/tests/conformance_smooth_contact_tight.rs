//! The smooth-contact bouncing block (two SmoothSphereHalfSpaceForces: the heel lands at about
//! 0.22 s, a block corner at about 0.455 s) over its whole 1 s fall, sinew against OpenSim 4.6's
//! Manager (Runge-Kutta-Merson) at accuracies 1e-9 to 1e-12:
//! `tests/data/smooth_contact_tight/smooth_contact_<acc>_states.sto`, written by
//! `scripts/make_smooth_contact_tight_reference.py` (model
//! `tests/data/forward_sim/smooth_contact.osim`). Differences are relative to the state's range
//! in OpenSim's 1e-12 run (ranges below 1e-3 count as 1e-3), maxima over the report times.
//!
//! What the runs show (printed): the friction law has a kink (Simbody's `min(vrel, 1)`: the
//! slope of the friction coefficient jumps where the slip speed crosses the transition
//! velocity), and the corner's impact crosses it at t = 0.4549762 s (without the `min`, an
//! experiment not kept, sinew at 1e-11 passes that time; with the transition velocity 30 %
//! higher or lower too). There OpenSim at 1e-11
//! fails with a step-size underflow, and so does sinew at 1e-11 and 1e-12, at the same time
//! (to 1e-8 s); OpenSim at 1e-12 gets past it, and OpenSim at 1e-10 fails later, at 0.7698 s.
//! Past the kink each run lands where its own step sequence put it: OpenSim's 1e-10 and 1e-12
//! runs part by 7e-4 of a range, so no single converged trajectory exists to compare with.
//! Asserted (tolerance 1e-6 of range):
//! - before the corner's impact (t < 0.455 s), sinew at each accuracy against OpenSim at the
//!   same accuracy and against OpenSim at 1e-12;
//! - sinew at 1e-11 fails at OpenSim's 1e-11 failure time (within 1e-6 s);
//! - past the impact, through 0.76 s (the end of OpenSim's 1e-10 run), sinew at 1e-10 against
//!   OpenSim at 1e-10: the same crossing of the kink, then the same trajectory.
//!
//! Not met: at 1e-9 sinew crosses the kink differently from OpenSim at 1e-9 (sinew lands on
//! report times with shortened steps, Simbody interpolates), 1.6e-3 of a range after 0.455 s,
//! the size of OpenSim's own 1e-10 vs 1e-12 difference there.

use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_simulation::{IntegratorOptions, RungeKuttaMerson, SimError, Simulator};
use std::path::Path;

const ACCS: [&str; 4] = ["1e-09", "1e-10", "1e-11", "1e-12"];

fn table(acc: &str) -> Table {
    Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/data/smooth_contact_tight/smooth_contact_{acc}_states.sto"))).unwrap()
}

/// States of a run at the report times (sinew's order: `state_names`), until it ends or fails.
struct Traj {
    time: Vec<f64>,
    y: Vec<Vec<f64>>,
    failed_at: Option<f64>,
}

fn opensim(sim: &Simulator, acc: &str) -> Traj {
    let t = table(acc);
    let cols: Vec<&[f64]> = sim.state_names().iter().map(|n| t.column(n).unwrap_or_else(|| panic!("{acc}: no {n}"))).collect();
    let y = (0..t.time.len()).map(|r| cols.iter().map(|c| c[r]).collect()).collect();
    // The script writes `failed_at_s=<t>` into the header of a run Simbody could not finish.
    let failed_at = t.header.iter().find_map(|l| l.strip_prefix("failed_at_s=")).map(|v| v.parse().unwrap());
    Traj { time: t.time.clone(), y, failed_at }
}

fn sinew(sim: &Simulator, acc: f64, times: &[f64]) -> Traj {
    let t0 = table("1e-12");
    let mut y = sim.state_from_table(&t0, 0, "smooth_contact_1e-12_states.sto").unwrap();
    let mut data = sim.data();
    let controls = sim.zero_controls();
    let mut integ = RungeKuttaMerson::new(sim, IntegratorOptions { accuracy: acc, ..Default::default() }).unwrap();
    let mut t = 0.0;
    let named = |y: &[f64]| sim.state_name_index().iter().map(|&i| y[i]).collect::<Vec<f64>>();
    let mut out = Traj { time: vec![0.0], y: vec![named(&y)], failed_at: None };
    for &tr in &times[1..] {
        match integ.step_to(sim, &mut data, &controls, &mut t, &mut y, tr, |_| {}) {
            Ok(()) => {
                out.time.push(tr);
                out.y.push(named(&y));
            }
            Err(SimError::StepFailed { time_s, .. }) => {
                out.failed_at = Some(time_s);
                break;
            }
            Err(e) => panic!("{e}"),
        }
    }
    out
}

/// Max difference / range of `a` against `b` over report times in `[lo, hi)`.
fn diff(a: &Traj, b: &Traj, range: &[f64], lo: f64, hi: f64) -> Option<f64> {
    let mut w: Option<f64> = None;
    for (k, &t) in a.time.iter().enumerate() {
        if t < lo - 1e-9 || t >= hi - 1e-9 || k >= b.time.len() {
            continue;
        }
        let d = a.y[k].iter().zip(&b.y[k]).zip(range).map(|((x, y), r)| (x - y).abs() / r).fold(0.0f64, f64::max);
        w = Some(w.map_or(d, |v: f64| v.max(d)));
    }
    w
}

fn fmt(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.1e}")).unwrap_or_else(|| "-".into())
}

#[test]
fn smooth_contact_whole_run_against_opensim_at_tight_accuracy() {
    let sim = Simulator::new(load_osim(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/forward_sim/smooth_contact.osim")).unwrap()).unwrap();
    let os: Vec<Traj> = ACCS.iter().map(|a| opensim(&sim, a)).collect();
    let tight = &os[3];
    let range: Vec<f64> = (0..sim.state_names().len())
        .map(|j| {
            let (lo, hi) = tight.y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y[j]), b.max(y[j])));
            (hi - lo).max(1e-3)
        })
        .collect();
    let sw: Vec<Traj> = ACCS.iter().map(|a| sinew(&sim, a.parse().unwrap(), &tight.time)).collect();
    // Over time, every 0.02 s: the runs part after the corner's impact (0.455 s).
    let pairs: [(&str, &Traj, &Traj); 6] = [
        ("OpenSim 1e-9 vs 1e-10", &os[0], &os[1]),
        ("OpenSim 1e-10 vs 1e-12", &os[1], &os[3]),
        ("sinew 1e-9 vs sinew 1e-10", &sw[0], &sw[1]),
        ("sinew 1e-9 vs OpenSim 1e-9", &sw[0], &os[0]),
        ("sinew 1e-10 vs OpenSim 1e-10", &sw[1], &os[1]),
        ("sinew 1e-10 vs OpenSim 1e-12", &sw[1], &os[3]),
    ];
    for (label, a, b) in pairs {
        let row: Vec<String> = (22..50).map(|k| k as f64 * 0.02).map(|t| format!("{t:.2}:{}", fmt(diff(a, b, &range, t - 0.015, t + 0.005)))).collect();
        println!("{label}: {}", row.join(" "));
    }
    let windows = [(0.0, 0.455), (0.455, 0.76), (0.76, 1.001)];
    for (i, a) in ACCS.iter().enumerate() {
        println!(
            "OpenSim {a}: {} report times{}; sinew {a}: {}",
            os[i].time.len(),
            os[i].failed_at.map(|t| format!(" (fails after {t} s)")).unwrap_or_default(),
            sw[i].failed_at.map(|t| format!("fails at {t} s")).unwrap_or_else(|| "whole run".into())
        );
    }
    let same = |i: usize, lo: f64, hi: f64| diff(&sw[i], &os[i], &range, lo, hi).unwrap();
    for (lo, hi) in windows {
        println!("window [{lo}, {hi}) s, max difference / range:");
        for (i, a) in ACCS.iter().enumerate() {
            let row: Vec<String> = ACCS.iter().enumerate().map(|(j, b)| format!("OpenSim {b} {}", fmt(diff(&sw[i], &os[j], &range, lo, hi)))).collect();
            println!("  OpenSim {a} vs OpenSim 1e-12 {} | sinew {a} vs {}", fmt(diff(&os[i], tight, &range, lo, hi)), row.join(", "));
        }
        let row: Vec<String> = ACCS.iter().enumerate().map(|(j, b)| format!("sinew {b} {}", fmt(diff(&sw[j], &sw[3], &range, lo, hi)))).collect();
        println!("  sinew vs sinew 1e-12: {}", row.join(", "));
    }
    for (i, a) in ACCS.iter().enumerate() {
        let (d, d12) = (same(i, 0.0, 0.455), diff(&sw[i], tight, &range, 0.0, 0.455).unwrap());
        assert!(d < 1e-6 && d12 < 1e-6, "before the corner's impact sinew at {a} differs from OpenSim at {a} by {d:e}, at 1e-12 by {d12:e}");
    }
    let (os11, sw11) = (os[2].failed_at.expect("OpenSim's 1e-11 run fails"), sw[2].failed_at.expect("sinew at 1e-11 should fail at the kink"));
    println!("failure at 1e-11: OpenSim {os11} s, sinew {sw11} s");
    assert!((os11 - sw11).abs() < 1e-6, "sinew at 1e-11 fails at {sw11} s, OpenSim at {os11} s");
    let end10 = *os[1].time.last().unwrap();
    assert!(end10 > 0.75, "OpenSim's 1e-10 run should reach 0.75 s");
    let d = same(1, 0.455, end10 + 0.001);
    println!("sinew 1e-10 vs OpenSim 1e-10 from 0.455 s to {end10} s: {d:.2e}");
    assert!(d < 1e-6, "past the corner's impact sinew at 1e-10 differs from OpenSim at 1e-10 by {d:e} of range");
}
