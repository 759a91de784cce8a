//! Seed 003's equivalent-force prediction of the ground reaction in single support, on the
//! Hamner running trial (`testdata/opensim-models/Pipelines/Hamner`: the registered model, its
//! IK motion filtered at RRA's 15 Hz, RRA's window 0.7-1.6 s). The measured GRF
//! (`subject02_running_grf.mot`) is the check:
//! - in frames where the measured data show single support and the prediction picks the same
//!   foot, the predicted vertical force correlates with the measured one (> 0.9) and its peak is
//!   within 25 % of the measured peak; RMS and peak differences per axis are printed;
//! - the stance rule (contact-point height) agrees with the measured contact in most frames;
//! - with the predicted force applied (and no GRF) the hybrid loop, every coordinate
//!   prescribed, recruits pelvis residuals of ~0 in the stance frames (1e-9 of body weight).
//!
//! No generated reference: the data are the pipeline's measured GRF.

use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::SoSettings;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_model::math::spatial::Vec3;
use sinew_simulation::hybrid::contact::{parse_ground, Ground};
use sinew_simulation::hybrid::equivalent_force::{equivalent_ground_force, EquivalentGround};
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridSpec, Recruitment};
use std::path::Path;

const TOML: &str = r#"
ground = "equivalent_force"
[equivalent_force]
feet = ["calcn_r", "calcn_l"]
# heel and forefoot (metatarsal heads) of each calcaneus
contact_points_m = [[[0.0, -0.01, 0.0], [0.17, -0.01, 0.0]], [[0.0, -0.01, 0.0], [0.17, -0.01, 0.0]]]
stance_height_m = 0.035
"#;

/// The hybrid loop on `model` plus the predicted ground force (no GRF, every coordinate
/// prescribed, reserves of 1 N or N m): per report time, its motion sample index and the largest
/// |pelvis reserve| (N or N m).
fn pelvis_residuals(model: &sinew_model::Model, prepared: &PreparedMotion, g: &EquivalentGround, t0: f64, t1: f64) -> Vec<(usize, f64)> {
    let mut with_force = model.clone();
    g.add_to_model(&mut with_force).unwrap();
    let hm = HybridModel::new(with_force);
    let spec = HybridSpec {
        free: vec![],
        so: SoSettings { reserve_optimal_force: Some(1.0), ..Default::default() },
        recruitment: Recruitment::OpenSimEffort,
        method: OdeMethod::Merson { accuracy: 1e-6, max_step_s: None },
        t_initial_s: t0,
        t_final_s: t1,
        report_interval_s: None,
    };
    let h = run_hybrid(&hm, Some(prepared), &spec, &Device::default(), &sinew_simulation::Controls::zero(0), None).unwrap();
    let pelvis: Vec<usize> = g
        .root_coords
        .iter()
        .map(|&c| {
            let name = format!("reserve_{}", model.coordinates[c].name);
            h.actuator_names.iter().position(|n| *n == name).unwrap_or_else(|| panic!("no {name} in {:?}", h.actuator_names))
        })
        .collect();
    h.time_s
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let i = g.time_s.iter().position(|x| (x - t).abs() < 1e-12).expect("report time is a motion sample");
            (i, pelvis.iter().map(|&j| h.activation[k][j].abs()).fold(0.0, f64::max))
        })
        .collect()
}

fn interp(t: &[f64], y: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|v| *v <= x).clamp(1, t.len() - 1);
    let (t0, t1) = (t[k - 1], t[k]);
    y[k - 1] + (y[k] - y[k - 1]) * (x - t0) / (t1 - t0)
}

