//! Contact cuffs (seed 004): node forces recruited with the muscles, the exoskeleton's
//! equilibrium as constraints, friction cones, misalignment. On the project's elbow model; every
//! test prints its numbers (`cargo test --release -p sinew-design --test contact_cuffs -- --nocapture`).

use sinew_analyses::so::FrameStatus;
use sinew_design::contact::{evaluate_motion, solve_frame, ContactWorkspace};
use sinew_design::device::{Device, DeviceScratch};
use sinew_design::runner::Engine;
use sinew_design::study::Study;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn study_file(name: &str, body: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinew_contact_test_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = body.replace("@ELBOW@", &repo().join("examples/elbow").to_string_lossy());
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

fn seed004() -> Engine {
    let f = repo().join("examples/studies/elbow_contact_cuffs_seed004.toml");
    Engine::new(Study::load(&f).unwrap_or_else(|e| panic!("{e:?}"))).unwrap()
}

const HEAD: &str = r#"
[study]
name = "cuffs"
model = "@ELBOW@/elbow.osim"
exponent = 3

[[motion]]
name = "curl"
duration_s = 3.0
rate_hz = 50.0
[[motion.coordinate]]
name = "elbow_flexion"
min_jerk = [120.0, 30.0, 120.0]

[[load]]
body = "forearm"
mass_kg = 2.0
location_m = [0.0, -0.33, 0.0]
inertia_kgm2 = [0.005, 0.005, 0.01]

[objective]
kind = "weighted"
terms = [["muscle_effort", 1.0], ["joint_reaction_peak", 0.0]]
joint = "elbow"
frame = "child"
"#;

const IDEAL: &str = r#"
[[device]]
name = "exo"
kind = "joint_assist"
coordinate = "elbow_flexion"
profile = "gravity_compensation"
gain = 0.5
point = [
  { body = "humerus", location_m = [0.0, -0.15, 0.0] },
  { body = "forearm", location_m = [0.0, -0.20, 0.0] },
]
"#;

const CONTACT_ALIGNED: &str = r#"
[[device]]
name = "exo"
kind = "contact_cuff"
coordinate = "elbow_flexion"
profile = "gravity_compensation"
gain = 0.5
harness = { body = "humerus", location_m = [0.0, -0.15, 0.0] }
[[device.cuff]]
body = "forearm"
center_m = [0.0, -0.20, 0.0]
radius_m = 0.038
width_m = 0.15
nodes = 12
mu = 0.0
optimal_force_n = @NC@
"#;

fn engine_of(name: &str, device: &str) -> Engine {
    let f = study_file(name, &format!("{HEAD}{device}"));
    Engine::new(Study::load(&f).unwrap_or_else(|e| panic!("{e:?}"))).unwrap()
}

/// A contact design of `engine` at `x` over its first motion: the workspace (last frame) and the evaluation.
fn contact_run(engine: &Engine, x: &[f64]) -> (ContactWorkspace, sinew_design::contact::ContactEvaluation) {
    let devs = engine.study.devices_at(&engine.tree, x);
    let mut ws = ContactWorkspace::new(engine, &devs).unwrap();
    let ev = evaluate_motion(engine, &mut ws, &devs, 0);
    (ws, ev)
}

/// The ideal cuffs' (runner) muscle effort and series over the first motion, every frame solved.
fn ideal_run(engine: &Engine) -> (f64, sinew_design::runner::Series) {
    let devs = engine.study.devices_at(&engine.tree, &[]);
    let ev = engine.evaluate_motion(&devs, 0, true);
    assert_eq!(ev.failed_frames, 0);
    (ev.metrics.muscle_effort, ev.series.unwrap())
}

/// Muscle effort relative difference, largest per-frame joint-reaction relative difference and the
/// ideal's reaction peak (N), of a contact evaluation against the ideal cuffs' effort and reactions.
fn ideal_vs_contact(effort: f64, reaction: &[[f64; 3]], cev: &sinew_design::contact::ContactEvaluation) -> (f64, f64, f64) {
    let de = (cev.muscle_effort - effort).abs() / effort;
    let (mut dr, mut peak) = (0.0f64, 0.0f64);
    for (a, b) in reaction.iter().zip(&cev.reaction) {
        let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        peak = peak.max(na);
        let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        dr = dr.max(d / na.max(1e-9));
    }
    (de, dr, peak)
}

#[test]
fn frictionless_aligned_cuffs_reproduce_ideal_cuffs() {
    let ideal = engine_of("ideal", IDEAL);
    let devs = ideal.study.devices_at(&ideal.tree, &[]);
    let ev = ideal.evaluate_motion(&devs, 0, true);
    assert_eq!(ev.failed_frames, 0);
    let se = ev.series.unwrap();

    // Aligned and frictionless, the contacts do no work on the body beyond the exo torque (the
    // muscles' problem decouples from the node distribution), and the symmetric ring's net force
    // is the ideal cuff force for any N_C. Node forces are ~15 N, so at N_C = 1e6 N the contact
    // criterion terms are ~1e-15 of the muscles' ("a very high N_C"): every frame must solve.
    for nc in ["1.0e3", "1.0e4", "1.0e5", "1.0e6"] {
        let contact = engine_of(&format!("contact_{nc}"), &CONTACT_ALIGNED.replace("@NC@", nc));
        let cdevs = contact.study.devices_at(&contact.tree, &[]);
        let mut ws = ContactWorkspace::new(&contact, &cdevs).unwrap();
        let cev = evaluate_motion(&contact, &mut ws, &cdevs, 0);
        assert_eq!(cev.failed_frames, 0, "{:?}", cev.status.iter().find(|s| **s != FrameStatus::Solved));
        let (de, dr, peak) = ideal_vs_contact(ev.metrics.muscle_effort, &se.reaction, &cev);
        let dpk = (cev.joint_reaction_peak - ev.metrics.joint_reaction_peak).abs() / ev.metrics.joint_reaction_peak;
        println!(
            "ideal vs frictionless aligned contact cuffs (N_C = {nc}): muscle effort {:.10e} vs {:.10e} (rel {de:.2e}); elbow reaction max rel diff per frame {dr:.2e} (peak {peak:.3} N, peak rel {dpk:.2e})",
            ev.metrics.muscle_effort, cev.muscle_effort
        );
        assert!(de < 1e-6, "effort rel diff {de}");
        assert!(dr < 1e-6, "reaction rel diff {dr}");
        assert!(dpk < 1e-6);
        // The runner's contact path samples the metabolic rates and the device's state and
        // power as the ideal device's runner does.
        let cr = contact.evaluate_motion(&cdevs, 0, true);
        let cse = cr.series.as_ref().unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(1e-12);
        let (mut dmet, mut dpow) = (0.0f64, 0.0f64);
        for fi in 0..se.time.len() {
            dmet = dmet.max(rel(se.metabolic_total_w[fi], cse.metabolic_total_w[fi]));
            for k in 0..se.metabolic_rate_w[fi].len() {
                dmet = dmet.max((se.metabolic_rate_w[fi][k] - cse.metabolic_rate_w[fi][k]).abs() / se.metabolic_total_w[fi].abs().max(1e-12));
            }
            for c in 0..4 {
                dpow = dpow.max((se.device[fi][0][c] - cse.device[fi][0][c]).abs() / se.device[fi][0][c].abs().max(1.0));
            }
        }
        let (m0, m1) = (&ev.metrics, &cr.metrics);
        println!(
            "  runner contact path: metabolic energy {:.6} J vs {:.6} J (per-frame rate max rel {dmet:.2e}), device energy {:.6} J vs {:.6} J, peak power {:.6} W vs {:.6} W (frame state max diff {dpow:.2e})",
            m0.metabolic_energy, m1.metabolic_energy, m0.device_energy, m1.device_energy, m0.device_peak_power, m1.device_peak_power
        );
        assert!(m0.metabolic_energy > 0.0 && m0.device_energy > 0.0);
        assert!(dmet < 1e-6 && dpow < 1e-12, "{dmet} {dpow}");
        assert!(rel(m0.metabolic_energy, m1.metabolic_energy) < 1e-6 && rel(m0.device_energy, m1.device_energy) < 1e-12);
        assert!(rel(m0.device_peak_power, m1.device_peak_power) < 1e-12 && rel(m0.device_force_squared, m1.device_force_squared) < 1e-12);
        assert_eq!(cse.metabolic_energy_j.len(), se.metabolic_energy_j.len());
    }
}

/// Per frame of the seed-004 study at `x`: the distal cuff's moment about the exo axis against
/// the controller torque, and the floating exoskeleton's total wrench (cuff node forces).
fn equilibrium_errors(engine: &Engine, x: &[f64]) -> (f64, f64, f64, f64) {
    let devs = engine.study.devices_at(&engine.tree, x);
    let mut ws = ContactWorkspace::new(engine, &devs).unwrap();
    let mut scratch: Vec<DeviceScratch> = devs.iter().map(|d| d.scratch(engine.tree.nu)).collect();
    let Device::ContactCuff(c) = &devs[0] else { panic!("contact cuff") };
    let (mut e_axis, mut e_wrench, mut cone_excess, mut worst_ratio) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mc = &engine.motions[0];
    for fi in 0..mc.frames.len() {
        let st = solve_frame(engine, &mut ws, &devs, &mut scratch, 0, fi);
        assert_eq!(st, FrameStatus::Solved, "frame {fi}");
        let tau = x[0] * mc.gravity_tau[fi][c.assist.coord];
        let ex = &ws.exo()[0];
        let (mut sf, mut sm, mut scale, mut axis_m) = (nalgebra::Vector3::zeros(), nalgebra::Vector3::zeros(), 0.0, 0.0);
        let mut k0 = 0;
        for (k, cuff) in c.cuffs.iter().enumerate() {
            for (i, nf) in ex.nodes[k].iter().enumerate() {
                let f = ws.node_force[k0 + i];
                sf += f;
                sm += (nf.point - ex.origin).cross(&f);
                scale += f.norm();
                if k == c.distal() {
                    axis_m += ex.axis.dot(&(nf.point - ex.origin).cross(&f));
                }
                let n = f.dot(&nf.normal);
                let shear = (f - nf.normal * n).norm();
                cone_excess = cone_excess.max(shear - cuff.mu * n);
                if n > 1e-9 {
                    worst_ratio = worst_ratio.max(shear / n);
                }
            }
            k0 += cuff.nodes.len();
        }
        e_axis = e_axis.max((axis_m - tau).abs() / tau.abs().max(1e-9));
        if scale > 0.0 {
            e_wrench = e_wrench.max(sf.norm() / scale).max(sm.norm() / (scale * 0.3));
        }
    }
    (e_axis, e_wrench, cone_excess, worst_ratio)
}

#[test]
fn exoskeleton_equilibrium_and_friction_cone_hold_on_every_frame() {
    // The floating friction cuffs of seed 004 with a very high N_C solve on every frame too.
    let text = std::fs::read_to_string(repo().join("examples/studies/elbow_contact_cuffs_seed004.toml")).unwrap();
    let text = text
        .replace("\"../elbow/elbow.osim\"", &format!("\"{}\"", repo().join("examples/elbow/elbow.osim").to_string_lossy()))
        .replace("optimal_force_n = 1000.0", "optimal_force_n = 1.0e6");
    let high = Engine::new(Study::load(&study_file("seed004_nc1e6", &text)).unwrap()).unwrap();
    for mis in [0.0, 0.03] {
        let (ea, ew, ce, _) = equilibrium_errors(&high, &[0.5, mis]);
        println!("seed-004 floating friction cuffs at N_C = 1e6, {:.0} cm: every frame solved; axis moment rel error {ea:.2e}, wrench {ew:.2e}, cone excess {ce:.2e} N", mis * 100.0);
        assert!(ea < 1e-9 && ew < 1e-9 && ce <= 1e-9);
    }
    let engine = seed004();
    for mis in [0.0, 0.03] {
        let (ea, ew, ce, r) = equilibrium_errors(&engine, &[0.5, mis]);
        println!(
            "K = 0.5, misalignment {:.0} cm: distal cuff moment about the exo axis vs controller torque, max rel error {ea:.2e}; floating exo total wrench / sum |f| {ew:.2e}; friction above mu N, max {ce:.2e} N; max shear/normal {r:.4} (mu = 0.5, linearized cone allows >= {:.4})",
            mis * 100.0,
            0.5 * (std::f64::consts::PI / 8.0).cos()
        );
        assert!(ea < 1e-9, "axis moment error {ea}");
        assert!(ew < 1e-9, "wrench error {ew}");
        assert!(ce <= 1e-9, "friction exceeds mu N by {ce}");
        assert!(r <= 0.5 * (1.0 + 1e-9));
    }
}

#[test]
fn seed004_biceps_curl_assistance_levels_and_misalignment_sweep() {
    let engine = seed004();
    let base = &engine.motions[0].baseline.metrics;
    println!("no exoskeleton: muscle effort {:.6e}, elbow reaction peak {:.2} N", base.muscle_effort, base.joint_reaction_peak);
    let mut efforts = Vec::new();
    for k in [0.0, 0.3, 0.5] {
        let (_, ev) = contact_run(&engine, &[k, 0.0]);
        assert_eq!(ev.failed_frames, 0, "{:?}", ev.status.iter().find(|s| **s != FrameStatus::Solved));
        let (up, fore) = (&ev.cuffs[0], &ev.cuffs[1]);
        println!(
            "K = {k}: muscle effort {:.6e} (ratio {:.4}), elbow reaction peak {:.2} N; upper-arm cuff peak node force {:.2} N ({:.2} kPa, above PPT {:.0} %), forearm cuff {:.2} N ({:.2} kPa, above PPT {:.0} %); max shear/normal {:.3} / {:.3}",
            ev.muscle_effort,
            ev.muscle_effort / base.muscle_effort,
            ev.joint_reaction_peak,
            up.peak_node_force_n,
            up.peak_pressure_kpa,
            100.0 * up.fraction_above_ppt,
            fore.peak_node_force_n,
            fore.peak_pressure_kpa,
            100.0 * fore.fraction_above_ppt,
            up.max_shear_normal,
            fore.max_shear_normal
        );
        assert!(up.peak_node_force_n < 337.0, "upper-arm node force {}", up.peak_node_force_n);
        assert!(fore.peak_node_force_n < 249.0, "forearm node force {}", fore.peak_node_force_n);
        efforts.push(ev.muscle_effort);
    }
    assert!((efforts[0] - base.muscle_effort).abs() <= 1e-9 * base.muscle_effort, "K = 0 must be the no-device effort");
    assert!(efforts[1] < efforts[0] && efforts[2] < efforts[1], "effort must fall with assistance: {efforts:?}");

    println!("misalignment sweep at K = 0.5 (exo axis shifted along the humerus):");
    let mut peaks = Vec::new();
    for mis in [0.0, 0.01, 0.02, 0.03] {
        let (_, ev) = contact_run(&engine, &[0.5, mis]);
        let pk = ev.cuffs.iter().map(|c| c.peak_node_force_n).fold(0.0, f64::max);
        println!(
            "  {:.0} cm: failed frames {}, peak contact node force {:.2} N (upper arm {:.2}, forearm {:.2}), elbow reaction peak {:.2} N, muscle effort {:.6e}, peak node gap {:.4} m",
            mis * 100.0,
            ev.failed_frames,
            pk,
            ev.cuffs[0].peak_node_force_n,
            ev.cuffs[1].peak_node_force_n,
            ev.joint_reaction_peak,
            ev.muscle_effort,
            ev.cuffs[1].peak_gap_m
        );
        peaks.push((pk, ev.joint_reaction_peak));
    }
    assert!(peaks.iter().all(|(p, r)| p.is_finite() && r.is_finite()));
}

fn bad(name: &str, cuff_extra: &str) -> String {
    let text = format!(
        "{HEAD}\n[[device]]\nname = \"exo\"\nkind = \"contact_cuff\"\ncoordinate = \"elbow_flexion\"\nprofile = \"gravity_compensation\"\ngain = 0.5\nharness = {{ body = \"humerus\", location_m = [0.0, -0.15, 0.0] }}\n[[device.cuff]]\ncenter_m = [0.0, -0.2, 0.0]\nradius_m = 0.038\nwidth_m = 0.15\n{cuff_extra}\n"
    );
    let f = study_file(name, &text);
    match Study::load(&f) {
        Ok(_) => panic!("{name}: bad study accepted"),
        Err(e) => e.problems.join("\n"),
    }
}

#[test]
fn bad_cuffs_are_typed_errors_with_file_line_and_element() {
    let mu = bad("mu", "body = \"forearm\"\nmu = -0.2");
    println!("{mu}");
    assert!(mu.contains("mu.toml:") && mu.contains("device 'exo'") && mu.contains("`mu`") && mu.contains("-0.2"), "{mu}");
    let nodes = bad("nodes", "body = \"forearm\"\nnodes = 2");
    println!("{nodes}");
    assert!(nodes.contains("nodes.toml:") && nodes.contains("`nodes`") && nodes.contains("got 2"), "{nodes}");
    let body = bad("body", "body = \"femur\"");
    println!("{body}");
    assert!(body.contains("body.toml:") && body.contains("no body 'femur'"), "{body}");
    let facets = bad("facets", "body = \"forearm\"\nmu = 0.5\nfacets = 4");
    assert!(facets.contains("`facets`"), "{facets}");
    let stiff = bad("stiffness", "body = \"forearm\"\nstiffness_n_per_m = -5.0");
    println!("{stiff}");
    assert!(stiff.contains("stiffness.toml:") && stiff.contains("`stiffness_n_per_m`") && stiff.contains("-5"), "{stiff}");
    let shear = bad("shear", "body = \"forearm\"\nshear_stiffness_n_per_m = 100.0");
    println!("{shear}");
    assert!(shear.contains("shear.toml:") && shear.contains("needs `stiffness_n_per_m`"), "{shear}");
    // Lines point at the offending element.
    let line = |s: &str| s.split(':').nth(1).and_then(|l| l.trim().parse::<usize>().ok()).unwrap();
    let text = std::fs::read_to_string(std::env::temp_dir().join(format!("sinew_contact_test_{}_mu/mu.toml", std::process::id()))).unwrap();
    let mu_line = text.lines().position(|l| l.starts_with("mu =")).unwrap() + 1;
    assert_eq!(line(mu.lines().find(|l| l.contains("`mu`")).unwrap()), mu_line);
}

#[test]
fn runner_reports_contact_metrics_and_node_interfaces() {
    let engine = seed004();
    let r = engine.evaluate(&[0.5, 0.02], true);
    let e = &r.evaluations[0];
    let m = &e.metrics;
    println!(
        "runner, K = 0.5, 2 cm: failed {}, muscle effort {:.6e}, contact pressure peak {:.2} kPa, above PPT {:.3}, shear/normal peak {:.3}, joint reaction peak {:.2} N, reaction change from misalignment {:+.2} N",
        e.failed_frames, m.muscle_effort, m.contact_pressure_peak, m.contact_above_ppt_fraction, m.contact_shear_normal_peak, m.joint_reaction_peak, m.contact_reaction_change
    );
    assert_eq!(e.failed_frames, 0);
    assert!(m.contact_pressure_peak > 0.0 && m.contact_shear_normal_peak <= 0.5 + 1e-9);
    let se = e.series.as_ref().unwrap();
    assert_eq!(se.interface_names[0].len(), 24);
    assert_eq!(se.interfaces[0][0].len(), 24);
    let mut csv = Vec::new();
    sinew_design::output::write_interfaces_csv(se, &mut csv).unwrap();
    let head = String::from_utf8(csv).unwrap();
    assert!(head.lines().next().unwrap().contains("exo_elbow/forearm_n12/pressure_kPa"));
    // The CSV's pressure is normal force / node area, as the contact metrics: its peak is the
    // `contact_pressure_peak` metric; normal and shear make up the force.
    let cols: Vec<&str> = head.lines().next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = head.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), se.time.len());
    let (mut peak, mut worst_p, mut worst_ns) = (0.0f64, 0.0f64, 0.0f64);
    for (k, name) in se.interface_names[0].iter().enumerate() {
        let at = |c: &str| cols.iter().position(|h| *h == format!("exo_elbow/{name}/{c}")).unwrap_or_else(|| panic!("no {name}/{c}"));
        let (im, inn, ish, ip) = (at("magnitude_N"), at("normal_N"), at("shear_N"), at("pressure_kPa"));
        let area = se.interface_areas_m2[0][k].unwrap();
        for (fi, r) in rows.iter().enumerate() {
            assert_eq!(r[inn], se.interface_normals_n[fi][0][k]);
            worst_p = worst_p.max((r[ip] - r[inn] / area * 1e-3).abs());
            worst_ns = worst_ns.max((r[inn].hypot(r[ish]) - r[im]).abs());
            peak = peak.max(r[ip]);
        }
    }
    println!("interfaces csv: peak pressure {peak:.6} kPa (metric {:.6}), |p - normal/area| max {worst_p:.2e} kPa, |hypot(normal, shear) - |f|| max {worst_ns:.2e} N", m.contact_pressure_peak);
    assert!(worst_p <= 1e-12 * peak && worst_ns <= 1e-9, "{worst_p} {worst_ns}");
    assert!((peak - m.contact_pressure_peak).abs() <= 1e-12 * peak, "{peak} vs {}", m.contact_pressure_peak);
    // Aligned, the change is exactly zero (the metric is not evaluated twice).
    let r0 = engine.evaluate(&[0.5, 0.0], false);
    assert_eq!(r0.evaluations[0].metrics.contact_reaction_change, 0.0);
}

