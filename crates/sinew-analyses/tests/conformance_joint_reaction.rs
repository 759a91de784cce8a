//! Joint reactions of the SinglePin and DoublePendulum3D test models (gravity and inertia only,
//! no forces file) against the opensim-core std files, for every frame option of their setups.

use sinew_analyses::joint_reaction::{resolve_frame, JointReactionSolver, OnBody, ReactionRequest};
use sinew_analyses::motion::{map_table, MissingCoordinate};
use sinew_kinematics::Tree;
use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;

/// Runs the analysis on OpenSim's states and compares with the std file at matching times.
fn check(model_file: &str, states_dir: &str, std_file: &str, joints: &[&str], frames: &[&str]) -> (f64, String, usize) {
    let r = sinew_model::reference::opensim_reference();
    let d = r.join("jointreaction");
    let model = load_osim(&d.join(model_file)).unwrap();
    let states_path = std::fs::read_dir(d.join("results").join(states_dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with("_states_used.sto"))
        .unwrap();
    let table = Table::read(&states_path).unwrap();
    let states = map_table(&model, &table, &states_path).unwrap().states(&model, MissingCoordinate::Zero, &states_path).unwrap();
    let tree = Tree::new(&model);
    let requests: Vec<ReactionRequest> = joints
        .iter()
        .zip(frames)
        .map(|(j, f)| {
            let jid = model.joint_id(j).unwrap();
            let (frame, fname) = resolve_frame(&model, jid, f).unwrap();
            let child = &model.bodies[model.joints[jid.idx()].child.idx()].name;
            ReactionRequest { joint: jid, on: OnBody::Child, frame, label: format!("{j}_on_{child}_in_{fname}") }
        })
        .collect();
    let std = Table::read(&d.join(std_file)).unwrap();
    let mut solver = JointReactionSolver::new(&model, &tree);
    let mut row = Vec::new();
    let mut worst = (0.0f64, String::new(), 0usize);
    let suffix = ["fx", "fy", "fz", "mx", "my", "mz", "px", "py", "pz"];
    for (ri, &t) in std.time.iter().enumerate() {
        let Some(f) = states.time.iter().position(|x| (x - t).abs() < 1e-9) else { continue };
        solver.solve(&model, &tree, t, &states.q[f], &states.u[f], &mut |_, _| {}, &requests, &mut row);
        worst.2 += 1;
        for (k, req) in requests.iter().enumerate() {
            for (c, s) in suffix.iter().enumerate() {
                let label = format!("{}_{s}", req.label);
                let col = std.column(&label).unwrap_or_else(|| panic!("std has no column {label}"));
                let e = (row[k][c] - col[ri]).abs();
                if e > worst.0 || e.is_nan() {
                    worst = (e, format!("{label} at t={t}: sinew {} std {}", row[k][c], col[ri]), worst.2);
                }
            }
        }
    }
    worst
}

#[test]
fn single_pin_reactions_match_std() {
    let (e, at, n) = check(
        "SinglePin.osim",
        "SinglePin",
        "std_SinglePin_JointReaction_ReactionLoads.sto",
        &["pin1", "pin1", "pin1"],
        &["rod1", "pin1/rod1_offset", "ground"],
    );
    println!("SinglePin: max {e:.3e} ({at}) over {n} rows");
    assert!(n >= 300 && e < 1e-5, "{e} at {at}");
    let (e, at, n) = check(
        "SinglePin.osim",
        "SinglePin_FrameKeyword",
        "std_SinglePin_JointReaction_ReactionLoads_FrameKeyword.sto",
        &["pin1", "pin1"],
        &["child", "ground"],
    );
    println!("SinglePin frame keywords: max {e:.3e} ({at}) over {n} rows");
    assert!(n >= 300 && e < 1e-5, "{e} at {at}");
}

#[test]
fn double_pendulum_reactions_match_std() {
    let (e, at, n) =
        check("DoublePendulum3D.osim", "DoublePendulum3D", "std_DoublePendulum3D_JointReaction_ReactionLoads.sto", &["pin1", "pin2"], &["rod1", "rod2"]);
    println!("DoublePendulum3D: max {e:.3e} ({at}) over {n} rows");
    assert!(n >= 300 && e < 1e-5, "{e} at {at}");
    let (e, at, n) = check(
        "DoublePendulum3D.osim",
        "DoublePendulum3D_FrameKeyword_setup",
        "std_DoublePendulum3D_JointReaction_ReactionLoads_FrameKeyword.sto",
        &["pin1", "pin2"],
        &["child", "child"],
    );
    println!("DoublePendulum3D frame keywords: max {e:.3e} ({at}) over {n} rows");
    assert!(n >= 300 && e < 1e-5, "{e} at {at}");
}