#[test]
fn hamner_running_equivalent_force_matches_measured_grf_in_single_support() {
    let dir = sinew_model::reference::opensim_models().join("Pipelines/Hamner");
    let model = load_osim(&dir.join("outputReference/subject02_registered.osim")).unwrap();
    let mpath = dir.join("outputReference/ResultsIK/subject02_running_ik.mot");
    let table = Table::read(&mpath).unwrap();
    let mapped = map_table_with(&model, &table, &mpath, true).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, Some(15.0), MissingCoordinate::Zero, &mpath).unwrap();
    let Some(Ground::EquivalentForce(settings)) = parse_ground(TOML, Path::new("hamner_ground.toml"), &model).unwrap() else { panic!("equivalent force") };
    let g = equivalent_ground_force(&model, &prepared, &settings).unwrap();
    let grf = Table::read(&dir.join("subject02_running_grf.mot")).unwrap();
    let col = |l: &str| grf.column(l).unwrap_or_else(|| panic!("GRF column {l}"));
    let labels = [["ground_force_vx", "ground_force_vy", "ground_force_vz"], ["1_ground_force_vx", "1_ground_force_vy", "1_ground_force_vz"]];
    let cop_labels = [["ground_force_px", "ground_force_pz"], ["1_ground_force_px", "1_ground_force_pz"]];
    let weight_n = model.bodies.iter().map(|b| b.mass_kg).sum::<f64>() * 9.80665;
    let (t0, t1) = (0.7, 1.6);
    let (mut pred, mut meas) = (Vec::new(), Vec::new());
    let (mut agree, mut total, mut single) = (0, 0, 0);
    let (mut cop_err, mut cop_ss, mut n_cop) = (0.0f64, 0.0f64, 0);
    for (i, &t) in g.time_s.iter().enumerate() {
        if t < t0 - 1e-9 || t > t1 + 1e-9 {
            continue;
        }
        total += 1;
        let vy = [interp(&grf.time, col(labels[0][1]), t), interp(&grf.time, col(labels[1][1]), t)];
        let measured_stance = match (vy[0] > 50.0, vy[1] > 50.0) {
            (true, false) => Some(0),
            (false, true) => Some(1),
            (false, false) => None,
            _ => Some(9),
        };
        if measured_stance == g.stance[i] {
            agree += 1;
        }
        if let (Some(k), Some(m)) = (g.stance[i], measured_stance) {
            if k == m {
                single += 1;
                let mf: [f64; 3] = std::array::from_fn(|d| interp(&grf.time, col(labels[k][d]), t));
                pred.push([g.force_n[i].x, g.force_n[i].y, g.force_n[i].z]);
                meas.push(mf);
                if mf[1] > 0.5 * weight_n {
                    let px = interp(&grf.time, col(cop_labels[k][0]), t);
                    let pz = interp(&grf.time, col(cop_labels[k][1]), t);
                    let d2 = (g.cop_m[i].x - px).powi(2) + (g.cop_m[i].z - pz).powi(2);
                    cop_err = cop_err.max(d2.sqrt());
                    cop_ss += d2;
                    n_cop += 1;
                }
            }
        }
        println!(
            "t {t:.3} heights [{:.3}, {:.3}] stance pred {:?} meas {:?}: Fy pred {:.0} meas [{:.0}, {:.0}] cop {:.3} {:.3} M {:.1?}",
            g.foot_height_m[i][0],
            g.foot_height_m[i][1],
            g.stance[i],
            measured_stance,
            g.force_n[i].y,
            vy[0],
            vy[1],
            g.cop_m[i].x,
            g.cop_m[i].z,
            g.torque_nm[i]
        );
    }
    assert!(single >= 15, "too few single-support frames: {single}");
    let mut stats = Vec::new();
    for d in 0..3 {
        let n = pred.len() as f64;
        let rms = (pred.iter().zip(&meas).map(|(p, m)| (p[d] - m[d]).powi(2)).sum::<f64>() / n).sqrt();
        let peak_diff = pred.iter().zip(&meas).map(|(p, m)| (p[d] - m[d]).abs()).fold(0.0, f64::max);
        let (mp, mm) = (pred.iter().map(|p| p[d]).sum::<f64>() / n, meas.iter().map(|m| m[d]).sum::<f64>() / n);
        let cov: f64 = pred.iter().zip(&meas).map(|(p, m)| (p[d] - mp) * (m[d] - mm)).sum();
        let sp = pred.iter().map(|p| (p[d] - mp).powi(2)).sum::<f64>().sqrt();
        let sm = meas.iter().map(|m| (m[d] - mm).powi(2)).sum::<f64>().sqrt();
        stats.push((rms, peak_diff, cov / (sp * sm)));
    }
    let peak = |v: &Vec<[f64; 3]>| v.iter().map(|p| p[1]).fold(0.0, f64::max);
    let (pp, pm) = (peak(&pred), peak(&meas));
    let double = g.time_s.iter().zip(&g.contact).filter(|(t, c)| **t >= t0 - 1e-9 && **t <= t1 + 1e-9 && c.iter().all(|x| *x)).count();
    println!("Hamner running {t0}-{t1} s: {total} frames, stance rule agrees with the measured contact in {agree}; {single} single-support frames compared (body weight {weight_n:.0} N); {double} frames with both feet below the threshold (split)");
    for (d, (rms, pk, r)) in stats.iter().enumerate() {
        println!("  F{}: RMS diff {rms:.1} N, peak |diff| {pk:.1} N, correlation {r:.4}", ["x", "y", "z"][d]);
    }
    println!(
        "  peak vertical: predicted {pp:.0} N, measured {pm:.0} N; centre-of-pressure distance (Fy > BW/2, {n_cop} frames) RMS {:.3} m, max {cop_err:.3} m",
        (cop_ss / n_cop as f64).sqrt()
    );
    assert!(stats[1].2 > 0.9, "vertical force correlation {}", stats[1].2);
    assert!((pp - pm).abs() < 0.25 * pm, "peak vertical force {pp} vs measured {pm}");
    assert!(agree as f64 >= 0.8 * total as f64, "stance rule agrees in {agree} of {total} frames");

    // The predicted force in the hybrid loop: pelvis residuals ~0 in the stance frames.
    let (mut worst_stance, mut worst_flight, mut n_stance) = (0.0f64, 0.0f64, 0);
    for (i, r) in pelvis_residuals(&model, &prepared, &g, t0, t1) {
        if g.stance[i].is_some() {
            worst_stance = worst_stance.max(r);
            n_stance += 1;
        } else {
            worst_flight = worst_flight.max(r);
        }
    }
    println!("  hybrid, all prescribed, no GRF, predicted force: max pelvis residual {worst_stance:.2e} (N or N m) in {n_stance} stance frames; {worst_flight:.1} in flight (no force there)");
    assert!(n_stance >= single);
    assert!(worst_stance <= 1e-9 * weight_n, "{worst_stance}");
}

