//! Ground contact in the hybrid loop when no GRF was measured (issue 14 item 4):
//! - contact spheres declared in the exoskeleton TOML, every coordinate free: equal to
//!   `sinew forward` (`run::simulate`) on the same contact model written by OpenSim 4.6
//!   (`scripts/make_hybrid_contact_model.py` → `tests/data/hybrid_contact/`), to 1e-9;
//! - the same block with its rotations prescribed (constant, held by reserve actuators) and its
//!   translations free in the recruitment mode equals `run::simulate` with the rotations locked
//!   (the contact forces enter the free coordinates' dynamics and the prescribed rows'
//!   requirement), to 1e-9 (both integrators at accuracy 1e-11: their error norms count
//!   different states, so their steps differ);
//! - bad declarations are typed errors naming file, line and element.
//!
//! Both sides of the forward comparison are sinew's (the force laws are checked against
//! OpenSim 4.6 by the forward-simulation conformance tests).

use sinew_model::io::osim::load_osim;
use sinew_simulation::hybrid::contact::{add_ground_from_str, ContactError};
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::{run_hybrid, Device, HybridModel, HybridSpec, Recruitment};
use sinew_simulation::run::{simulate, ForwardSpec};
use sinew_simulation::IntegratorOptions;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hybrid_contact").join(name)
}

fn block_toml(law: &str) -> String {
    let mut s = format!(
        "ground = \"spheres\"\n[contact]\nlaw = \"{law}\"\nground_height_m = 0.0\nstiffness_pa = 1e6\ndissipation_s_per_m = 2.0\n\
         static_friction = 0.8\ndynamic_friction = 0.8\nviscous_friction = 0.5\ntransition_velocity_mps = 0.2\n"
    );
    for (n, c) in [("c1", [0.1, -0.05, 0.08]), ("c2", [-0.1, -0.05, 0.08]), ("c3", [0.1, -0.05, -0.08]), ("c4", [-0.1, -0.05, -0.08])] {
        s += &format!("\n[[contact_sphere]]\nname = \"{n}\"\nbody = \"block\"\ncentre_m = [{}, {}, {}]\nradius_m = 0.02\n", c[0], c[1], c[2]);
    }
    s
}