#[test]
fn contacts_that_cannot_carry_the_load_are_never_reported_solved() {
    // A floating exoskeleton on two frictionless single-ring cuffs: each cuff's net force passes
    // through its centre, perpendicular to its limb, so the two cannot balance each other (nor the
    // elbow torque) except in special poses.
    let dev = r#"
[[device]]
name = "exo"
kind = "contact_cuff"
coordinate = "elbow_flexion"
profile = "gravity_compensation"
gain = 0.5
attachment = "cuff"
[[device.cuff]]
body = "humerus"
center_m = [0.0, -0.14, 0.0]
radius_m = 0.0515
width_m = 0.15
mu = 0.0
[[device.cuff]]
body = "forearm"
center_m = [0.0, -0.13, 0.0]
radius_m = 0.038
width_m = 0.15
mu = 0.0
"#;
    let e = engine_of("infeasible", dev);
    let (ws, ev) = contact_run(&e, &[]);
    // Never a false success: every frame is reported Infeasible (the dual's stalls are decided
    // by the exact linear-program feasibility test), with the named row residual of the
    // least-squares compromise, and the exoskeleton rows the contacts cannot meet miss.
    let res: Vec<(String, f64)> = ws.residual().map(|(n, v)| (n.to_string(), v)).collect();
    let kinds = |k: fn(&FrameStatus) -> bool| ev.status.iter().filter(|s| k(s)).count();
    println!(
        "frictionless single-ring floating cuffs: {} of {} frames not solved ({} infeasible, {} not converged); first status {:?}; last frame's row residual {res:?}",
        ev.failed_frames,
        ev.status.len(),
        kinds(|s| matches!(s, FrameStatus::Infeasible(_))),
        kinds(|s| *s == FrameStatus::NotConverged),
        ev.status[0]
    );
    assert_eq!(ev.failed_frames, ev.status.len());
    let mut worst_min = f64::INFINITY;
    for (fi, s) in ev.status.iter().enumerate() {
        let FrameStatus::Infeasible(r) = s else { panic!("frame {fi}: {s:?}, expected Infeasible") };
        assert_eq!(r.len(), ws.size.0, "frame {fi}: one residual per row");
        let (name, worst) = r.iter().fold(("", 0.0f64), |w, (n, v)| if v.abs() > w.1.abs() { (n.as_str(), *v) } else { w });
        assert!(name.starts_with("exo:") && worst.abs() > 1e-6 && worst.is_finite(), "frame {fi}: {r:?}");
        worst_min = worst_min.min(worst.abs());
    }
    println!("smallest per-frame worst exo-row residual {worst_min:.6e}");
    assert!(res.iter().any(|(n, v)| n.starts_with("exo:") && v.abs() > 1e-6), "{res:?}");
    let mut csv = Vec::new();
    sinew_design::contact::write_interfaces(&ev, &mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    assert!(!text.contains(",solved"));
    assert!(text.lines().skip(1).all(|l| l.contains(",infeasible(exo:")), "{text}");
}

/// leg6dof9musc (testdata): the patella coordinate follows the knee through a
/// CoordinateCouplerConstraint, the hip stays free (the femur moves: a harness there carries the
/// exoskeleton's wrench into the hip's row), pelvis and ankle locked; a knee flexion with the
/// patella coordinate given the coupled values.
const LEG_HEAD: &str = r#"
[study]
name = "leg_cuffs"
model = "@TESTDATA@/opensim-models/Models/Leg6Dof9Musc/leg6dof9musc.osim"
exponent = 3
lock = ["pelvis_tilt", "pelvis_tx", "pelvis_ty", "ankle_angle_r"]
reserve_optimal_force = 100.0

[[motion]]
name = "knee_swing"
duration_s = 2.0
rate_hz = 50.0
[[motion.coordinate]]
name = "hip_flexion_r"
constant = 20.0
[[motion.coordinate]]
name = "knee_angle_r"
min_jerk = [-10.0, -90.0, -10.0]
[[motion.coordinate]]
name = "knee_angle_pat_r"
min_jerk = [-10.0, -90.0, -10.0]

[[load]]
body = "calcn_r"
mass_kg = 3.0
location_m = [0.1, 0.0, 0.0]
inertia_kgm2 = [0.005, 0.005, 0.005]

[objective]
kind = "weighted"
terms = [["muscle_effort", 1.0], ["joint_reaction_peak", 0.0]]
joint = "knee_r"
frame = "child"
"#;

fn leg_engine(name: &str, device: &str) -> Engine {
    let text = format!("{LEG_HEAD}{device}").replace("@TESTDATA@", &sinew_model::reference::testdata_dir().to_string_lossy());
    let f = study_file(name, &text);
    Engine::new(Study::load(&f).unwrap_or_else(|e| panic!("{e:?}"))).unwrap()
}

#[test]
fn contact_cuffs_on_a_constrained_model() {
    let engine0 = leg_engine("leg_ideal", "");
    assert!(!engine0.study.model.constraints.is_empty(), "the test model must have a kinematic constraint");
    let ideal = leg_engine(
        "leg_ideal",
        r#"
[[device]]
name = "exo"
kind = "joint_assist"
coordinate = "knee_angle_r"
profile = "gravity_compensation"
gain = 0.5
point = [
  { body = "femur_r", location_m = [0.0, -0.2, 0.0] },
  { body = "tibia_r", location_m = [0.0, -0.2, 0.0] },
]
"#,
    );
    let (ideal_effort, se) = ideal_run(&ideal);
    // Frictionless aligned harness cuff on the moving femur: the ideal cuffs at every N_C.
    for nc in ["1.0e3", "1.0e6"] {
        let contact = leg_engine(
            &format!("leg_contact_{nc}"),
            &format!(
                r#"
[[device]]
name = "exo"
kind = "contact_cuff"
coordinate = "knee_angle_r"
profile = "gravity_compensation"
gain = 0.5
harness = {{ body = "femur_r", location_m = [0.0, -0.2, 0.0] }}
[[device.cuff]]
body = "tibia_r"
center_m = [0.0, -0.2, 0.0]
radius_m = 0.045
width_m = 0.12
nodes = 12
mu = 0.0
optimal_force_n = {nc}
"#
            ),
        );
        let (_, cev) = contact_run(&contact, &[]);
        assert_eq!(cev.failed_frames, 0, "{:?}", cev.status.iter().find(|s| **s != FrameStatus::Solved));
        let (de, dr, peak) = ideal_vs_contact(ideal_effort, &se.reaction, &cev);
        println!(
            "leg6dof9musc (patella coupler), ideal vs frictionless aligned contact cuff on a femur harness, N_C = {nc}: muscle effort {:.10e} vs {:.10e} (rel {de:.2e}); knee reaction max rel diff per frame {dr:.2e} (peak {:.3} N)",
            ideal_effort, cev.muscle_effort, peak
        );
        // The generalized forces are the ideal's (same effort: the harness reaction enters the
        // hip's row), but not the knee reaction: this knee's screw axis moves off the tibia's long
        // axis (its tibia translates with the angle), so the ideal single force (normal to the
        // lever arm from the axis) and the frictionless ring's net force (in the cuff's plane)
        // differ in direction. Printed, not asserted (the elbow model above asserts it).
        assert!(de < 1e-6, "{de}");
        // The muscles' problem is the ideal's, frame by frame.
        let da = se.controls.iter().zip(&cev.activation).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0f64, f64::max);
        println!("  activations (muscles and reserves) max abs diff per frame {da:.2e}");
        assert!(da < 1e-6, "{da}");
    }
    // Floating exoskeleton on two friction cuffs (thigh, shank): equilibrium and cones.
    let floating = leg_engine(
        "leg_floating",
        r#"
[[device]]
name = "exo"
kind = "contact_cuff"
coordinate = "knee_angle_r"
profile = "gravity_compensation"
gain = "$K"
attachment = "cuff"
misalignment_m = [0.0, "$misalignment", 0.0]
[[device.cuff]]
body = "femur_r"
center_m = [0.0, -0.2, 0.0]
radius_m = 0.06
width_m = 0.15
rings = 2
mu = 0.5
[[device.cuff]]
body = "tibia_r"
center_m = [0.0, -0.2, 0.0]
radius_m = 0.045
width_m = 0.12
rings = 2
mu = 0.5

[[variable]]
name = "K"
range = [0.0, 0.5]
steps = 2

[[variable]]
name = "misalignment"
range = [0.0, 0.02]
steps = 2
"#,
    );
    for mis in [0.0, 0.02] {
        let (ea, ew, ce, r) = equilibrium_errors(&floating, &[0.5, mis]);
        println!(
            "leg6dof9musc floating knee exoskeleton, K = 0.5, misalignment {:.0} cm: axis moment rel error {ea:.2e}, total wrench / sum |f| {ew:.2e}, friction above mu N {ce:.2e} N, max shear/normal {r:.4}",
            mis * 100.0
        );
        assert!(ea < 1e-9 && ew < 1e-9 && ce <= 1e-9 && r <= 0.5 * (1.0 + 1e-9), "{ea} {ew} {ce} {r}");
    }
}

