//! Study inputs that must not break the study layer: each gives an error naming the file, the
//! line and the element (no panic, no huge allocation, no run past its limit), or a design
//! that cannot be evaluated never becomes the best. The studies run on the project's elbow
//! model (examples/elbow/).

use sinew_design::run::run_study;
use sinew_design::runner::Engine;
use sinew_design::study::{Limits, Study};
use std::path::{Path, PathBuf};

/// A study "file" next to the elbow example, so `elbow.osim` and its motion resolve.
fn origin() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/elbow/bad_study.toml")
}

/// The elbow exotendon study with `edit` applied (`(from, to)` text replacements).
fn study_text(edits: &[(&str, &str)]) -> String {
    let mut t = BASE.to_string();
    for (from, to) in edits {
        assert!(t.contains(from), "{from} not in the base study");
        t = t.replacen(from, to, 1);
    }
    t
}

const BASE: &str = r#"[study]
name = "elbow_band"
model = "elbow.osim"
exponent = 2

[[motion]]
name = "flexion"
file = "elbow_flexion.mot"

[[device]]
name = "band"
kind = "exotendon"
stiffness_npm = 2000.0
rest_length_m = "$rest"
point = [
  { body = "humerus", location_m = [0.05, -0.10, 0.0] },
  { body = "forearm", location_m = [0.04, -0.12, 0.0] },
]

[[variable]]
name = "rest"
range = [0.05, 0.45]
steps = 3

[objective]
kind = "muscle_effort"
"#;

/// The problems of an invalid study, printed; panics if it is accepted.
fn problems(text: &str) -> String {
    let e = Study::from_toml_str(text, &origin()).err().expect("the study must be refused").problems.join("\n");
    println!("{e}");
    assert!(e.contains("bad_study.toml:"), "the file is named: {e}");
    e
}

#[test]
fn the_base_study_is_valid() {
    let s = Study::from_toml_str(BASE, &origin()).unwrap();
    assert_eq!(s.variables.len(), 1);
}

#[test]
fn huge_steps_are_refused_before_allocating() {
    let e = problems(&study_text(&[("steps = 3", "steps = 9223372036854775807")]));
    assert!(e.contains("9223372036854775807 designs") && e.contains("max_design_frames") && e.contains("--max-design-frames"), "{e}");
    let e = problems(&study_text(&[("steps = 3", "steps = 1e9")]));
    assert!(e.contains("bad_study.toml:23:") && e.contains("steps must be a whole number >= 2") && !e.contains("usize"), "{e}");
}

#[test]
fn a_grid_of_ten_billion_designs_is_refused_with_its_size() {
    let mut vars = String::new();
    let mut pts = String::new();
    for k in 0..5 {
        vars.push_str(&format!("\n[[variable]]\nname = \"v{k}\"\nrange = [0.0, 0.01]\nsteps = 100\n"));
        pts.push_str(&format!("\"$v{k}\", "));
    }
    let t = study_text(&[("stiffness_npm = 2000.0", "stiffness_npm = 2000.0\ndissipation_spm = \"$v0\""), ("[objective]", &format!("{vars}\n[objective]"))]);
    let e = problems(&t);
    assert!(e.contains("30000000000 designs") && e.contains("301 frames") && e.contains("max_design_frames"), "{e}");
    // The limit can be lifted (the study is then accepted, not run here).
    let _ = pts;
    let ok = Study::from_toml_str_with(&t, &origin(), Limits { max_design_frames: u64::MAX, ..Limits::default() });
    assert!(ok.is_ok(), "{:?}", ok.err());
}

const GENERATED: &str = r#"[[motion]]
name = "flexion"
duration_s = 2.0
rate_hz = 100.0
[[motion.coordinate]]
name = "elbow_flexion"
cosine = [10.0, 90.0]
"#;