#[test]
fn dropped_block_with_toml_spheres_equals_forward_on_the_contact_model() {
    for (law, osim) in [("hunt_crossley", "block_hunt_crossley.osim"), ("smooth_sphere_half_space", "block_smooth.osim")] {
        // sinew forward on the model with OpenSim's contact elements.
        let reference = HybridModel::new(load_osim(&data(osim)).unwrap());
        let sim = reference.simulator.as_ref().unwrap();
        let y0 = sim.default_state();
        let (t0, t1) = (0.0, 0.6);
        let controls = sim.zero_controls();
        let fwd = simulate(
            sim,
            &controls,
            &y0,
            &ForwardSpec { t_initial_s: t0, t_final_s: t1, integrator: IntegratorOptions { accuracy: 1e-9, ..Default::default() }, equilibrate: false },
        )
        .unwrap();
        // The hybrid run on the bare block with the TOML's spheres.
        let mut bare = load_osim(&data("block_bare.osim")).unwrap();
        let n_before = bare.forces.len();
        add_ground_from_str(&mut bare, &block_toml(law), Path::new("block.toml"), None).unwrap();
        assert_eq!(bare.forces.len(), n_before + 4);
        let hm = HybridModel::new(bare);
        let hsim = hm.simulator.as_ref().unwrap();
        assert_eq!(hsim.default_state(), y0);
        let spec = HybridSpec {
            free: (0..hm.model.nq()).collect(),
            so: Default::default(),
            recruitment: Recruitment::OpenSimEffort,
            method: OdeMethod::Merson { accuracy: 1e-9, max_step_s: None },
            t_initial_s: t0,
            t_final_s: t1,
            report_interval_s: Some(t1 - t0),
        };
        let h = run_hybrid(&hm, None, &spec, &Device::default(), &hsim.zero_controls(), Some(&y0)).unwrap();
        // The same hybrid run on the OpenSim contact model: the TOML builds the same system.
        let hr = run_hybrid(&reference, None, &spec, &Device::default(), &controls, Some(&y0)).unwrap();
        let same =
            h.q.last()
                .unwrap()
                .iter()
                .zip(hr.q.last().unwrap())
                .chain(h.u.last().unwrap().iter().zip(hr.u.last().unwrap()))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
        println!("{law}: hybrid on the TOML spheres vs hybrid on the .osim contact elements: max |dy| = {same:.2e}");
        let last = fwd.states.last().unwrap();
        let nq = sim.nq();
        let yh: Vec<f64> = h.q.last().unwrap().iter().chain(h.u.last().unwrap()).copied().collect();
        let worst = yh.iter().zip(&last[..2 * nq]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // The block must have landed and be resting on its spheres: ty near 0.05 + 0.02 - depth.
        let ty = yh[4];
        println!(
            "{law}: block at {t1} s ty = {ty:.5} m (speeds {:?}); {} hybrid steps, {} forward; max |dy| = {worst:.2e}",
            &yh[6..],
            h.steps,
            fwd.stats.steps_taken
        );
        assert!(ty > 0.03 && ty < 0.075, "the block should rest on the ground, ty = {ty}");
        assert!(worst <= 1e-9, "{law}: {worst}");
    }
}

fn bad(text: &str) -> ContactError {
    let mut m = load_osim(&data("block_bare.osim")).unwrap();
    add_ground_from_str(&mut m, text, Path::new("bad_contact.toml"), None).unwrap_err()
}

#[test]
fn bad_contact_declarations_are_typed_errors() {
    let sphere = |body: &str, r: f64, extra: &str| {
        format!("ground = \"spheres\"\n\n[[contact_sphere]]\nname = \"heel\"\nbody = \"{body}\"\ncentre_m = [0, 0, 0]\nradius_m = {r}\n{extra}")
    };
    let e = bad(&sphere("calcn_r", 0.02, ""));
    println!("{e}");
    assert_eq!((e.file.as_str(), e.line, e.element.as_str()), ("bad_contact.toml", 3, "contact_sphere 'heel'"));
    assert!(e.message.contains("no body 'calcn_r'"), "{e}");
    let e = bad(&sphere("block", -0.02, ""));
    println!("{e}");
    assert_eq!((e.line, e.element.as_str()), (3, "contact_sphere 'heel'"));
    assert!(e.message.contains("radius_m"), "{e}");
    let e = bad(&sphere("block", 0.02, "stiffness_pa = -5.0\n"));
    println!("{e}");
    assert!(e.message.contains("stiffness_pa") && e.line == 3, "{e}");
    let e = bad(
        "ground = \"spheres\"\n[contact]\nstiffness_pa = -1e6\n[[contact_sphere]]\nname = \"a\"\nbody = \"block\"\ncentre_m = [0, 0, 0]\nradius_m = 0.02\n",
    );
    println!("{e}");
    assert_eq!((e.line, e.element.as_str()), (2, "[contact]"));
    assert!(e.message.contains("stiffness_pa"), "{e}");
    let e = bad("ground = \"spheres\"\n[contact]\nlaw = \"springs\"\n");
    println!("{e}");
    assert_eq!(e.line, 3, "{e}");
    let e = bad("ground = \"sand\"\n");
    println!("{e}");
    assert_eq!((e.line, e.element.as_str()), (1, "ground"));
    let e = bad("ground = \"spheres\"\n\n[[contact_sphere]]\nname = \"a\"\nbody = \"block\"\ncentre_m = [0, 0, 0]\nradius = 0.02\n");
    println!("{e}");
    assert!(e.line >= 3, "{e}");
    let e = bad("ground = \"equivalent_force\"\n[equivalent_force]\nfeet = [\"calcn_r\"]\nstance_height_m = 0.05\n");
    println!("{e}");
    assert_eq!((e.line, e.element.as_str()), (2, "[equivalent_force]"));
    assert!(e.message.contains("calcn_r"), "{e}");
    // The equivalent force's stance rule.
    let eq = |body: &str| format!("ground = \"equivalent_force\"\n[equivalent_force]\nfeet = [\"{body}\"]\n");
    let e = bad(&format!("{}stance_height_m = -0.01\n", eq("block")));
    println!("{e}");
    assert!(e.line == 2 && e.element == "[equivalent_force]" && e.message.contains("stance_height_m"), "{e}");
    let e = bad(&format!("{}stance_height_m = 0.05\nschedule = [{{ start_s = 0.0, end_s = 0.2, foot = \"block\" }}]\n", eq("block")));
    println!("{e}");
    assert!(e.line == 2 && e.message.contains("not both"), "{e}");
    let e = bad(&format!("{}schedule = [{{ start_s = 0.0, end_s = 0.2, foot = \"toes_r\" }}]\n", eq("block")));
    println!("{e}");
    assert!(e.line == 2 && e.message.contains("'toes_r' is not in feet"), "{e}");
    let e = bad(&format!("{}schedule = [{{ start_s = 0.3, end_s = 0.2, foot = \"block\" }}]\n", eq("block")));
    println!("{e}");
    assert!(e.line == 2 && e.message.contains("increasing"), "{e}");
    let e = bad(&eq("block"));
    println!("{e}");
    assert!(e.line == 2 && e.message.contains("needs stance_height_m or a schedule"), "{e}");
    // Spheres with the same name as each other.
    let two = format!("{}\n[[contact_sphere]]\nname = \"heel\"\nbody = \"block\"\ncentre_m = [0, 0, 0]\nradius_m = 0.02\n", sphere("block", 0.02, ""));
    let e = bad(&two);
    println!("{e}");
    assert_eq!(e.line, 9, "{e}");
}

#[test]
fn block_with_prescribed_rotations_and_free_translations_on_spheres_equals_forward_with_locked_rotations() {
    use sinew_analyses::motion::{map_table_with, MissingCoordinate};
    use sinew_analyses::preprocess::PreparedMotion;
    let mut bare = load_osim(&data("block_bare.osim")).unwrap();
    add_ground_from_str(&mut bare, &block_toml("hunt_crossley"), Path::new("block.toml"), None).unwrap();
    // The motion: rotations constant at the defaults, translations linear (their values and
    // slopes at t = 0 are the free coordinates' initial state).
    let names: Vec<String> = bare.coordinates.iter().map(|c| c.name.clone()).collect();
    let (rot, tr0, tr_speed) = ([0.05, 0.1, -0.08], [0.0, 0.3, 0.0], [0.5, 0.0, -0.2]);
    let mut text = format!("block\nversion=1\nnRows=61\nnColumns=7\ninDegrees=no\nendheader\ntime\t{}\n", names.join("\t"));
    for k in 0..=60 {
        let t = k as f64 * 0.01;
        let row: Vec<f64> = (0..6).map(|c| if c < 3 { rot[c] } else { tr0[c - 3] + tr_speed[c - 3] * t }).collect();
        text += &format!("{t}\t{}\n", row.iter().map(|v| v.to_string()).collect::<Vec<_>>().join("\t"));
    }
    let mpath = Path::new("block_motion.mot");
    let table = sinew_model::io::table::Table::parse(&text, mpath).unwrap();
    let mapped = map_table_with(&bare, &table, mpath, false).unwrap();
    let prepared = PreparedMotion::new(&bare, &mapped, None, MissingCoordinate::Zero, mpath).unwrap();
    let hm = HybridModel::new(bare.clone());
    let (t0, t1) = (0.0, 0.6);
    let spec = HybridSpec {
        free: vec![3, 4, 5],
        so: sinew_analyses::so::SoSettings { reserve_optimal_force: Some(1.0), ..Default::default() },
        recruitment: Recruitment::OpenSimEffort,
        method: OdeMethod::Merson { accuracy: 1e-11, max_step_s: None },
        t_initial_s: t0,
        t_final_s: t1,
        report_interval_s: Some(0.1),
    };
    let h = run_hybrid(&hm, Some(&prepared), &spec, &Device::default(), &sinew_simulation::Controls::zero(0), None).unwrap();
    // Forward: the same model with the rotations locked at the motion's values.
    let mut locked = bare;
    for c in 0..3 {
        locked.coordinates[c].locked = true;
        locked.coordinates[c].default_value = rot[c];
        locked.coordinates[c].default_speed = 0.0;
    }
    let fm = HybridModel::new(locked);
    let sim = fm.simulator.as_ref().unwrap();
    let mut y0 = sim.default_state();
    let nq = sim.nq();
    y0[..6].copy_from_slice(&h.q[0]);
    y0[nq..nq + 6].copy_from_slice(&h.u[0]);
    let mut worst = 0.0f64;
    let mut max_reserve = 0.0f64;
    for (k, &t) in h.time_s.iter().enumerate().skip(1) {
        let fwd = simulate(
            sim,
            &sim.zero_controls(),
            &y0,
            &ForwardSpec { t_initial_s: t0, t_final_s: t, integrator: IntegratorOptions { accuracy: 1e-11, ..Default::default() }, equilibrate: false },
        )
        .unwrap();
        let last = fwd.states.last().unwrap();
        for c in 0..6 {
            worst = worst.max((h.q[k][c] - last[c]).abs()).max((h.u[k][c] - last[nq + c]).abs());
        }
        max_reserve = max_reserve.max(h.activation[k].iter().fold(0.0f64, |m, v| m.max(v.abs())));
    }
    let ty = h.q.last().unwrap()[4];
    println!(
        "block, rotations prescribed, translations free on 4 Hunt-Crossley spheres: ty({t1}) = {ty:.5} m, peak reserve torque {max_reserve:.2} N m; vs forward with rotations locked: max |dy| = {worst:.2e}"
    );
    // Tilted by its prescribed rotations, the block rests on its lowest corner (higher centre).
    let vy = h.u.last().unwrap()[4];
    assert!(ty > 0.03 && ty < 0.1 && vy.abs() < 1e-2, "the block should rest on the ground, ty = {ty}, vy = {vy}");
    assert!(max_reserve > 0.1, "the contact torques must be held by the rotations' reserves");
    assert!(h.status.iter().all(|s| *s == sinew_analyses::so::FrameStatus::Solved));
    assert!(worst <= 1e-9, "{worst}");
}