/// The seed-004 curl with compliant cuffs (`examples/studies/elbow_compliant_cuffs_seed004.toml`:
/// node springs 2000 N/m normal, 500 N/m liner shear; assumed, the seed gives none).
fn seed004_compliant() -> Engine {
    let f = repo().join("examples/studies/elbow_compliant_cuffs_seed004.toml");
    Engine::new(Study::load(&f).unwrap_or_else(|e| panic!("{e:?}"))).unwrap()
}

#[test]
fn compliant_cuffs_settle_and_carry_the_misalignment_preload() {
    let engine = seed004_compliant();
    let base = &engine.motions[0].baseline.metrics;
    // Equilibrium of the settled exoskeleton on every frame (tolerance 1e-9), aligned and at 3 cm.
    for mis in [0.0, 0.03] {
        let (ea, ew, _, _) = equilibrium_errors(&engine, &[0.5, mis]);
        println!("compliant cuffs, K = 0.5, {:.0} cm: distal spring moment about the settled exo axis vs controller torque, max rel error {ea:.2e}; total wrench / sum |f| {ew:.2e}", mis * 100.0);
        assert!(ea < 1e-9 && ew < 1e-9, "{ea} {ew}");
    }
    println!("compliant misalignment sweep (no exoskeleton: muscle effort {:.6e}, elbow reaction peak {:.2} N):", base.muscle_effort, base.joint_reaction_peak);
    let mut sweep = Vec::new();
    for k in [0.0, 0.5] {
        for mis in [0.0, 0.01, 0.02, 0.03] {
            let (_, ev) = contact_run(&engine, &[k, mis]);
            assert_eq!(ev.failed_frames, 0, "{:?}", ev.status.iter().find(|s| **s != FrameStatus::Solved));
            let pk = ev.cuffs.iter().map(|c| c.peak_node_force_n).fold(0.0, f64::max);
            println!(
                "  K = {k}, {:.0} cm: peak node force {:.2} N (upper arm {:.2}, forearm {:.2}), elbow reaction peak {:.2} N, muscle effort {:.6e} (ratio {:.4}), peak node gap {:.4} m",
                mis * 100.0,
                pk,
                ev.cuffs[0].peak_node_force_n,
                ev.cuffs[1].peak_node_force_n,
                ev.joint_reaction_peak,
                ev.muscle_effort,
                ev.muscle_effort / base.muscle_effort,
                ev.cuffs[1].peak_gap_m
            );
            sweep.push((k, mis, pk, ev.joint_reaction_peak, ev.muscle_effort));
        }
    }
    // Aligned and unpowered, the springs stay unloaded (to rounding): the no-exoskeleton problem.
    assert!(sweep[0].2 < 1e-9, "{}", sweep[0].2);
    assert!((sweep[0].4 - base.muscle_effort).abs() <= 1e-9 * base.muscle_effort);
    // The joint reaction grows with the misalignment, motor on and off; so does the peak node
    // force unpowered (pure preload) and, powered, from 1 cm on (at 1 cm the preload first
    // offsets part of the torque's load on the most loaded node).
    for w in sweep.windows(2).filter(|w| w[0].0 == w[1].0) {
        assert!(w[1].3 > w[0].3, "joint reaction must grow with misalignment: {w:?}");
        if w[0].0 == 0.0 || w[0].1 >= 0.01 {
            assert!(w[1].2 > w[0].2, "peak contact force must grow with misalignment: {w:?}");
        }
    }
    // A compliant harness cuff (aligned, humerus fixed): the exoskeleton's axis stays the elbow's,
    // so the settled springs' moment about it is the controller torque and the muscles see the
    // ideal cuffs' problem exactly (the node distribution, hence the reaction, is the springs').
    let ideal = engine_of("ideal_for_compliant", IDEAL);
    let (ideal_effort, ise) = ideal_run(&ideal);
    let harness = engine_of(
        "compliant_harness",
        &CONTACT_ALIGNED.replace("@NC@", "1000.0").replace("mu = 0.0", "mu = 0.0\nstiffness_n_per_m = 2000.0\nshear_stiffness_n_per_m = 500.0"),
    );
    let (_, hev) = contact_run(&harness, &[]);
    assert_eq!(hev.failed_frames, 0);
    let (de, dr, _) = ideal_vs_contact(ideal_effort, &ise.reaction, &hev);
    let pk = hev.cuffs[0].peak_node_force_n;
    println!("compliant harness cuff, aligned, K = 0.5: muscle effort vs the ideal cuffs rel {de:.2e}; elbow reaction max rel diff per frame {dr:.2e} (not asserted); peak node force {pk:.2} N");
    assert!(de < 1e-9, "{de}");
    // Not a brace: unpowered at 3 cm the muscles keep most of their effort (rigid cuffs: 0.154
    // of it at 1 cm already).
    assert!(sweep[3].4 > 0.9 * base.muscle_effort, "{}", sweep[3].4 / base.muscle_effort);
}