#[test]
fn long_generated_motions_are_refused_before_allocating() {
    let file_motion = "[[motion]]\nname = \"flexion\"\nfile = \"elbow_flexion.mot\"\n";
    assert!(Study::from_toml_str(&study_text(&[(file_motion, GENERATED)]), &origin()).is_ok());
    for (from, to) in [("duration_s = 2.0", "duration_s = 1e9"), ("rate_hz = 100.0", "rate_hz = 1e9")] {
        let e = problems(&study_text(&[(file_motion, &GENERATED.replace(from, to))]));
        assert!(e.contains("bad_study.toml:6:") && e.contains("frames, more than the limit of 1000000") && e.contains("max_motion_frames"), "{e}");
    }
}

#[test]
fn out_of_domain_exponents_are_refused() {
    for p in ["0", "-1", "nan", "2000"] {
        let e = problems(&study_text(&[("exponent = 2", &format!("exponent = {p}"))]));
        assert!(e.contains("bad_study.toml:4:") && e.contains("exponent must be a number from 1 to 20"), "{p}: {e}");
    }
}

#[test]
fn non_finite_device_numbers_are_refused() {
    let e = problems(&study_text(&[("stiffness_npm = 2000.0", "stiffness_npm = inf")]));
    assert!(e.contains("device 'band'") && e.contains("stiffness_npm` must be a finite number"), "{e}");
    for v in ["nan", "inf", "-inf"] {
        let e = problems(&study_text(&[("[0.04, -0.12, 0.0]", &format!("[0.04, {v}, 0.0]"))]));
        assert!(e.contains("bad_study.toml:17:") && e.contains("point 2 location_m` must be a finite number"), "{v}: {e}");
    }
    let cable = study_text(&[("kind = \"exotendon\"\nstiffness_npm = 2000.0\nrest_length_m = \"$rest\"", "kind = \"cable\"\noptimal_force_n = inf")]);
    let e = problems(&cable);
    assert!(e.contains("optimal_force_n` must be a finite number"), "{e}");
    // A cuff location of joint assistance.
    let cuff = "[[device]]\nname = \"exo\"\nkind = \"joint_assist\"\ncoordinate = \"elbow_flexion\"\nprofile = \"id_fraction\"\ngain = 0.2\npoint = [{ body = \"humerus\", location_m = [0.0, -0.1, 0.0] }, { body = \"forearm\", location_m = [0.0, nan, 0.0] }]\n\n[[variable]]";
    let e = problems(&study_text(&[("[[variable]]", cuff)]));
    assert!(e.contains("device 'exo'") && e.contains("point 2 location_m` must be a finite number"), "{e}");
}

#[test]
fn absurd_loads_are_refused() {
    let load = "[[load]]\nbody = \"forearm\"\nmass_kg = 1e30\nlocation_m = [0.0, -0.33, 0.0]\n\n[[device]]";
    let e = problems(&study_text(&[("[[device]]", load)]));
    assert!(e.contains("bad_study.toml:10:") && e.contains("mass_kg must be > 0 and <= 1000 kg, is 1000000000000000000000000000000"), "{e}");
}

#[test]
fn nan_or_all_zero_weights_are_refused() {
    for (terms, expect) in [("[[\"muscle_effort\", nan]]", "finite"), ("[[\"muscle_effort\", 0.0], [\"effort\", 0.0]]", "all weights are 0")] {
        let e = problems(&study_text(&[("kind = \"muscle_effort\"", &format!("kind = \"weighted\"\nterms = {terms}"))]));
        assert!(e.contains("bad_study.toml:25:") && e.contains(expect), "{e}");
    }
}

#[test]
fn a_duplicate_variable_is_named_as_such() {
    let e = problems(&study_text(&[("[objective]", "[[variable]]\nname = \"rest\"\nrange = [0.1, 0.2]\nsteps = 2\n\n[objective]")]));
    assert!(e.contains("bad_study.toml:25:") && e.contains("variable 'rest' is defined twice"), "{e}");
    assert!(!e.contains("Var("), "no Rust debug text: {e}");
}

#[test]
fn a_device_kind_and_its_keys_are_checked_with_their_line() {
    let e = problems(&study_text(&[("kind = \"exotendon\"", "kind = \"spring\"")]));
    assert!(e.contains("device kind 'spring' is not one of exotendon, cable, joint_assist, body_force"), "{e}");
    let e = problems(&study_text(&[("stiffness_npm = 2000.0", "stiffness_npm = 2000.0\noptimal_force_n = 5.0")]));
    assert!(e.contains("unknown field `optimal_force_n`"), "{e}");
}

