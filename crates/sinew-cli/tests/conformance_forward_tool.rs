//! `sinew forward` and `sinew run-tool` on ForwardTool setups, end to end: the written
//! `<name>_states.sto` ends where OpenSim 4.6 ends (reference
//! `crates/sinew-simulation/tests/data/forward_sim/`, made by
//! `scripts/make_forward_sim_reference.py`) within 1e-6 of each state's range; bad setups
//! and controls fail with messages naming the file and element.

use sinew_model::io::table::Table;
use std::path::{Path, PathBuf};
use std::process::Command;

fn reference(case: &str) -> Table {
    Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../sinew-simulation/tests/data/forward_sim/{case}_states.sto"))).unwrap()
}

fn models() -> PathBuf {
    sinew_model::reference::opensim_models().join("Models")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_forward_tool_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sinew(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap()
}

/// Largest |sinew - OpenSim| / range over the states at the final time.
fn final_difference(ours: &Table, theirs: &Table) -> (f64, String) {
    let (mut worst, mut which) = (0.0f64, String::new());
    let (i, j) = (ours.time.len() - 1, theirs.time.len() - 1);
    assert!((ours.time[i] - theirs.time[j]).abs() < 1e-12, "final times {} and {}", ours.time[i], theirs.time[j]);
    for (k, label) in theirs.labels.iter().enumerate() {
        let c = &theirs.columns[k];
        let range = c.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - c.iter().cloned().fold(f64::INFINITY, f64::min);
        let ourv = ours.column(label).unwrap_or_else(|| panic!("output lacks {label}"))[i];
        let d = (ourv - c[j]).abs() / range.max(1e-3);
        if d > worst {
            (worst, which) = (d, label.clone());
        }
    }
    (worst, which)
}

#[test]
fn run_tool_forward_setup_with_a_control_set_matches_opensim() {
    let dir = temp_dir("tug");
    let controls = dir.join("tug_controls.xml");
    std::fs::write(
        &controls,
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="30000"><ControlSet name="tug"><objects>
<ControlLinear name="muscle1.excitation"><x_nodes><ControlLinearNode><t>0</t><value>0.8</value></ControlLinearNode><ControlLinearNode><t>1</t><value>0.8</value></ControlLinearNode></x_nodes></ControlLinear>
<ControlLinear name="muscle2.excitation"><x_nodes><ControlLinearNode><t>0</t><value>0.2</value></ControlLinearNode><ControlLinearNode><t>1</t><value>0.2</value></ControlLinearNode></x_nodes></ControlLinear>
</objects></ControlSet></OpenSimDocument>"#,
    )
    .unwrap();
    let setup = dir.join("setup.xml");
    std::fs::write(
        &setup,
        format!(
            r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><ForwardTool name="tug">
  <model_file>{}</model_file><replace_force_set>false</replace_force_set><force_set_files />
  <results_directory>results</results_directory><output_precision>12</output_precision>
  <initial_time>0</initial_time><final_time>0.5</final_time>
  <solve_for_equilibrium_for_auxiliary_states>true</solve_for_equilibrium_for_auxiliary_states>
  <maximum_number_of_integrator_steps>20000</maximum_number_of_integrator_steps>
  <maximum_integrator_step_size>1</maximum_integrator_step_size><minimum_integrator_step_size>1e-12</minimum_integrator_step_size>
  <integrator_error_tolerance>1e-9</integrator_error_tolerance>
  <AnalysisSet name="Analyses"><objects /><groups /></AnalysisSet><ControllerSet name="Controllers"><objects /><groups /></ControllerSet>
  <external_loads_file /><controls_file>tug_controls.xml</controls_file><states_file /><use_specified_dt>false</use_specified_dt>
</ForwardTool></OpenSimDocument>"#,
            models().join("Tug_of_War/Tug_of_War.osim").display()
        ),
    )
    .unwrap();
    let o = sinew(&[std::ffi::OsStr::new("run-tool"), setup.as_os_str()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ours = Table::read(&dir.join("results/tug_states.sto")).unwrap();
    let (worst, which) = final_difference(&ours, &reference("tug_of_war"));
    println!("run-tool ForwardTool Tug_of_War: {} rows, final state vs OpenSim 4.6 {worst:.2e} of range ({which})", ours.time.len());
    assert!(worst < 1e-6, "{which}: {worst}");
}

#[test]
fn forward_command_with_a_controls_table_matches_opensim() {
    let dir = temp_dir("arm26");
    let controls = dir.join("arm26_controls.sto");
    std::fs::write(
        &controls,
        "arm26_controls\nversion=1\nnRows=2\nnColumns=7\ninDegrees=no\nendheader\n\
time\tTRIlong.excitation\tTRIlat.excitation\tTRImed.excitation\tBIClong.excitation\tBICshort.excitation\tBRA.excitation\n\
0\t0.3\t0.2\t0.1\t0.6\t0.5\t0.4\n1\t0.3\t0.2\t0.1\t0.6\t0.5\t0.4\n",
    )
    .unwrap();
    let model = models().join("Arm26/arm26.osim");
    let out = dir.join("out");
    let args: Vec<std::ffi::OsString> = vec![
        "forward".into(),
        "--model".into(),
        model.into(),
        "--controls".into(),
        controls.into(),
        "--t-final".into(),
        "0.5".into(),
        "--accuracy".into(),
        "1e-9".into(),
        "--precision".into(),
        "12".into(),
        "--out".into(),
        out.clone().into(),
    ];
    let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    let o = sinew(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ours = Table::read(&out.join("arm26_states.sto")).unwrap();
    let (worst, which) = final_difference(&ours, &reference("arm26"));
    println!(
        "sinew forward arm26: {} rows, final state vs OpenSim 4.6 {worst:.2e} of range ({which}); {}",
        ours.time.len(),
        String::from_utf8_lossy(&o.stdout).trim()
    );
    assert!(worst < 1e-6, "{which}: {worst}");
}

#[test]
fn bad_forward_inputs_fail_with_the_file_and_element() {
    let dir = temp_dir("bad");
    // The shipped Models/BouncingBlock/run_forward_bouncingBlock.xml has an empty <model_file/>.
    let setup = dir.join("run_forward_bouncingBlock.xml");
    std::fs::write(
        &setup,
        "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"30000\">\n<ForwardTool name=\"bouncing_block\">\n<model_file/>\n<final_time>2</final_time>\n</ForwardTool>\n</OpenSimDocument>\n",
    )
    .unwrap();
    let o = sinew(&[std::ffi::OsStr::new("run-tool"), setup.as_os_str()]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && !e.contains("panicked"), "{e}");
    assert!(e.contains("run_forward_bouncingBlock.xml:4") && e.contains("no model_file given"), "{e}");
    // Controls for an actuator the model lacks.
    let controls = dir.join("c.sto");
    std::fs::write(&controls, "c\nversion=1\nnRows=1\nnColumns=2\ninDegrees=no\nendheader\ntime\tdeltoid\n0\t1\n").unwrap();
    let model = models().join("Arm26/arm26.osim");
    let args: Vec<std::ffi::OsString> = vec![
        "forward".into(),
        "--model".into(),
        model.into(),
        "--controls".into(),
        controls.into(),
        "--t-final".into(),
        "0.1".into(),
        "--out".into(),
        dir.clone().into(),
    ];
    let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    let o = sinew(&args);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && !e.contains("panicked"), "{e}");
    assert!(e.contains("c.sto") && e.contains("'deltoid'") && e.contains("names no actuator"), "{e}");
}

/// gait2354's shipped ForwardTool setup staged as OpenSim 4.6 needs it (reference and staging:
/// `scripts/make_gait2354_forward_reference.py`), with the accuracy and minimum step replaced.
fn stage_gait2354(tag: &str, accuracy: &str, min_step: &str) -> PathBuf {
    let pipe = sinew_model::reference::opensim_models().join("Pipelines/Gait2354_Simbody");
    let dir = temp_dir(tag);
    std::fs::create_dir_all(dir.join("ResultsCMC")).unwrap();
    for f in ["gait2354_CMC_Actuators.xml", "subject01_walk1_grf.xml", "subject01_walk1_grf.mot"] {
        std::fs::copy(pipe.join(f), dir.join(f)).unwrap();
    }
    std::fs::copy(pipe.join("OutputReference/subject01_simbody_adjusted.osim"), dir.join(".osubject01_simbody_adjusted.osim")).unwrap();
    for f in ["subject01_walk1_states.sto", "subject01_walk1_controls.xml"] {
        std::fs::copy(pipe.join("OutputReference/ResultsCMC").join(f), dir.join("ResultsCMC").join(f)).unwrap();
    }
    let setup = std::fs::read_to_string(pipe.join("subject01_Setup_Forward.xml")).unwrap();
    let replace = |s: String, tag: &str, value: &str| -> String {
        let (a, b) = (format!("<{tag}>"), format!("</{tag}>"));
        let i = s.find(&a).unwrap_or_else(|| panic!("setup lacks <{tag}>")) + a.len();
        let j = i + s[i..].find(&b).unwrap();
        format!("{}{value}{}", &s[..i], &s[j..])
    };
    let setup = replace(
        replace(replace(setup, "integrator_error_tolerance", accuracy), "minimum_integrator_step_size", min_step),
        "maximum_number_of_integrator_steps",
        "300000",
    );
    std::fs::write(dir.join("setup.xml"), setup).unwrap();
    dir
}

#[test]
fn gait2354_forward_setup_matches_opensim_at_tight_accuracy() {
    // The shipped setup: CMC actuators from force_set_files (PointActuators FX-FZ,
    // TorqueActuators MX-MZ, coordinate reserves), ground reactions from external_loads_file,
    // CMC's step-wise controls from the ControlSetController's controls_file, CMC's states
    // (pre-4.0 labels) at 0.83 s, 54 Thelen2003 muscles, to 1.08 s. At the setup's accuracy
    // (5e-5, minimum step 1e-5 s) OpenSim's own final states are 9% of a range from the
    // converged ones and at 1e-9 about 1e-6, so both run at 1e-11.
    let dir = stage_gait2354("gait2354", "1e-11", "1e-14");
    let o = sinew(&[std::ffi::OsStr::new("run-tool"), dir.join("setup.xml").as_os_str()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ours = Table::read(&dir.join("ResultsForward/subject01_walk1_states.sto")).unwrap();
    let theirs = Table::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-simulation/tests/data/gait2354_forward/tighter_states.sto")).unwrap();
    let (worst, which) = final_difference(&ours, &theirs);
    println!("run-tool gait2354 ForwardTool at 1e-11: {} rows, final state vs OpenSim 4.6 {worst:.2e} of range ({which})", ours.time.len());
    assert!(worst < 1e-6, "{which}: {worst}");
}

#[test]
fn gait2354_setup_with_an_enabled_correction_controller_or_missing_loads_is_refused() {
    // An enabled CorrectionController is not simulated: refused with its line.
    let dir = stage_gait2354("gait2354_bad", "5e-5", "1e-5");
    let setup = std::fs::read_to_string(dir.join("setup.xml")).unwrap();
    let i = setup.find("<CorrectionController").unwrap();
    let j = i + setup[i..].find("<isDisabled> true </isDisabled>").unwrap();
    let enabled = format!("{}<isDisabled> false </isDisabled>{}", &setup[..j], &setup[j + "<isDisabled> true </isDisabled>".len()..]);
    std::fs::write(dir.join("enabled.xml"), enabled).unwrap();
    let o = sinew(&[std::ffi::OsStr::new("run-tool"), dir.join("enabled.xml").as_os_str()]);
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{err}");
    assert!(!o.status.success() && err.contains("CorrectionController") && err.contains("enabled.xml"), "{err}");
    // A missing ground-reaction data file: the error names it.
    std::fs::remove_file(dir.join("subject01_walk1_grf.mot")).unwrap();
    let o = sinew(&[std::ffi::OsStr::new("run-tool"), dir.join("setup.xml").as_os_str()]);
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{err}");
    assert!(!o.status.success() && err.contains("subject01_walk1_grf"), "{err}");
}