/// arm26 overhead reach (as `examples/studies/arm26_overhead_reach_contact_cuffs_seed004.toml`)
/// with `@DEVICES@` to fill.
const REACH: &str = r#"
[study]
name = "reach"
model = "@TESTDATA@/opensim-reference/arm26/arm26_bounds.osim"
exponent = 3
reserve_optimal_force = 10.0

[[motion]]
name = "overhead_reach"
duration_s = 2.0
rate_hz = 50.0
[[motion.coordinate]]
name = "r_shoulder_elev"
min_jerk = [10.0, 150.0]
[[motion.coordinate]]
name = "r_elbow_flex"
min_jerk = [60.0, 20.0]

[[load]]
body = "r_ulna_radius_hand"
mass_kg = 1.0
location_m = [0.0, -0.33, 0.0]

[objective]
kind = "weighted"
terms = [["muscle_effort", 1.0], ["joint_reaction_peak", 0.0]]
joint = "r_shoulder"
frame = "child"
"#;

/// One shared exoskeleton upper arm: the shoulder joint on a torso (ground) harness with the
/// upper-arm cuff, the elbow joint carried by the shoulder joint's distal segment with the forearm
/// cuff. `@MU@`, `@NC@` to fill.
const CHAIN: &str = r#"
[[device]]
name = "exo_shoulder"
kind = "contact_cuff"
coordinate = "r_shoulder_elev"
profile = "gravity_compensation"
gain = 0.5
harness = { body = "ground", location_m = [0.0, 0.0, 0.1] }
[[device.cuff]]
body = "r_humerus"
center_m = [0.0, -0.14, 0.0]
radius_m = 0.0515
width_m = 0.15
rings = 2
mu = @MU@
optimal_force_n = @NC@

