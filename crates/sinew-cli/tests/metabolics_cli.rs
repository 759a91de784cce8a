//! `sinew metabolics` on forward-simulation states: OpenSim 4.6's own forward run of
//! Tug_of_War_Millard (crates/sinew-simulation/tests/data/forward_sim/tug_of_war_millard_states.sto,
//! states by OpenSim path, constant excitations LeftMuscle 0.8, RightMuscle 0.2) with the
//! Umberger2010 probe of crates/sinew-simulation/tests/data/metabolics/tug_probeset.xml spliced
//! into the model; reference forward_tug_millard_probes.sto, both written by
//! `scripts/make_metabolics_reference.py`. Every value within 1e-6 relative (1 W floor) in the
//! ProbeReporter layout; bad inputs exit with a message naming the file and element.

use sinew_model::io::table::Table;
use sinew_model::reference::opensim_models;
use std::path::{Path, PathBuf};
use std::process::Command;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-simulation/tests/data").join(rel)
}

fn sinew(args: &[&std::ffi::OsStr]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// A temp folder with the model (probe spliced in, `edit` applied) and a constant controls file.
fn setup(tag: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sinew_metabolics_cli_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let text = std::fs::read_to_string(opensim_models().join("Models/Tug_of_War/Tug_of_War_Millard.osim")).unwrap();
    let probes = std::fs::read_to_string(data("metabolics/tug_probeset.xml")).unwrap();
    let (a, b) = (text.find("<ProbeSet").unwrap(), text.find("</ProbeSet>").unwrap() + "</ProbeSet>".len());
    std::fs::write(d.join("tug.osim"), edit(format!("{}{}{}", &text[..a], probes.trim(), &text[b..]))).unwrap();
    let mut c = String::from("controls\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\ntime\tLeftMuscle\tRightMuscle\n");
    c.push_str("0\t0.8\t0.2\n10\t0.8\t0.2\n");
    std::fs::write(d.join("controls.sto"), c).unwrap();
    d
}

#[test]
fn metabolics_on_forward_states_match_opensim_46() {
    let d = setup("ok", |t| t);
    let states = data("forward_sim/tug_of_war_millard_states.sto");
    let out = d.join("out");
    let (ok, stdout, stderr) = sinew(&[
        "metabolics".as_ref(),
        "--model".as_ref(),
        d.join("tug.osim").as_os_str(),
        "--states".as_ref(),
        states.as_os_str(),
        "--controls".as_ref(),
        d.join("controls.sto").as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--name".as_ref(),
        "tug".as_ref(),
        "--precision".as_ref(),
        "14".as_ref(),
    ]);
    assert!(ok, "{stdout}{stderr}");
    let path = out.join("tug_ProbeReporter_probes.sto");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("ModelProbes\nversion=1\n"), "{}", &text[..80]);
    let got = Table::read(&path).unwrap();
    let reference = Table::read(&data("metabolics/forward_tug_millard_probes.sto")).unwrap();
    assert_eq!(got.labels, reference.labels);
    assert_eq!(got.time.len(), reference.time.len());
    let mut worst = 0.0f64;
    for (c, label) in got.labels.iter().enumerate() {
        for r in 0..got.time.len() {
            let (have, want) = (got.columns[c][r], reference.columns[c][r]);
            let rel = (have - want).abs() / want.abs().max(1.0);
            worst = worst.max(rel);
            assert!(rel <= 1e-6, "{label} at t = {}: sinew {have}, OpenSim {want}", got.time[r]);
        }
    }
    println!("forward_tug_millard via `sinew metabolics`: worst relative difference {worst:.3e}");
}

#[test]
fn metabolics_bad_inputs_name_the_file_and_element() {
    let states = data("forward_sim/tug_of_war_millard_states.sto");
    // A probe naming a muscle the model lacks.
    let d = setup("bad_muscle", |t| t.replacen("MetabolicMuscleParameter name=\"RightMuscle\"", "MetabolicMuscleParameter name=\"MiddleMuscle\"", 1));
    let (ok, _, stderr) = sinew(&[
        "metabolics".as_ref(),
        "--model".as_ref(),
        d.join("tug.osim").as_os_str(),
        "--states".as_ref(),
        states.as_os_str(),
        "--out".as_ref(),
        d.join("o").as_os_str(),
    ]);
    assert!(!ok && stderr.contains("tug.osim") && stderr.contains("MiddleMuscle"), "{stderr}");
    // States without a muscle's fibre length.
    let d = setup("bad_states", |t| t);
    let s = std::fs::read_to_string(&states).unwrap().replace("/forceset/LeftMuscle/fiber_length", "/forceset/LeftMuscle/fibre");
    std::fs::write(d.join("states.sto"), s).unwrap();
    let (ok, _, stderr) = sinew(&[
        "metabolics".as_ref(),
        "--model".as_ref(),
        d.join("tug.osim").as_os_str(),
        "--states".as_ref(),
        d.join("states.sto").as_os_str(),
        "--out".as_ref(),
        d.join("o").as_os_str(),
    ]);
    assert!(!ok && stderr.contains("states.sto") && stderr.contains("/forceset/LeftMuscle/fiber_length"), "{stderr}");
    // A model without probes.
    let d = setup("no_probe", |t| {
        let (a, b) = (t.find("<ProbeSet").unwrap(), t.find("</ProbeSet>").unwrap() + "</ProbeSet>".len());
        format!("{}{}", &t[..a], &t[b..])
    });
    let (ok, _, stderr) = sinew(&[
        "metabolics".as_ref(),
        "--model".as_ref(),
        d.join("tug.osim").as_os_str(),
        "--states".as_ref(),
        states.as_os_str(),
        "--out".as_ref(),
        d.join("o").as_os_str(),
    ]);
    assert!(!ok && stderr.contains("no enabled probe"), "{stderr}");
}
