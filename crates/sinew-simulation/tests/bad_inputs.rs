//! Bad inputs of a forward simulation give typed errors naming the file, element, time and
//! state: controls for actuators the model lacks, initial states with a missing column, an
//! integrator that cannot meet its accuracy, non-finite derivatives. (The shipped
//! BouncingBlock ForwardTool setup's empty `<model_file/>` is tested with the setup reader in
//! sinew-analyses.)

use sinew_model::io::osim::load_osim;
use sinew_model::io::table::Table;
use sinew_simulation::controls::ControlSource;
use sinew_simulation::run::{simulate, ForwardSpec};
use sinew_simulation::{IntegratorOptions, SimError, Simulator};
use std::path::PathBuf;

fn arm26() -> Simulator {
    Simulator::new(load_osim(&sinew_model::reference::opensim_models().join("Models/Arm26/arm26.osim")).unwrap()).unwrap()
}

fn tmp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinew_sim_bad_inputs_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn controls_for_an_actuator_the_model_lacks() {
    let sim = arm26();
    let mut c = sim.zero_controls();
    let f = tmp("controls.sto", "c\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\ntime\tBIClong\tdeltoid\n0\t0.5\t0.1\n1\t0.5\t0.1\n");
    match c.add_file(sim.actuator_names(), &f) {
        Err(SimError::UnknownActuator { name, source_name, known }) => {
            assert_eq!(name, "deltoid");
            assert!(source_name.ends_with("controls.sto") && known.contains("BIClong"));
        }
        other => panic!("expected UnknownActuator, got {other:?}"),
    }
    let x = tmp(
        "controls.xml",
        r#"<OpenSimDocument Version="30000"><ControlSet name="c"><objects>
<ControlLinear name="BRA.excitation"><x_nodes><ControlLinearNode><t>0</t><value>0.2</value></ControlLinearNode></x_nodes></ControlLinear>
<ControlLinear name="pectoralis.excitation"><x_nodes><ControlLinearNode><t>0</t><value>0.2</value></ControlLinearNode></x_nodes></ControlLinear>
</objects></ControlSet></OpenSimDocument>"#,
    );
    let e = c.add_file(sim.actuator_names(), &x).unwrap_err().to_string();
    assert!(e.contains("controls.xml") && e.contains("'pectoralis'"), "{e}");
    let x = tmp(
        "controls_nan.xml",
        r#"<ControlSet><objects><ControlLinear name="BRA.excitation"><x_nodes>
<ControlLinearNode><t>0</t><value>nan</value></ControlLinearNode></x_nodes></ControlLinear></objects></ControlSet>"#,
    );
    let e = c.add_file(sim.actuator_names(), &x).unwrap_err().to_string();
    assert!(e.contains("line 2") && e.contains("<value> 'nan' is not a finite number"), "{e}");
}

#[test]
fn initial_states_with_a_missing_column() {
    let sim = arm26();
    let y = sim.default_state();
    let names = sim.state_names();
    let mut header = String::from("time");
    let mut row = String::from("0");
    for (n, &i) in names.iter().zip(sim.state_name_index()) {
        if n == "/forceset/BRA/fiber_length" {
            continue;
        }
        header += &format!("\t{n}");
        row += &format!("\t{}", y[i]);
    }
    let f = tmp("states.sto", &format!("s\nversion=1\nnRows=1\nnColumns={}\ninDegrees=no\nendheader\n{header}\n{row}\n", names.len()));
    let t = Table::read(&f).unwrap();
    match sim.state_from_table(&t, 0, &f.display().to_string()) {
        Err(SimError::MissingStateColumn { column, file }) => {
            assert_eq!(column, "/forceset/BRA/fiber_length");
            assert!(file.ends_with("states.sto"));
        }
        other => panic!("expected MissingStateColumn, got {other:?}"),
    }
}

#[test]
fn an_integrator_that_cannot_meet_its_accuracy_reports_time_and_state() {
    // arm26 crosses a wrap-surface contact near t = 0.19 s, where the acceleration jumps: at
    // a minimum step of 1e-8 s the error estimate stays above 1e-9.
    let sim = arm26();
    let mut controls = sim.zero_controls();
    for (n, v) in [("TRIlong", 0.3), ("TRIlat", 0.2), ("TRImed", 0.1), ("BIClong", 0.6), ("BICshort", 0.5), ("BRA", 0.4)] {
        controls.set(sim.actuator_names(), "test", n, ControlSource::Constant(v)).unwrap();
    }
    let spec = ForwardSpec {
        t_initial_s: 0.0,
        t_final_s: 0.5,
        integrator: IntegratorOptions { accuracy: 1e-9, min_step_s: Some(1e-8), ..Default::default() },
        equilibrate: true,
    };
    match simulate(&sim, &controls, &sim.default_state(), &spec) {
        Err(SimError::StepFailed { time_s, reason, state, worst_state, state_summary, .. }) => {
            println!("failed at t = {time_s} s: {reason}; worst {worst_state}");
            assert!(time_s > 0.1 && time_s < 0.3, "{time_s}");
            assert!(reason.contains("cannot meet accuracy"), "{reason}");
            assert_eq!(state.len(), sim.ny());
            assert!(state.iter().all(|v| v.is_finite()));
            assert!(state_summary.contains("/jointset/r_elbow/r_elbow_flex/value="));
        }
        other => panic!("expected StepFailed, got {:?}", other.map(|t| t.time_s.len())),
    }
    // The same run accepting those steps (as Simbody does) finishes and counts them.
    let lenient = ForwardSpec { integrator: IntegratorOptions { accept_inaccurate_min_steps: true, ..spec.integrator }, ..spec };
    let traj = simulate(&sim, &controls, &sim.default_state(), &lenient).unwrap();
    assert!(traj.stats.inaccurate_steps > 0);
    assert_eq!(*traj.time_s.last().unwrap(), 0.5);
}