[[device]]
name = "exo_elbow"
kind = "contact_cuff"
coordinate = "r_elbow_flex"
profile = "gravity_compensation"
gain = 0.5
attachment = "exoskeleton"
carried_by = "exo_shoulder"
[[device.cuff]]
body = "r_ulna_radius_hand"
center_m = [0.0, -0.13, 0.0]
radius_m = 0.038
width_m = 0.15
rings = 2
mu = @MU@
optimal_force_n = @NC@
"#;

fn reach_engine(name: &str, devices: &str) -> Engine {
    let text = format!("{REACH}{devices}").replace("@TESTDATA@", &sinew_model::reference::testdata_dir().to_string_lossy());
    Engine::new(Study::load(&study_file(name, &text)).unwrap_or_else(|e| panic!("{e:?}"))).unwrap()
}

#[test]
fn one_shared_exoskeleton_upper_arm() {
    let ideal = reach_engine(
        "reach_ideal",
        r#"
[[device]]
name = "exo_shoulder"
kind = "joint_assist"
coordinate = "r_shoulder_elev"
profile = "gravity_compensation"
gain = 0.5
point = [
  { body = "ground", location_m = [0.0, 0.0, 0.1] },
  { body = "r_humerus", location_m = [0.0, -0.14, 0.0] },
]
[[device]]
name = "exo_elbow"
kind = "joint_assist"
coordinate = "r_elbow_flex"
profile = "gravity_compensation"
gain = 0.5
point = [
  { body = "r_humerus", location_m = [0.0, -0.14, 0.0] },
  { body = "r_ulna_radius_hand", location_m = [0.0, -0.13, 0.0] },
]
"#,
    );
    let (ideal_effort, ise) = ideal_run(&ideal);
    // Frictionless and aligned, the chain delivers both joint torques exactly: the muscles see
    // the ideal cuffs' problem (the shoulder row takes every cuff's moment about the shoulder
    // axis, the elbow row the forearm cuff's about the elbow axis).
    for nc in ["1.0e3", "1.0e6"] {
        let chain = reach_engine(&format!("reach_chain_{nc}"), &CHAIN.replace("@MU@", "0.0").replace("@NC@", nc));
        let (ws, ev) = contact_run(&chain, &[]);
        assert_eq!(ev.failed_frames, 0, "{:?}", ev.status.iter().find(|s| **s != FrameStatus::Solved));
        assert_eq!(ws.size.0, 2 + 2, "two free coordinates, one axis row per joint");
        let (de, dr, pk) = ideal_vs_contact(ideal_effort, &ise.reaction, &ev);
        println!(
            "shared exoskeleton upper arm (arm26 reach, K = 0.5, frictionless, N_C = {nc}): muscle effort vs the ideal cuffs rel {de:.2e}; shoulder reaction max rel diff per frame {dr:.2e} (peak {pk:.2} N); peak node force upper arm {:.2} N, forearm {:.2} N",
            ev.cuffs[0].peak_node_force_n, ev.cuffs[1].peak_node_force_n
        );
        assert!(de < 1e-6, "{de}");
    }
    // With friction: each joint's equilibrium and the cones on every frame.
    let chain = reach_engine("reach_chain_mu", &CHAIN.replace("@MU@", "0.5").replace("@NC@", "1000.0"));
    let devs = chain.study.devices_at(&chain.tree, &[]);
    let mut ws = ContactWorkspace::new(&chain, &devs).unwrap();
    let mut scratch: Vec<DeviceScratch> = devs.iter().map(|d| d.scratch(chain.tree.nu)).collect();
    let (Device::ContactCuff(sh), Device::ContactCuff(el)) = (&devs[0], &devs[1]) else { panic!("contact cuffs") };
    let mc = &chain.motions[0];
    let (mut e_s, mut e_e, mut cone) = (0.0f64, 0.0f64, 0.0f64);
    for fi in 0..mc.frames.len() {
        assert_eq!(solve_frame(&chain, &mut ws, &devs, &mut scratch, 0, fi), FrameStatus::Solved, "frame {fi}");
        let (exs, exe) = (&ws.exo()[0], &ws.exo()[1]);
        let (ts, te) = (0.5 * mc.gravity_tau[fi][sh.assist.coord], 0.5 * mc.gravity_tau[fi][el.assist.coord]);
        let (fu, ff) = (&ws.node_force[..12], &ws.node_force[12..]);
        let ms: f64 = fu.iter().zip(&exs.nodes[0]).chain(ff.iter().zip(&exe.nodes[0])).map(|(f, nf)| exs.axis.dot(&(nf.point - exs.origin).cross(f))).sum();
        let me: f64 = ff.iter().zip(&exe.nodes[0]).map(|(f, nf)| exe.axis.dot(&(nf.point - exe.origin).cross(f))).sum();
        e_s = e_s.max((ms - ts).abs() / ts.abs().max(1e-9));
        e_e = e_e.max((me - te).abs() / te.abs().max(1e-9));
        for (f, nf) in fu.iter().zip(&exs.nodes[0]).chain(ff.iter().zip(&exe.nodes[0])) {
            let n = f.dot(&nf.normal);
            cone = cone.max((f - nf.normal * n).norm() - 0.5 * n);
        }
    }
    println!("shared upper arm with mu = 0.5: shoulder-axis moment of all cuffs vs torque max rel {e_s:.2e}, forearm cuff's elbow-axis moment vs torque {e_e:.2e}, friction above mu N {cone:.2e} N");
    assert!(e_s < 1e-9 && e_e < 1e-9 && cone <= 1e-9, "{e_s} {e_e} {cone}");
    // Bad chains: an unknown carrier, and `carried_by` without `attachment = "exoskeleton"`.
    let load = |name: &str, text: String| {
        let text = format!("{REACH}{text}").replace("@TESTDATA@", &sinew_model::reference::testdata_dir().to_string_lossy());
        match Study::load(&study_file(name, &text)) {
            Ok(_) => panic!("{name}: bad chain accepted"),
            Err(e) => e.problems.join("\n"),
        }
    };
    let unknown =
        load("chain_unknown", CHAIN.replace("@MU@", "0.0").replace("@NC@", "1000.0").replace("carried_by = \"exo_shoulder\"", "carried_by = \"exo_hip\""));
    println!("{unknown}");
    assert!(unknown.contains("chain_unknown.toml:") && unknown.contains("device 'exo_elbow'") && unknown.contains("exo_hip"), "{unknown}");
    let stray = load("chain_stray", CHAIN.replace("@MU@", "0.0").replace("@NC@", "1000.0").replace("attachment = \"exoskeleton\"", "attachment = \"harness\""));
    println!("{stray}");
    assert!(stray.contains("chain_stray.toml:") && stray.contains("`carried_by` is only for"), "{stray}");
}

