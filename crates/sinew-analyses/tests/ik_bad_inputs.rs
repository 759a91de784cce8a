//! Bad inputs to marker IK: markers the model lacks, tasks naming absent markers, missing (NaN)
//! markers and rows, an empty trial, units (mm vs m, no Units header), a time range outside the
//! trial, an unknown coordinate task. Each gives a warning or a typed error naming the file.

use sinew_analyses::ik::tool::{run_inverse_kinematics, IkSettings, IkToolError};
use sinew_analyses::ik::{CoordinateTaskValue, IkTask};
use sinew_model::io::osim::load_osim;
use sinew_model::io::trc::MarkerTrajectories;
use sinew_model::reference::opensim_models;
use sinew_model::Model;
use std::path::Path;

fn leg39() -> (Model, MarkerTrajectories) {
    let m = load_osim(&opensim_models().join("Models/Leg39/leg39.osim")).unwrap();
    let t = MarkerTrajectories::read(&opensim_models().join("Pipelines/Leg39/leg39_swing_short.trc")).unwrap();
    (m, t)
}

/// `.trc` text of trajectories in the given units (positions scaled from metres).
fn trc_text(t: &MarkerTrajectories, units: &str, with_units: bool) -> String {
    let k = match units {
        "mm" => 1e3,
        "cm" => 1e2,
        _ => 1.0,
    };
    let mut s = String::from("PathFileType\t4\t(X/Y/Z)\tx.trc\n");
    if with_units {
        s += &format!("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n60\t60\t{}\t{}\t{units}\n", t.time_s.len(), t.marker_names.len());
    } else {
        s += &format!("DataRate\tCameraRate\tNumFrames\tNumMarkers\n60\t60\t{}\t{}\n", t.time_s.len(), t.marker_names.len());
    }
    s += "Frame#\tTime";
    for n in &t.marker_names {
        s += &format!("\t{n}\t\t");
    }
    s += "\n\t";
    for i in 1..=t.marker_names.len() {
        s += &format!("\tX{i}\tY{i}\tZ{i}");
    }
    s += "\n\n";
    for (r, time) in t.time_s.iter().enumerate() {
        s += &format!("{}\t{time}", r + 1);
        for p in &t.positions_m[r] {
            match p {
                Some(p) => s += &format!("\t{:.17e}\t{:.17e}\t{:.17e}", p.x * k, p.y * k, p.z * k),
                None => s += "\t\t\t",
            }
        }
        s += "\n";
    }
    s
}

#[test]
fn markers_the_model_lacks_and_tasks_naming_absent_markers_are_warned() {
    let (m, t) = leg39();
    let lacking: Vec<&String> = t.marker_names.iter().filter(|n| !m.markers.iter().any(|mk| &&mk.name == n)).collect();
    assert!(!lacking.is_empty());
    let run = run_inverse_kinematics(&m, &t, None, &IkSettings::default()).unwrap();
    let w = run.warnings.join("\n");
    println!("{w}");
    assert!(w.contains("leg39_swing_short.trc") && w.contains(&format!("'{}'", lacking[0])), "{w}");
    assert_eq!(run.marker_names.len(), t.marker_names.len() - lacking.len());
    // A task naming a marker the trial does not have: warned with the setup line, not tracked.
    let mut tasks: Vec<IkTask> = m.markers.iter().map(|mk| IkTask::Marker { name: mk.name.clone(), apply: true, weight: 1.0, line: 3 }).collect();
    tasks.push(IkTask::Marker { name: "No.Such.Marker".into(), apply: true, weight: 5.0, line: 42 });
    let s = IkSettings { tasks, setup_file: Some("ik_setup.xml".into()), ..IkSettings::default() };
    let run2 = run_inverse_kinematics(&m, &t, None, &s).unwrap();
    let w = run2.warnings.join("\n");
    assert!(w.contains("ik_setup.xml") && w.contains("'No.Such.Marker' (line 42)") && w.contains("leg39_swing_short.trc"), "{w}");
    // Same markers, same weights: the same answer.
    for (a, b) in run.q.iter().zip(&run2.q) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-9);
        }
    }
    // No tracked marker in the model at all: a typed error naming the file.
    let s = IkSettings { tasks: vec![IkTask::Marker { name: lacking[0].clone(), apply: true, weight: 1.0, line: 1 }], ..IkSettings::default() };
    let e = run_inverse_kinematics(&m, &t, None, &s).unwrap_err();
    assert!(matches!(e, IkToolError::NoMarkersInCommon { .. }) && e.to_string().contains("leg39_swing_short.trc"), "{e}");
}