/// A design whose every frame fails (an assistance torque far beyond what the muscles can
/// balance) is never the best: with no other design, the run has no best at all.
#[test]
fn a_design_whose_frames_fail_is_never_the_best() {
    let assist = "[[device]]\nname = \"exo\"\nkind = \"joint_assist\"\ncoordinate = \"elbow_flexion\"\nprofile = \"gravity_compensation\"\ngain = \"$k\"\n\n[[variable]]\nname = \"k\"\nrange = [1e5, 2e5]\nsteps = 2\n\n[objective]";
    let t = study_text(&[("[objective]", assist), ("kind = \"muscle_effort\"", "kind = \"joint_reaction_peak\"\njoint = \"elbow\"")]);
    let engine = Engine::new(Study::from_toml_str(&t, &origin()).unwrap()).unwrap();
    let run = run_study(&engine, None, &|_, _| {});
    for r in &run.rows {
        println!("design {}: score {} with {} failed frames", r.id, r.result.score, r.result.failed_frames());
        assert!(r.result.failed_frames() > 0);
    }
    assert!(run.best.is_none(), "a design with failed frames was chosen as best");
}

#[test]
fn search_numbers_are_whole_numbers_with_their_line() {
    for (key, v) in [("budget", "1e9"), ("population", "-3"), ("generations", "2.5"), ("seed", "-1")] {
        let e = problems(&study_text(&[("kind = \"muscle_effort\"\n", &format!("kind = \"muscle_effort\"\n\n[search]\nkind = \"ga\"\n{key} = {v}\n"))]));
        assert!(e.contains("bad_study.toml:30:") && e.contains(&format!("[search] {key} must be a whole number")) && !e.contains("usize"), "{e}");
    }
}

#[test]
fn a_missing_external_loads_file_is_named_with_the_motion_line() {
    let e = problems(&study_text(&[("file = \"elbow_flexion.mot\"", "file = \"elbow_flexion.mot\"\nexternal_loads = \"no_such_grf.xml\"")]));
    assert!(e.contains("bad_study.toml:6:") && e.contains("external_loads") && e.contains("no_such_grf.xml"), "{e}");
}

/// An SO-controlled device (a cable without `tension_profile`) beside a contact cuff is refused
/// when the study is read, naming the file, the cable's line and both devices (contact
/// recruitment has no SO control columns; before, every frame of every design failed).
#[test]
fn an_so_controlled_device_beside_a_contact_cuff_is_refused_with_its_line() {
    const CUFF: &str = r#"
[[device]]
name = "exo"
kind = "contact_cuff"
coordinate = "elbow_flexion"
profile = "gravity_compensation"
gain = 0.3
harness = { body = "humerus", location_m = [0.0, -0.15, 0.0] }
[[device.cuff]]
body = "forearm"
center_m = [0.0, -0.2, 0.0]
radius_m = 0.038
width_m = 0.15
"#;
    const CABLE: &str = r#"
[[device]]
name = "tether"
kind = "cable"
optimal_force_n = 100.0
point = [
  { body = "humerus", location_m = [0.05, -0.10, 0.0] },
  { body = "forearm", location_m = [0.04, -0.12, 0.0] },
]
"#;
    let text = study_text(&[("[[variable]]", &format!("{CUFF}{CABLE}\n[[variable]]"))]);
    let e = problems(&text);
    // The cable's `[[device]]` header, 1-based: the line just above `name = "tether"`.
    let line = text.lines().position(|l| l == "name = \"tether\"").unwrap();
    assert!(
        e.contains(&format!("bad_study.toml:{line}:")) && e.contains("device 'tether'") && e.contains("SO-controlled") && e.contains("contact cuff 'exo'"),
        "{e}"
    );
    // The same cable with a prescribed tension is accepted beside the cuff.
    let ok = text.replace("optimal_force_n = 100.0", "tension_profile = [[0.0, 10.0], [10.0, 10.0]]");
    Study::from_toml_str(&ok, &origin()).unwrap_or_else(|e| panic!("{e}"));
}