#[test]
fn seed004_curl_with_five_degrees_of_shoulder_flexion_and_the_whole_exoskeleton() {
    let f = repo().join("examples/studies/arm26_biceps_curl_contact_cuffs_seed004.toml");
    let engine = Engine::new(Study::load(&f).unwrap_or_else(|e| panic!("{e:?}"))).unwrap();
    let base = &engine.motions[0].baseline.metrics;
    let mut efforts = vec![base.muscle_effort];
    for k in [0.3, 0.5] {
        let (_, ev) = contact_run(&engine, &[k]);
        assert_eq!(ev.failed_frames, 0, "{:?}", ev.status.iter().find(|s| **s != FrameStatus::Solved));
        let (up, fore) = (&ev.cuffs[0], &ev.cuffs[1]);
        println!(
            "arm26 curl, shoulder at 5 deg, shared exo upper arm, K = {k}: muscle effort ratio {:.4}, elbow reaction peak {:.2} N (no exo {:.2} N), peak node force upper arm {:.2} N, forearm {:.2} N",
            ev.muscle_effort / base.muscle_effort,
            ev.joint_reaction_peak,
            base.joint_reaction_peak,
            up.peak_node_force_n,
            fore.peak_node_force_n
        );
        assert!(up.peak_node_force_n < 337.0 && fore.peak_node_force_n < 249.0);
        efforts.push(ev.muscle_effort);
    }
    assert!(efforts[1] < efforts[0] && efforts[2] < efforts[1], "effort must fall with assistance: {efforts:?}");
}