#[test]
fn missing_markers_are_dropped_from_their_frame() {
    let (m, mut t) = leg39();
    let full = run_inverse_kinematics(&m, &t, None, &IkSettings::default()).unwrap();
    let used: Vec<usize> = full.marker_names.iter().map(|n| t.marker_index(n).unwrap()).collect();
    // Frame 3 loses one tracked marker; frame 5 loses all of them (a NaN row).
    t.positions_m[3][used[0]] = None;
    for &c in &used {
        t.positions_m[5][c] = None;
    }
    let text = trc_text(&t, "mm", true);
    let t2 = MarkerTrajectories::parse(&text, Path::new("nan_rows.trc")).unwrap();
    assert!(t2.positions_m[3][used[0]].is_none());
    let run = run_inverse_kinematics(&m, &t2, None, &IkSettings::default()).unwrap();
    // Frame 3: the missing marker's error is 0 (as Simbody reports it) and the RMS divides by all markers in use.
    let nm = run.marker_names.len() as f64;
    assert!((run.marker_errors[3][1] - (run.marker_errors[3][0] / nm).sqrt()).abs() < 1e-15);
    assert!(run.q[3].iter().all(|v| v.is_finite()));
    assert!(run.q[3] != full.q[3], "dropping a marker changes the frame's solution");
    // Frame 5: nothing observed; the pose of frame 4 is kept, with a warning naming file and time.
    assert_eq!(run.q[5], run.q[4]);
    assert_eq!(run.marker_errors[5][0], 0.0);
    let w = run.warnings.join("\n");
    assert!(w.contains("nan_rows.trc") && w.contains(&format!("t = {} s", t2.time_s[5])), "{w}");
    // Other frames still match the full solve closely (warm start from a different pose only).
    for f in [0, 1, 2] {
        for (a, b) in run.q[f].iter().zip(&full.q[f]) {
            assert!((a - b).abs() < 1e-9);
        }
    }
}

