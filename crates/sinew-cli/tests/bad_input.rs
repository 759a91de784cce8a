//! Bad inputs to the `sinew` binary: each must exit non-zero with a message that says what
//! and where, and never panic. Uses the project's own example model (`examples/elbow`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn example_model() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/elbow/elbow.osim")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_bad_input_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the binary; asserts failure without a panic and returns stderr.
fn fails(args: &[&std::ffi::OsStr]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "expected failure of {args:?}; stdout {}", String::from_utf8_lossy(&o.stdout));
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    stderr
}

/// An AnalyzeTool setup on `model` reading `q.mot`, with `extra` elements (from line 6) and the
/// `analyses` (from line 8).
fn analyze_setup(model: &Path, extra: &str, analyses: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <AnalyzeTool name="elbow">
    <model_file>{}</model_file>
    <coordinates_file>q.mot</coordinates_file>
    {extra}
    <AnalysisSet name="Analyses"><objects>
      {analyses}
    </objects></AnalysisSet>
  </AnalyzeTool>
</OpenSimDocument>
"#,
        model.display()
    )
}

fn motion(rows: &[(f64, f64)]) -> String {
    let mut s = format!("m\nversion=1\nnRows={}\nnColumns=2\ninDegrees=yes\nendheader\ntime\telbow_flexion\n", rows.len());
    for (t, q) in rows {
        s += &format!("{t}\t{q}\n");
    }
    s
}