/// Double support split by the smooth transition (issue 14), on walking, where double support is
/// long: gait2354's walk1 (testdata Pipelines/Gait2354_Simbody: subject01_simbody.osim, its IK
/// filtered at 6 Hz) against the measured GRF (`subject01_walk1_grf.mot`: the first force on
/// calcn_r, the second on calcn_l). The contact timing is a schedule read from the measured
/// vertical forces (> 20 N), so the comparison is of the predicted forces, not of a stance
/// threshold (the IK feet hover up to a few cm in swing). Printed: per foot, the vertical force's
/// correlation and RMS difference with the measured one over all contact frames and over the
/// double-support frames. Asserted: vertical correlation > 0.9 per foot over the contact frames,
/// the feet's forces sum to the whole-body one and their shares to 1, and with the predicted
/// forces (no GRF) the hybrid loop's pelvis residuals stay below 1e-9 body weight in every
/// contact frame, double support included (the split keeps the whole-body wrench).
type FootSeries = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

#[test]
fn walking_double_support_is_split_between_the_feet() {
    let dir = sinew_model::reference::opensim_models().join("Pipelines/Gait2354_Simbody");
    let model = load_osim(&dir.join("OutputReference/subject01_simbody.osim")).unwrap();
    let mpath = dir.join("subject01_walk1_ik.mot");
    let table = Table::read(&mpath).unwrap();
    let mapped = map_table_with(&model, &table, &mpath, true).unwrap();
    let prepared = PreparedMotion::new(&model, &mapped, Some(6.0), MissingCoordinate::Zero, &mpath).unwrap();
    let grf = Table::read(&dir.join("subject01_walk1_grf.mot")).unwrap();
    let col = |l: &str| grf.column(l).unwrap_or_else(|| panic!("GRF column {l}"));
    let vy = [col("ground_force_vy"), col("1_ground_force_vy")];
    let plate_y = col("ground_force_py")[0];
    // The contact schedule from the measured vertical forces.
    // The IK's own rows (the prepared motion is padded for the filter).
    let (t0, t1) = (table.time[0], *table.time.last().unwrap());
    let mut schedule = String::new();
    for (k, foot) in ["calcn_r", "calcn_l"].iter().enumerate() {
        let mut start: Option<f64> = None;
        for (i, &t) in grf.time.iter().enumerate() {
            let on = vy[k][i] > 20.0 && t >= t0 && t <= t1;
            match (on, start) {
                (true, None) => start = Some(t),
                (false, Some(s)) => {
                    schedule += &format!("{{ start_s = {s}, end_s = {}, foot = \"{foot}\" }}, ", grf.time[i - 1]);
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            schedule += &format!("{{ start_s = {s}, end_s = {t1}, foot = \"{foot}\" }}, ");
        }
    }
    let toml = format!(
        "ground = \"equivalent_force\"\n[equivalent_force]\nfeet = [\"calcn_r\", \"calcn_l\"]\ncontact_points_m = [[[0.0, -0.01, 0.0], [0.17, -0.01, 0.0]], [[0.0, -0.01, 0.0], [0.17, -0.01, 0.0]]]\nground_height_m = {plate_y}\nschedule = [{schedule}]\n"
    );
    let Some(Ground::EquivalentForce(settings)) = parse_ground(&toml, Path::new("walk_ground.toml"), &model).unwrap() else { panic!("equivalent force") };
    let g = equivalent_ground_force(&model, &prepared, &settings).unwrap();
    let weight_n = model.bodies.iter().map(|b| b.mass_kg).sum::<f64>() * 9.80665;
    let corr = |p: &[f64], m: &[f64]| {
        let n = p.len() as f64;
        let (mp, mm) = (p.iter().sum::<f64>() / n, m.iter().sum::<f64>() / n);
        let cov: f64 = p.iter().zip(m).map(|(a, b)| (a - mp) * (b - mm)).sum();
        let sp = p.iter().map(|a| (a - mp).powi(2)).sum::<f64>().sqrt();
        let sm = m.iter().map(|b| (b - mm).powi(2)).sum::<f64>().sqrt();
        (cov / (sp * sm), (p.iter().zip(m).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n).sqrt())
    };
    let mut double = 0;
    // Per foot: predicted and measured vertical force over the contact frames, then over the double-support frames.
    let mut per_foot: [FootSeries; 2] = Default::default();
    let mut frames = 0;
    for (i, &t) in g.time_s.iter().enumerate() {
        if t < t0 - 1e-9 || t > t1 + 1e-9 {
            continue;
        }
        frames += 1;
        let n_on = g.contact[i].iter().filter(|c| **c).count();
        let total: Vec3 = g.foot_force_n[i].iter().sum();
        assert!((total - g.force_n[i]).norm() <= 1e-9 * (1.0 + g.force_n[i].norm()), "t {t}: the feet's forces must sum to the whole-body force");
        if n_on > 0 {
            assert!((g.share[i].iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        if n_on == 2 {
            double += 1;
        }
        for k in 0..2 {
            if g.contact[i][k] {
                let m = interp(&grf.time, vy[k], t);
                per_foot[k].0.push(g.foot_force_n[i][k].y);
                per_foot[k].1.push(m);
                if n_on == 2 {
                    per_foot[k].2.push(g.foot_force_n[i][k].y);
                    per_foot[k].3.push(m);
                }
            }
        }
        println!(
            "t {t:.3} contact {:?} share [{:.2}, {:.2}]: Fy pred [{:.0}, {:.0}] meas [{:.0}, {:.0}]",
            g.contact[i],
            g.share[i][0],
            g.share[i][1],
            g.foot_force_n[i][0].y,
            g.foot_force_n[i][1].y,
            interp(&grf.time, vy[0], t),
            interp(&grf.time, vy[1], t)
        );
    }
    println!("gait2354 walk1 {t0}-{t1} s: {frames} frames, {double} in double support (body weight {weight_n:.0} N)");
    for (k, (p, m, pd, md)) in per_foot.iter().enumerate() {
        let (r, rms) = corr(p, m);
        let (rd, rmsd) = if pd.len() > 2 { corr(pd, md) } else { (f64::NAN, f64::NAN) };
        println!(
            "  {}: vertical force over {} contact frames: correlation {r:.4}, RMS diff {rms:.1} N; over {} double-support frames: correlation {rd:.4}, RMS diff {rmsd:.1} N",
            ["calcn_r", "calcn_l"][k],
            p.len(),
            pd.len()
        );
        assert!(r > 0.9, "foot {k}: vertical correlation {r}");
    }
    assert!(double >= 5, "walking has double support: {double} frames");

    // The predicted forces in the hybrid loop: pelvis residuals ~0 in every contact frame.
    let (mut worst, mut worst_double, mut n) = (0.0f64, 0.0f64, 0);
    for (i, r) in pelvis_residuals(&model, &prepared, &g, t0, t1) {
        if g.contact[i].iter().any(|c| *c) {
            worst = worst.max(r);
            if g.contact[i].iter().all(|c| *c) {
                worst_double = worst_double.max(r);
            }
            n += 1;
        }
    }
    println!("  hybrid, all prescribed, no GRF, predicted forces: max pelvis residual {worst:.2e} (N or N m) over {n} contact frames, {worst_double:.2e} in double support");
    assert!(worst <= 1e-9 * weight_n, "{worst}");
}