#[test]
fn units_and_empty_trials() {
    let (m, t) = leg39();
    let in_m = MarkerTrajectories::parse(&trc_text(&t, "m", true), Path::new("m.trc")).unwrap();
    let in_mm = MarkerTrajectories::parse(&trc_text(&t, "mm", true), Path::new("mm.trc")).unwrap();
    let a = run_inverse_kinematics(&m, &in_m, None, &IkSettings::default()).unwrap();
    let b = run_inverse_kinematics(&m, &in_mm, None, &IkSettings::default()).unwrap();
    let d = a.q.iter().flatten().zip(b.q.iter().flatten()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    println!("mm vs m trial: max |dq| {d:e}");
    assert!(d < 1e-9);
    // No Units in the header: refused (a mm trial would otherwise be read as metres).
    let e = MarkerTrajectories::parse(&trc_text(&t, "mm", false), Path::new("nounits.trc")).unwrap_err().to_string();
    assert!(e.contains("nounits.trc") && e.contains("Units"), "{e}");
    // A trial with a header and no rows.
    let text = trc_text(&t, "mm", true);
    let header: String = text.lines().take(6).map(|l| format!("{l}\n")).collect();
    let e = MarkerTrajectories::parse(&header, Path::new("empty.trc")).unwrap_err().to_string();
    assert!(e.contains("empty.trc") && e.contains("no data rows"), "{e}");
    // Built in memory with no rows: the IK run's own typed error.
    let mut empty = t.clone();
    empty.time_s.clear();
    empty.frame.clear();
    empty.positions_m.clear();
    let e = run_inverse_kinematics(&m, &empty, None, &IkSettings::default()).unwrap_err();
    assert!(matches!(e, IkToolError::EmptyTrial { .. }) && e.to_string().contains("leg39_swing_short.trc"), "{e}");
}

#[test]
fn time_range_outside_the_trial_and_unknown_coordinate_tasks_are_errors() {
    let (m, t) = leg39();
    let s = IkSettings { time_range_s: (5.0, 6.0), ..IkSettings::default() };
    let e = run_inverse_kinematics(&m, &t, None, &s).unwrap_err();
    assert!(matches!(e, IkToolError::TimeRangeOutside { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("leg39_swing_short.trc") && msg.contains("5..6"), "{msg}");
    // A range inside: only its frames.
    let (t0, t1) = (t.time_s[2], t.time_s[6]);
    let s = IkSettings { time_range_s: (t0 + 1e-4, t1 - 1e-4), ..IkSettings::default() };
    let run = run_inverse_kinematics(&m, &t, None, &s).unwrap();
    assert_eq!((run.time_s[0], *run.time_s.last().unwrap(), run.time_s.len()), (t0, t1, 5));
    let tasks = vec![IkTask::Coordinate { name: "no_such_angle".into(), apply: true, weight: 1.0, value: CoordinateTaskValue::Default, line: 17 }];
    let s = IkSettings { tasks, setup_file: Some("setup.xml".into()), ..IkSettings::default() };
    let e = run_inverse_kinematics(&m, &t, None, &s).unwrap_err().to_string();
    assert!(e.contains("setup.xml:17") && e.contains("no_such_angle"), "{e}");
    // A coordinate target far away pulls its (free) coordinate.
    let tasks = vec![IkTask::Coordinate { name: "hip_angle_r".into(), apply: true, weight: 1e4, value: CoordinateTaskValue::Manual(0.3), line: 9 }];
    let run = run_inverse_kinematics(&m, &t, None, &IkSettings { tasks, ..IkSettings::default() }).unwrap();
    let k = m.coord_id("hip_angle_r").unwrap().idx();
    assert!((run.q[0][k] - 0.3).abs() < 1e-3, "{}", run.q[0][k]);
}

#[test]
fn from_file_coordinate_tasks_follow_the_file_and_need_one() {
    let (m, t) = leg39();
    let k = m.coord_id("hip_angle_r").unwrap().idx();
    // A coordinate file in degrees: hip_angle_r ramps from 10 to 23.5 deg over the trial.
    let n = t.time_s.len();
    let deg: Vec<f64> = (0..n).map(|i| 10.0 + 1.5 * i as f64).collect();
    let mut text = format!("coords\nversion=1\nnRows={n}\nnColumns=2\ninDegrees=yes\nendheader\ntime\thip_angle_r\n");
    for (ti, v) in t.time_s.iter().zip(&deg) {
        text += &format!("{ti}\t{v}\n");
    }
    let table = sinew_model::io::table::Table::parse(&text, Path::new("coords.mot")).unwrap();
    let tasks = vec![IkTask::Coordinate { name: "hip_angle_r".into(), apply: true, weight: 1e6, value: CoordinateTaskValue::FromFile, line: 8 }];
    let s = IkSettings { tasks: tasks.clone(), setup_file: Some("s.xml".into()), ..IkSettings::default() };
    let run = run_inverse_kinematics(&m, &t, Some(&table), &s).unwrap();
    for (f, v) in deg.iter().enumerate() {
        assert!((run.q[f][k].to_degrees() - v).abs() < 0.05, "frame {f}: {} vs {v}", run.q[f][k].to_degrees());
    }
    let e = run_inverse_kinematics(&m, &t, None, &s).unwrap_err().to_string();
    assert!(e.contains("s.xml:8") && e.contains("no coordinate_file"), "{e}");
    let other = sinew_model::io::table::Table::parse(&text.replace("hip_angle_r\n", "knee_angle_r\n"), Path::new("c.mot")).unwrap();
    let e = run_inverse_kinematics(&m, &t, Some(&other), &s).unwrap_err().to_string();
    assert!(e.contains("no column 'hip_angle_r'"), "{e}");
}