#[test]
fn motion_with_irregular_or_too_short_time_is_refused() {
    let d = temp_dir("motion");
    let model = example_model();
    let out = d.join("id.sto");
    // A repeated time.
    let p = d.join("repeated_time.mot");
    std::fs::write(&p, motion(&[(0.0, 10.0), (0.01, 11.0), (0.02, 12.0), (0.02, 13.0), (0.04, 14.0), (0.05, 15.0)])).unwrap();
    let e = fails(&["inverse-dynamics".as_ref(), "--model".as_ref(), model.as_os_str(), "--motion".as_ref(), p.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(e.contains("repeated_time.mot:11:") && e.contains("strictly increasing"), "{e}");
    // A time step too small to resample at before filtering.
    let p = d.join("tiny_step.mot");
    std::fs::write(&p, motion(&[(0.0, 10.0), (1e-17, 11.0), (0.02, 12.0), (0.03, 13.0), (0.04, 14.0), (0.05, 15.0)])).unwrap();
    for cmd in ["inverse-dynamics", "joint-reaction"] {
        let target = if cmd == "joint-reaction" { d.clone() } else { out.clone() };
        let e = fails(&[
            cmd.as_ref(),
            "--model".as_ref(),
            model.as_os_str(),
            "--motion".as_ref(),
            p.as_os_str(),
            "--lowpass-hz".as_ref(),
            "6".as_ref(),
            "--out".as_ref(),
            target.as_os_str(),
        ]);
        assert!(e.contains("tiny_step.mot") && e.contains("time step"), "{cmd}: {e}");
    }
    // Too few rows to spline (and filter).
    let p = d.join("short.mot");
    std::fs::write(&p, motion(&[(0.0, 10.0), (0.01, 11.0), (0.02, 12.0)])).unwrap();
    let e = fails(&[
        "inverse-dynamics".as_ref(),
        "--model".as_ref(),
        model.as_os_str(),
        "--motion".as_ref(),
        p.as_os_str(),
        "--lowpass-hz".as_ref(),
        "6".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(e.contains("short.mot") && e.contains("3"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn external_load_on_a_missing_body_is_refused() {
    let d = temp_dir("extload");
    let model = example_model();
    let mot = d.join("q.mot");
    std::fs::write(&mot, motion(&(0..20).map(|i| (i as f64 * 0.01, 90.0 + i as f64)).collect::<Vec<_>>())).unwrap();
    std::fs::write(d.join("load.mot"), "load\nversion=1\nnRows=2\nnColumns=4\ninDegrees=no\nendheader\ntime\tfx\tfy\tfz\n0\t0\t-20\t0\n1\t0\t-20\t0\n")
        .unwrap();
    let xml = d.join("loads.xml");
    std::fs::write(
        &xml,
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <ExternalLoads name="held">
    <objects>
      <ExternalForce name="weight">
        <applied_to_body>hand</applied_to_body>
        <force_identifier>f</force_identifier>
      </ExternalForce>
    </objects>
    <datafile>load.mot</datafile>
  </ExternalLoads>
</OpenSimDocument>
"#,
    )
    .unwrap();
    let out = d.join("id.sto");
    let e = fails(&[
        "inverse-dynamics".as_ref(),
        "--model".as_ref(),
        model.as_os_str(),
        "--motion".as_ref(),
        mot.as_os_str(),
        "--external-loads".as_ref(),
        xml.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(e.contains("loads.xml:6:") && e.contains("'hand'") && e.contains("forearm"), "{e}");
    // The same file with the right body runs.
    std::fs::write(&xml, std::fs::read_to_string(&xml).unwrap().replace(">hand<", ">forearm<")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args([
            "inverse-dynamics".as_ref(),
            "--model".as_ref(),
            model.as_os_str(),
            "--motion".as_ref(),
            mot.as_os_str(),
            "--external-loads".as_ref(),
            xml.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn setup_with_an_unsupported_option_is_refused() {
    let d = temp_dir("setup");
    let model = example_model();
    let setup = |extra: &str| {
        analyze_setup(
            &model,
            &format!("<initial_time>0</initial_time>\n    <final_time>0.1</final_time>\n    {extra}"),
            r#"<StaticOptimization name="StaticOptimization"><use_muscle_physiology>true</use_muscle_physiology></StaticOptimization>"#,
        )
    };
    std::fs::write(d.join("q.mot"), motion(&(0..20).map(|i| (i as f64 * 0.01, 90.0 + i as f64)).collect::<Vec<_>>())).unwrap();
    let p = d.join("setup.xml");
    for (extra, expect) in [("<speeds_file>u.sto</speeds_file>", "speeds_file"), ("<use_fancy_integrator>yes</use_fancy_integrator>", "use_fancy_integrator")] {
        std::fs::write(&p, setup(extra)).unwrap();
        let e = fails(&["run-tool".as_ref(), p.as_os_str(), "--out".as_ref(), d.join("out").as_os_str()]);
        assert!(e.contains("setup.xml:8:") && e.contains(expect), "{e}");
    }
    // A force-set file naming a coordinate the model does not have names that file and line.
    std::fs::write(d.join("acts.xml"), ACTUATORS.replace("{COORD}", "knee").replace("{BODY}", "forearm")).unwrap();
    std::fs::write(&p, setup("<force_set_files>acts.xml</force_set_files>")).unwrap();
    let e = fails(&["run-tool".as_ref(), p.as_os_str(), "--out".as_ref(), d.join("out").as_os_str()]);
    assert!(e.contains("acts.xml:5:") && e.contains("'knee'"), "{e}");
    // An unsupported analysis type names its element and line.
    std::fs::write(
        &p,
        setup("").replace(
            "<StaticOptimization name=\"StaticOptimization\"><use_muscle_physiology>true</use_muscle_physiology></StaticOptimization>",
            "<BodyKinematics name=\"bk\"/>",
        ),
    )
    .unwrap();
    let e = fails(&["run-tool".as_ref(), p.as_os_str()]);
    assert!(e.contains("setup.xml:10:") && e.contains("BodyKinematics"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_coordinate_value_no_joint_can_take_names_its_row_and_column() {
    let d = temp_dir("huge");
    let model = example_model();
    let p = d.join("huge.mot");
    let mut rows: Vec<(f64, f64)> = (0..20).map(|i| (i as f64 * 0.01, 90.0 + i as f64)).collect();
    rows[5].1 = 1e308;
    std::fs::write(&p, motion(&rows)).unwrap();
    let out = d.join("so");
    let e =
        fails(&["static-optimization".as_ref(), "--model".as_ref(), model.as_os_str(), "--motion".as_ref(), p.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(e.contains("huge.mot") && e.contains("'elbow_flexion'") && e.contains("data row 6") && !e.contains("abscissae"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn static_optimization_whose_every_frame_fails_exits_non_zero() {
    let d = temp_dir("allfail");
    let model = example_model();
    // 1e6 deg/s^2 of elbow acceleration: no muscle of the model can produce it (no reserves).
    let p = d.join("violent.mot");
    std::fs::write(&p, motion(&(0..60).map(|i| (i as f64 * 0.001, 0.5e6 * (i as f64 * 0.001).powi(2))).collect::<Vec<_>>())).unwrap();
    let out = d.join("so");
    let e =
        fails(&["static-optimization".as_ref(), "--model".as_ref(), model.as_os_str(), "--motion".as_ref(), p.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(e.contains("violent.mot") && e.contains("every one of the 60 frames failed") && e.contains("infeasible"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A ForceSet file with a reserve on `{COORD}` (line 5) and a residual force on `{BODY}` (line 8).
const ACTUATORS: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><ForceSet name="acts">
  <objects>
    <CoordinateActuator name="reserve">
      <coordinate>{COORD}</coordinate><optimal_force>10</optimal_force>
    </CoordinateActuator>
    <PointActuator name="FY">
      <body>{BODY}</body><direction>0 1 0</direction><force_is_global>true</force_is_global>
    </PointActuator>
  </objects>
</ForceSet></OpenSimDocument>
"#;

#[test]
fn static_optimization_with_bad_actuators_or_ground_reactions_is_refused() {
    let d = temp_dir("so_inputs");
    let model = example_model();
    let mot = d.join("q.mot");
    std::fs::write(&mot, motion(&(0..20).map(|i| (i as f64 * 0.01, 90.0 + i as f64)).collect::<Vec<_>>())).unwrap();
    let acts = d.join("acts.xml");
    let out = d.join("out");
    let so = |extra: &[&std::ffi::OsStr]| {
        let mut a: Vec<&std::ffi::OsStr> = vec![
            "static-optimization".as_ref(),
            "--model".as_ref(),
            model.as_os_str(),
            "--motion".as_ref(),
            mot.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ];
        a.extend_from_slice(extra);
        a.into_iter().map(|s| s.to_os_string()).collect::<Vec<_>>()
    };
    let run = |args: Vec<std::ffi::OsString>| fails(&args.iter().map(|s| s.as_os_str()).collect::<Vec<_>>());
    // A residual on a body the model does not have: file, line, body, the model's bodies.
    std::fs::write(&acts, ACTUATORS.replace("{COORD}", "elbow_flexion").replace("{BODY}", "pelvis")).unwrap();
    let e = run(so(&["--actuators".as_ref(), acts.as_os_str()]));
    assert!(e.contains("acts.xml:8:") && e.contains("'pelvis'") && e.contains("forearm"), "{e}");
    // A reserve on a missing coordinate.
    std::fs::write(&acts, ACTUATORS.replace("{COORD}", "knee_angle_r").replace("{BODY}", "forearm")).unwrap();
    let e = run(so(&["--actuators".as_ref(), acts.as_os_str()]));
    assert!(e.contains("acts.xml:5:") && e.contains("'knee_angle_r'"), "{e}");
    // Ground reactions whose file lacks the columns the ExternalForce names.
    std::fs::write(
        d.join("grf.mot"),
        "grf\nversion=1\nnRows=2\nnColumns=4\ninDegrees=no\nendheader\ntime\tground_force_vx\tground_force_vy\tground_force_vz\n0\t0\t-20\t0\n1\t0\t-20\t0\n",
    )
    .unwrap();
    let xml = d.join("grf.xml");
    std::fs::write(
        &xml,
        "<OpenSimDocument Version=\"40000\"><ExternalLoads name=\"grf\"><objects>\n<ExternalForce name=\"right\"><applied_to_body>forearm</applied_to_body>\n<force_identifier>ground_force_v</force_identifier>\n<point_identifier>ground_force_p</point_identifier>\n</ExternalForce></objects><datafile>grf.mot</datafile></ExternalLoads></OpenSimDocument>\n",
    )
    .unwrap();
    let e = run(so(&["--external-loads".as_ref(), xml.as_os_str()]));
    assert!(e.contains("grf.xml:4:") && e.contains("'ground_force_p'") && e.contains("found 0"), "{e}");
    // The good files run.
    std::fs::write(&xml, std::fs::read_to_string(&xml).unwrap().replace("<point_identifier>ground_force_p</point_identifier>", "")).unwrap();
    std::fs::write(&acts, ACTUATORS.replace("{COORD}", "elbow_flexion").replace("{BODY}", "forearm")).unwrap();
    let args = so(&["--external-loads".as_ref(), xml.as_os_str(), "--actuators".as_ref(), acts.as_os_str()]);
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(&args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn muscle_analysis_lists_and_defaults_templates_name_file_line_and_element() {
    let d = temp_dir("ma_setup");
    let model = example_model();
    let setup = |extra: &str, coords: &str| {
        let ma = format!("<MuscleAnalysis name=\"MuscleAnalysis\">\n        <moment_arm_coordinate_list>{coords}</moment_arm_coordinate_list><compute_moments>true</compute_moments></MuscleAnalysis>");
        analyze_setup(&model, extra, &ma)
    };
    std::fs::write(d.join("q.mot"), motion(&(0..20).map(|i| (i as f64 * 0.01, 90.0 + i as f64)).collect::<Vec<_>>())).unwrap();
    let p = d.join("setup.xml");
    // A coordinate the model does not have: the list's line and element.
    std::fs::write(&p, setup("", "elbow_flexion knee_angle_r")).unwrap();
    let e = fails(&["run-tool".as_ref(), p.as_os_str(), "--out".as_ref(), d.join("out").as_os_str()]);
    assert!(e.contains("setup.xml:9: <moment_arm_coordinate_list>") && e.contains("'knee_angle_r'"), "{e}");
    // A <defaults> template that would fill a property the model's coordinate omits: the model's
    // file, line and element, and where the template is.
    let template = "<defaults><Coordinate name=\"default\"><is_free_to_satisfy_constraints>true</is_free_to_satisfy_constraints></Coordinate></defaults>";
    std::fs::write(&p, setup(template, "all")).unwrap();
    let e = fails(&["run-tool".as_ref(), p.as_os_str(), "--out".as_ref(), d.join("out").as_os_str()]);
    assert!(
        e.contains("elbow.osim:81: <Coordinate name=\"elbow_flexion\">") && e.contains("omits <is_free_to_satisfy_constraints>") && e.contains("setup.xml:6"),
        "{e}"
    );
    // A template the model does not depend on is accepted (and noted).
    let template = "<defaults><Coordinate name=\"default\"><clamped>true</clamped></Coordinate></defaults>";
    std::fs::write(&p, setup(&format!("<input_directory />{template}"), "all")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(["run-tool".as_ref(), p.as_os_str(), "--out".as_ref(), d.join("out").as_os_str()]).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("setup.xml:6: <input_directory> is ignored") && stderr.contains("setup.xml:6: <defaults> (Coordinate) has no effect"), "{stderr}");
    assert!(d.join("out/elbow_MuscleAnalysis_MomentArm_elbow_flexion.sto").is_file());
    let _ = std::fs::remove_dir_all(&d);
}