#[test]
fn non_finite_derivatives_end_in_a_step_size_underflow_not_a_hang() {
    // A control that is NaN after t = 0.1 s makes the coordinate actuator's torque NaN.
    let model = load_osim(&sinew_model::reference::opensim_models().join("Models/Pendulum/double_pendulum.osim")).unwrap();
    let sim = Simulator::new(model).unwrap();
    let mut controls = sim.zero_controls();
    controls.set(sim.actuator_names(), "test", "Torq1", ControlSource::Linear(vec![(0.0, 0.0), (0.1, 0.0), (0.1000001, f64::NAN)])).unwrap();
    let spec = ForwardSpec { t_initial_s: 0.0, t_final_s: 1.0, integrator: IntegratorOptions { accuracy: 1e-6, ..Default::default() }, equilibrate: false };
    match simulate(&sim, &controls, &sim.default_state(), &spec) {
        Err(e @ SimError::StepFailed { .. }) => {
            let SimError::StepFailed { time_s, ref reason, .. } = e else { unreachable!() };
            println!("{e}");
            assert!((0.09..=0.1000001).contains(&time_s), "{time_s}");
            assert!(reason.contains("underflow") || reason.contains("not finite"), "{reason}");
        }
        other => panic!("expected StepFailed, got {:?}", other.map(|t| t.time_s.len())),
    }
    // Bad settings are refused before running.
    let bad = ForwardSpec { integrator: IntegratorOptions { accuracy: 0.0, ..Default::default() }, ..spec };
    assert!(matches!(simulate(&sim, &controls, &sim.default_state(), &bad), Err(SimError::Settings(_))));
    let bad = ForwardSpec { t_final_s: 0.0, ..spec };
    assert!(matches!(simulate(&sim, &controls, &sim.default_state(), &bad), Err(SimError::Settings(_))));
}

#[test]
fn initial_states_take_the_row_at_or_before_the_initial_time() {
    // OpenSim's ForwardTool does not interpolate a states file: it starts from the row at the
    // initial time or the closest earlier one.
    let sim = arm26();
    let y = sim.default_state();
    let mut text = String::from("s\nversion=1\nnRows=2\nnColumns=17\ninDegrees=no\nendheader\ntime");
    for n in sim.state_names() {
        text += &format!("\t{n}");
    }
    for (t, shift) in [(0.0, 0.0), (0.1, 0.5)] {
        text += &format!("\n{t}");
        for &i in sim.state_name_index() {
            text += &format!("\t{}", y[i] + shift);
        }
    }
    text += "\n";
    let f = tmp("two_rows.sto", &text);
    let t = Table::read(&f).unwrap();
    let at = |time: f64| sinew_simulation::run::state_at_time(&sim, &t, time, "two_rows.sto").unwrap()[0];
    assert_eq!(at(0.05), y[0]);
    assert_eq!(at(0.1), y[0] + 0.5);
    assert_eq!(at(-1.0), y[0]);
    assert_eq!(at(2.0), y[0] + 0.5);
}

#[test]
fn pre_4_0_state_labels_are_read() {
    // gait2354's CMC states (OpenSim 3.x labels: `pelvis_tilt`, `pelvis_tilt_u`,
    // `glut_med1_r.activation`, `glut_med1_r.fiber_length`) for its adjusted model.
    let pipe = sinew_model::reference::opensim_models().join("Pipelines/Gait2354_Simbody/OutputReference");
    let sim = sinew_simulation::Simulator::new(sinew_model::io::osim::load_osim(&pipe.join("subject01_simbody_adjusted.osim")).unwrap()).unwrap();
    let file = pipe.join("ResultsCMC/subject01_walk1_states.sto");
    let table = sinew_model::io::table::Table::read(&file).unwrap();
    let y = sim.state_from_table(&table, 0, "states").unwrap();
    let nq = sim.nq();
    assert_eq!(y[0], table.column(&sim.model.coordinates[0].name).unwrap()[0]);
    assert_eq!(y[nq + 3], table.column(&format!("{}_u", sim.model.coordinates[3].name)).unwrap()[0]);
    let act = sim.state_names().iter().position(|n| n == "/forceset/soleus_r/activation").unwrap();
    assert_eq!(y[sim.state_name_index()[act]], table.column("soleus_r.activation").unwrap()[0]);
    let fl = sim.state_names().iter().position(|n| n == "/forceset/soleus_r/fiber_length").unwrap();
    assert_eq!(y[sim.state_name_index()[fl]], table.column("soleus_r.fiber_length").unwrap()[0]);
    assert_eq!(y.len(), table.labels.len(), "every column is a state");
}
