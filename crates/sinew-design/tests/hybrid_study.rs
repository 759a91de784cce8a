//! `[study] evaluation = "hybrid"`: a grid over a strap's stiffness and a controller's gain on
//! the thigh + exoskeleton test data of sinew-simulation (`tests/data/hybrid/`, written by
//! `scripts/make_hybrid_exo_model.py`) gives, design by design, exactly the scores of single
//! `run_hybrid` calls with the same parameters; bad `[hybrid]` tables give errors with their line.

use sinew_analyses::motion::{map_table_with, MissingCoordinate};
use sinew_analyses::preprocess::PreparedMotion;
use sinew_analyses::so::SoSettings;
use sinew_design::hybrid_study::HybridStudy;
use sinew_model::io::osim::load_osim;
use sinew_simulation::hybrid::exo::read_exo;
use sinew_simulation::hybrid::objectives::Objectives;
use sinew_simulation::hybrid::ode::OdeMethod;
use sinew_simulation::hybrid::{run_hybrid, HybridModel, HybridSpec, Recruitment};
use std::path::{Path, PathBuf};

#[path = "../../sinew-simulation/tests/common/foot_spheres.rs"]
mod foot_spheres;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-simulation/tests/data/hybrid")
}

const FREE: [&str; 6] = ["exo_rx", "exo_ry", "exo_rz", "exo_tx", "exo_ty", "exo_tz"];

/// The thigh + exo study's `[study]` (named) and `[hybrid]` tables, then `$tail`.
macro_rules! thigh_study {
    ($name:literal, $tail:literal) => {
        concat!(
            "\n[study]\nname = \"",
            $name,
            "\"\nmodel = \"thigh_exo_free.osim\"\nevaluation = \"hybrid\"\n\n[hybrid]\nmotion = \"hip_swing.mot\"\nfree = [\"exo_rx\", \"exo_ry\", \"exo_rz\", \"exo_tx\", \"exo_ty\", \"exo_tz\"]\nexo = \"exo_straps.toml\"\nt_final_s = 0.2\nfixed_step_s = 2e-4\n",
            $tail
        )
    };
}

const STUDY: &str = thigh_study!(
    "thigh_strap_grid",
    r#"
[[hybrid.strap]]
name = "lower"
stiffness_n_per_m = ["$k", "$k", 1e6]

[[hybrid.controller]]
name = "exo_interference"
gain = "$g"

[[variable]]
name = "k"
range = [2e5, 1e6]
steps = 3

[[variable]]
name = "g"
range = [0.0, 0.1]
steps = 2

[objective]
kind = "peak_strap_force"
strap = "lower"
axis = 0
"#
);

/// A run by hand: the model (with the exo body's mass and mass centre height set, if given) and the exo file read
/// directly, `edit` applied to the device, `run_hybrid`.
fn direct_with(exo_mass_com_y: Option<(f64, f64)>, edit: impl FnOnce(&mut sinew_simulation::hybrid::Device)) -> Objectives {
    let mut model = load_osim(&data().join("thigh_exo_free.osim")).unwrap();
    let p = data().join("hip_swing.mot");
    let t = sinew_model::io::table::Table::read(&p).unwrap();
    let m = map_table_with(&model, &t, &p, true).unwrap();
    let motion = PreparedMotion::new(&model, &m, None, MissingCoordinate::Zero, &p).unwrap();
    if let Some((mass, com_y)) = exo_mass_com_y {
        let exo = model.body_id("exo").unwrap().idx();
        model.bodies[exo].mass_kg = mass;
        model.bodies[exo].mass_center_m[1] = com_y;
    }
    let hm = HybridModel::new(model);
    let mut device = read_exo(&data().join("exo_straps.toml"), &hm.model, &hm.tree).unwrap();
    edit(&mut device);
    let spec = HybridSpec {
        free: FREE.iter().map(|n| hm.model.coord_id(n).unwrap().idx()).collect(),
        so: SoSettings { exponent: 2.0, ..Default::default() },
        recruitment: Recruitment::OpenSimEffort,
        method: OdeMethod::FixedRk4 { step_s: 2e-4 },
        t_initial_s: motion.time[0],
        t_final_s: 0.2,
        report_interval_s: None,
    };
    Objectives::of(&run_hybrid(&hm, Some(&motion), &spec, &device, &sinew_simulation::Controls::zero(0), None).unwrap())
}

/// The grid's design by hand: the lower strap's x and y stiffness and the controller's gain set.
fn direct(k: f64, g: f64) -> Objectives {
    direct_with(None, |device| {
        let lower = device.straps.iter().position(|s| s.name == "lower").unwrap();
        device.straps[lower].stiffness_n_per_m[0] = k;
        device.straps[lower].stiffness_n_per_m[1] = k;
        device.controllers[0].set_gain(g);
    })
}

#[test]
fn grid_equals_single_runs() {
    let study = HybridStudy::from_toml_str(STUDY, &data().join("grid.toml")).unwrap();
    let designs = study.run_grid();
    assert_eq!(designs.len(), 6);
    let mut scores = Vec::new();
    for d in &designs {
        let o = d.objectives.as_ref().unwrap();
        let want = direct(d.x[0], d.x[1]);
        assert_eq!(o, &want, "design {} at k = {}, g = {}", d.id, d.x[0], d.x[1]);
        assert_eq!(d.score, want.peak_strap_force_n[1][0], "score is the lower strap's peak x force");
        assert!(d.score.is_finite() && d.score > 0.0);
        assert_eq!(d.failed_frames, 0);
        println!("design {}: k = {:.0} N/m, gain = {} m: peak lower fx {:.6} N, effort {:.6e}", d.id, d.x[0], d.x[1], d.score, o.effort_integral);
        scores.push(d.score);
    }
    // The designs differ: the variables reach the simulation.
    assert!(scores.windows(2).any(|w| (w[0] - w[1]).abs() > 1e-9 * w[0].abs()), "{scores:?}");
    let mut csv = Vec::new();
    study.write_results(&designs, &mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 7, "{text}");
    assert!(lines[0].starts_with("id,k,g,score,muscle_effort,metabolic_energy_j,upper_peak_force_x_n"), "{}", lines[0]);
    assert!(lines[1..].iter().all(|l| l.ends_with(",ok")), "{text}");
}

fn problems(text: &str) -> String {
    match HybridStudy::from_toml_str(text, &data().join("bad.toml")) {
        Ok(_) => panic!("accepted a bad study"),
        Err(e) => e.to_string(),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn bad_hybrid_studies_name_their_lines() {
    // Unknown strap, undefined variable, unknown free coordinate, non-positive step.
    let bad = STUDY
        .replace("name = \"lower\"\nstiffness", "name = \"middle\"\nstiffness")
        .replace("gain = \"$g\"", "gain = \"$gain\"")
        .replace("\"exo_tz\"]", "\"exo_tw\"]")
        .replace("fixed_step_s = 2e-4", "fixed_step_s = -1.0");
    let e = problems(&bad);
    println!("{e}");
    assert!(e.contains(&format!("bad.toml:{}:", line_of(&bad, "[[hybrid.strap]]"))) && e.contains("no strap 'middle'"), "{e}");
    assert!(e.contains(&format!("bad.toml:{}:", line_of(&bad, "[[hybrid.controller]]"))) && e.contains("'$gain' is not a number"), "{e}");
    assert!(e.contains(&format!("bad.toml:{}:", line_of(&bad, "\"exo_tw\""))) && e.contains("no coordinate 'exo_tw'"), "{e}");
    assert!(e.contains(&format!("bad.toml:{}:", line_of(&bad, "fixed_step_s"))) && e.contains("fixed_step_s must be positive"), "{e}");
    // A negative stiffness, an objective axis out of range, a missing motion file.
    let bad = STUDY.replace("\"$k\", \"$k\", 1e6", "\"$k\", \"$k\", -5").replace("axis = 0", "axis = 3");
    let e = problems(&bad);
    assert!(e.contains("stiffness_n_per_m[2]: -5 must be a finite number >= 0") && e.contains("`axis` must be 0, 1 or 2"), "{e}");
    let bad = STUDY.replace("hip_swing.mot", "no_such.mot");
    let e = problems(&bad);
    assert!(e.contains(&format!("bad.toml:{}: motion:", line_of(&bad, "no_such.mot"))) && e.contains("no_such.mot"), "{e}");
    // A stiffness variable that may go negative; a negative controller gain is accepted.
    let bad = STUDY.replace("range = [2e5, 1e6]", "range = [-1e5, 1e6]");
    let e = problems(&bad);
    assert!(e.contains(&format!("bad.toml:{}:", line_of(&bad, "[[hybrid.strap]]"))) && e.contains("'$k' may be negative"), "{e}");
    let ok = STUDY.replace("range = [0.0, 0.1]", "range = [-0.1, 0.1]");
    assert!(HybridStudy::from_toml_str(&ok, &data().join("ok.toml")).is_ok());
    // A grid too large to run.
    let bad = STUDY.replace("steps = 3", "steps = 1000").replace("steps = 2", "steps = 1000");
    assert!(problems(&bad).contains("1000000 designs"));
    // Unknown keys and a wrong evaluation mode.
    let bad = STUDY.replace("t_final_s = 0.2", "t_final_s = 0.2\nstep = 1");
    let e = problems(&bad);
    assert!(e.contains(&format!("bad.toml:{}:", line_of(&bad, "step = 1"))) && e.contains("step"), "{e}");
    let bad = STUDY.replace("evaluation = \"hybrid\"", "evaluation = \"so\"");
    assert!(problems(&bad).contains("evaluation must be \"hybrid\""));
    // A window beyond the motion.
    let bad = STUDY.replace("t_final_s = 0.2", "t_final_s = 50.0");
    assert!(problems(&bad).contains("leave the motion"));
}

#[test]
fn the_example_compiles_and_the_frame_study_refers_to_it() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/studies/thigh_exo_strap_stiffness_hybrid_seed003.toml");
    let s = HybridStudy::load(&file).unwrap();
    assert_eq!(s.variables.len(), 2);
    assert_eq!(sinew_design::search::grid_len(&s.variables), 12);
    let e = sinew_design::study::Study::load(&file).err().expect("the per-frame study refuses a hybrid file").to_string();
    assert!(e.contains("HybridStudy"), "{e}");
}

/// With every coordinate prescribed (no free coordinates, no exoskeleton) a hybrid run is
/// static optimization, so `metabolic_energy` equals the per-frame study's baseline
/// `metabolic_energy` on the same model and motion (the elbow example, Umberger2010 defaults).
#[test]
fn all_prescribed_metabolic_energy_equals_the_per_frame_study() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/elbow");
    let hybrid = r#"
[study]
name = "elbow_hybrid"
model = "elbow.osim"
evaluation = "hybrid"
[hybrid]
motion = "elbow_flexion.mot"
t_final_s = 3.0
[objective]
kind = "metabolic_energy"
"#;
    let hs = HybridStudy::from_toml_str(hybrid, &dir.join("hybrid.toml")).unwrap();
    let designs = hs.run_grid();
    assert_eq!(designs.len(), 1);
    let e_h = designs[0].metabolic_energy_j.unwrap();
    assert_eq!(designs[0].score, e_h);
    let frame = r#"
[study]
name = "elbow_frames"
model = "elbow.osim"
[[motion]]
name = "flexion"
file = "elbow_flexion.mot"
[objective]
kind = "metabolic_energy"
ratio = false
"#;
    let st = sinew_design::study::Study::from_toml_str(frame, &dir.join("frames.toml")).unwrap();
    let engine = sinew_design::runner::Engine::new(st).unwrap();
    let e_f = engine.motions[0].baseline.metrics.metabolic_energy;
    println!("metabolic energy: hybrid (all prescribed) {e_h:.9} J, per-frame study {e_f:.9} J");
    assert!(e_f > 0.0 && (e_h - e_f).abs() <= 1e-9 * e_f, "{e_h} vs {e_f}");
}

/// The exoskeleton segment from `exo_bodies` (the `.osim` fragment merged into the thigh-only
/// model) gives the same designs as the model that contains it; a missing fragment is an error
/// at its line.
#[test]
fn exo_bodies_fragment_gives_the_same_designs() {
    let direct = HybridStudy::from_toml_str(STUDY, &data().join("grid.toml")).unwrap().run_grid();
    let text = STUDY.replace("model = \"thigh_exo_free.osim\"", "model = \"thigh_only.osim\"").replace("exo = ", "exo_bodies = \"exo_fragment.osim\"\nexo = ");
    let merged = HybridStudy::from_toml_str(&text, &data().join("grid.toml")).unwrap().run_grid();
    assert_eq!(direct.len(), merged.len());
    for (a, b) in direct.iter().zip(&merged) {
        assert_eq!(a.objectives.as_ref().unwrap(), b.objectives.as_ref().unwrap(), "design {}", a.id);
    }
    let bad = text.replace("exo_fragment.osim", "no_fragment.osim");
    let e = problems(&bad);
    assert!(e.contains(&format!("bad.toml:{}: exo_bodies:", line_of(&bad, "no_fragment.osim"))), "{e}");
}

/// A design whose run failed is a row with empty scores and its reason, as wide as the others.
#[test]
fn a_failed_run_is_a_status_row() {
    let study = HybridStudy::from_toml_str(STUDY, &data().join("grid.toml")).unwrap();
    let ok = study.evaluate(0, &[1e6, 0.0]);
    let failed = sinew_design::hybrid_study::HybridDesign {
        id: 1,
        x: vec![1e6, 0.1],
        objectives: Err("integration failed: step \"h\" too small".into()),
        score: f64::INFINITY,
        failed_frames: 0,
        metabolic_energy_j: None,
        peak_joint_reaction_n: None,
    };
    let mut csv = Vec::new();
    study.write_results(&[ok, failed], &mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let mut r = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    let width = r.headers().unwrap().len();
    assert!(rows.iter().all(|x| x.len() == width), "{text}");
    assert_eq!(&rows[0][width - 1], "ok");
    assert_eq!(&rows[1][width - 1], "failed: integration failed: step 'h' too small");
    assert_eq!(&rows[1][3], "");
}

/// `peak_joint_reaction`: the score is the largest reaction force magnitude of the joint over the
/// run, as `hybrid_joint_reactions` computes it; a missing or unknown joint, an unknown
/// `[hybrid] reactions` joint, a bad `actuators` or `external_loads` file are errors naming the line.
#[test]
fn peak_joint_reaction_objective_and_its_bad_inputs() {
    let text = STUDY.replace("kind = \"peak_strap_force\"\nstrap = \"lower\"\naxis = 0", "kind = \"peak_joint_reaction\"\njoint = \"hip\"");
    let study = HybridStudy::from_toml_str(&text, &data().join("grid.toml")).unwrap_or_else(|e| panic!("{e}"));
    let x = [1e6, 0.05];
    let d = study.evaluate(0, &x);
    let run = run_hybrid(&study.model, Some(&study.motion), &study.spec, &study.device_at(&x), &sinew_simulation::Controls::zero(0), None).unwrap();
    let req = sinew_analyses::joint_reaction_analysis::reaction_requests(&study.model.model, &["hip".into()], &[], &[]).unwrap();
    let jr = sinew_simulation::hybrid::reactions::hybrid_joint_reactions(&study.model, &study.spec, &study.device_at(&x), &run, &req).unwrap();
    let peak = sinew_simulation::hybrid::reactions::peak_reaction_force_n(&jr)[0];
    println!("thigh + exo, peak hip reaction {peak:.3} N (score {:.3})", d.score);
    assert_eq!(d.score, peak);
    assert_eq!(d.peak_joint_reaction_n, Some(peak));
    assert!(peak > 1.0);
    let bad = STUDY.replace("kind = \"peak_strap_force\"\nstrap = \"lower\"\naxis = 0", "kind = \"peak_joint_reaction\"");
    let e = problems(&bad);
    assert!(e.contains("needs `joint`") && e.contains(&format!(":{}:", line_of(&bad, "[objective]"))), "{e}");
    let bad = STUDY.replace("kind = \"peak_strap_force\"\nstrap = \"lower\"\naxis = 0", "kind = \"peak_joint_reaction\"\njoint = \"knee\"");
    let e = problems(&bad);
    assert!(e.contains("no joint 'knee'"), "{e}");
    let bad = STUDY.replace("t_final_s = 0.2", "t_final_s = 0.2\nreactions = [\"elbow\"]");
    let e = problems(&bad);
    assert!(e.contains("reactions") && e.contains("'elbow'") && e.contains(&format!(":{}:", line_of(&bad, "\"elbow\""))), "{e}");
    let bad = STUDY.replace("t_final_s = 0.2", "t_final_s = 0.2\nactuators = [\"no_such_actuators.xml\"]");
    let e = problems(&bad);
    assert!(e.contains("actuators") && e.contains("no_such_actuators.xml"), "{e}");
    let bad = STUDY.replace("t_final_s = 0.2", "t_final_s = 0.2\nexternal_loads = \"no_such_grf.xml\"");
    let e = problems(&bad);
    assert!(e.contains("external_loads") && e.contains("no_such_grf.xml"), "{e}");
    let bad = STUDY.replace("t_final_s = 0.2", "t_final_s = 0.2\nlowpass_hz = -6");
    assert!(problems(&bad).contains("lowpass_hz"));
}

/// Issue 14 item 5: exoskeleton geometry as design variables. A grid over the lower strap's
/// attachment (both points moved along the thigh's x by `$dx`, m in the body frames) and the exo
/// segment's mass (`[[hybrid.exo_body]]`, kg): each design equals a direct run on the model and
/// device changed by hand (also the mass centre's height `$cy`), the design equal to the files
/// (dx = 0, 2 kg, mass centre y = -0.22 m) reproduces the base run bit for bit,
/// and the designs differ.
const GEOMETRY: &str = thigh_study!(
    "thigh_strap_geometry",
    r#"
[[hybrid.strap]]
name = "lower"
human_point_m = ["$dx", -0.35, 0.05]
exo_point_m = ["$dx", -0.35, 0.05]

[[hybrid.exo_body]]
name = "exo"
mass_kg = "$m"
mass_center_m = [0.03, "$cy", 0.05]

[[variable]]
name = "dx"
range = [0.0, 0.04]
steps = 3

[[variable]]
name = "m"
range = [2.0, 3.0]
steps = 2

[[variable]]
name = "cy"
range = [-0.22, -0.12]
steps = 2

[objective]
kind = "peak_strap_force"
strap = "lower"
axis = 0
"#
);

/// The geometry design by hand: the exo body's mass and mass centre height set in the model, the
/// lower strap's points moved.
fn direct_geometry(dx: f64, mass_kg: f64, com_y_m: f64) -> Objectives {
    direct_with(Some((mass_kg, com_y_m)), |device| {
        let lower = device.straps.iter().position(|s| s.name == "lower").unwrap();
        device.straps[lower].point_in_a_m[0] = dx;
        device.straps[lower].point_in_b_m[0] = dx;
    })
}

#[test]
fn strap_attachment_and_exo_mass_are_design_variables() {
    let study = HybridStudy::from_toml_str(GEOMETRY, &data().join("geometry.toml")).unwrap_or_else(|e| panic!("{e}"));
    let designs = study.run_grid();
    assert_eq!(designs.len(), 12);
    // The files' values: dx = 0 (the exo file's points), m = 2 kg (thigh_exo_free.osim).
    let base = direct(1e6, 0.05);
    let mut scores = Vec::new();
    for d in &designs {
        let o = d.objectives.as_ref().unwrap();
        assert_eq!(d.failed_frames, 0);
        assert_eq!(o, &direct_geometry(d.x[0], d.x[1], d.x[2]), "design {} at dx = {}, m = {}, cy = {}", d.id, d.x[0], d.x[1], d.x[2]);
        if d.x == [0.0, 2.0, -0.22] {
            assert_eq!(o, &base, "the design equal to the files must reproduce the base run bit for bit");
            println!("design {} (dx = 0, m = 2 kg, mass centre y -0.22 m) = the base run bit for bit", d.id);
        }
        println!(
            "design {}: dx = {} m, exo mass {} kg, mass centre y {} m: peak lower fx {:.6} N, effort {:.6e}",
            d.id, d.x[0], d.x[1], d.x[2], d.score, o.effort_integral
        );
        scores.push((d.x.clone(), d.score));
    }
    assert!(designs.iter().any(|d| d.x == [0.0, 2.0, -0.22]));
    // Each variable changes the result.
    let at = |dx: f64, m: f64, cy: f64| scores.iter().find(|(x, _)| x[0] == dx && x[1] == m && x[2] == cy).unwrap().1;
    assert!((at(0.0, 2.0, -0.22) - at(0.04, 2.0, -0.22)).abs() > 1e-6 * at(0.0, 2.0, -0.22), "dx must reach the straps");
    assert!((at(0.0, 2.0, -0.22) - at(0.0, 3.0, -0.22)).abs() > 1e-6 * at(0.0, 2.0, -0.22), "the mass must reach the model");
    assert!((at(0.0, 2.0, -0.22) - at(0.0, 2.0, -0.12)).abs() > 1e-6 * at(0.0, 2.0, -0.22), "the mass centre must reach the model");
}

#[test]
fn bad_geometry_variables_name_their_lines() {
    // A strap point variable whose range leaves +-1 m, a literal out of range, an unknown strap.
    let bad = GEOMETRY.replace("range = [0.0, 0.04]", "range = [0.0, 1.5]");
    let e = problems(&bad);
    println!("{e}");
    assert!(
        e.contains(&format!("bad.toml:{}:", line_of(&bad, "[[hybrid.strap]]"))) && e.contains("human_point_m[0]: variable '$dx' range [0, 1.5] leaves [-1, 1]"),
        "{e}"
    );
    let bad = GEOMETRY.replace("human_point_m = [\"$dx\", -0.35", "human_point_m = [\"$dx\", -2.5");
    let e = problems(&bad);
    assert!(e.contains(&format!("bad.toml:{}:", line_of(&bad, "[[hybrid.strap]]"))) && e.contains("human_point_m[1]: -2.5 is out of range [-1, 1]"), "{e}");
    let bad = GEOMETRY.replace("name = \"lower\"\nhuman_point_m", "name = \"middle\"\nhuman_point_m");
    let e = problems(&bad);
    assert!(e.contains(&format!("bad.toml:{}:", line_of(&bad, "[[hybrid.strap]]"))) && e.contains("no strap 'middle'"), "{e}");
    // Exo bodies: unknown, a human segment, a mass range reaching 0, an undefined variable.
    let body_line = |bad: &str| format!("bad.toml:{}:", line_of(bad, "[[hybrid.exo_body]]"));
    let bad = GEOMETRY.replace("name = \"exo\"", "name = \"exo_x\"");
    let e = problems(&bad);
    assert!(e.contains(&body_line(&bad)) && e.contains("no body 'exo_x'"), "{e}");
    let bad = GEOMETRY.replace("name = \"exo\"", "name = \"thigh\"");
    let e = problems(&bad);
    assert!(e.contains(&body_line(&bad)) && e.contains("body 'thigh' is no strap's exo_body"), "{e}");
    let bad = GEOMETRY.replace("range = [2.0, 3.0]", "range = [0.0, 3.0]");
    let e = problems(&bad);
    assert!(e.contains(&body_line(&bad)) && e.contains("mass_kg: variable '$m' range [0, 3] leaves [0.001, 500]"), "{e}");
    let bad = GEOMETRY.replace("\"$cy\"", "\"$c\"");
    let e = problems(&bad);
    assert!(e.contains(&body_line(&bad)) && e.contains("mass_center_m[1]: '$c' is not a number"), "{e}");
}

/// A hybrid study whose exo file declares a ground (`ground = "spheres"`, twelve smooth contact
/// spheres on gait10dof18musc's feet; no measured GRF, every coordinate prescribed, the peak
/// ankle reaction as the objective): the study's design equals a direct `run_hybrid` on the model
/// with `add_ground_from_str`'s spheres (effort and peak reaction bit for bit), and differs from
/// the same study without the ground.
#[test]
fn hybrid_study_with_a_ground_declaration() {
    let g10 = sinew_model::reference::opensim_models().join("Pipelines/Gait10dof18musc");
    assert!(g10.is_dir(), "testdata/opensim-models is missing");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hybrid_study_ground");
    std::fs::create_dir_all(&dir).unwrap();
    let spheres = foot_spheres::spheres_toml(0.0146);
    std::fs::write(dir.join("spheres.toml"), &spheres).unwrap();
    let (model_p, motion_p, reserves_p) =
        (g10.join("OutputReference/subject01.osim"), g10.join("OutputReference/IK/subject01_walk_IK.mot"), g10.join("gait10dof_Reserve_Actuators.xml"));
    let study = format!(
        r#"
[study]
name = "g10_spheres"
model = "{}"
evaluation = "hybrid"

[hybrid]
motion = "{}"
exo = "spheres.toml"
actuators = ["{}"]
lowpass_hz = 6
t_initial_s = 0.6
t_final_s = 1.4

[objective]
kind = "peak_joint_reaction"
joint = "ankle_r"
"#,
        model_p.display(),
        motion_p.display(),
        reserves_p.display()
    );
    let hs = HybridStudy::from_toml_str(&study, &dir.join("study.toml")).unwrap_or_else(|e| panic!("{e}"));
    let designs = hs.run_grid();
    assert_eq!(designs.len(), 1);
    let d = &designs[0];
    assert_eq!(d.failed_frames, 0);
    // By hand: the model with the reserve file and the spheres, the motion, run_hybrid, reactions.
    let mut model = load_osim(&model_p).unwrap();
    sinew_model::io::osim::update_model_forces(&mut model, false, std::slice::from_ref(&reserves_p)).unwrap();
    let t = sinew_model::io::table::Table::read(&motion_p).unwrap();
    let m = map_table_with(&model, &t, &motion_p, true).unwrap();
    let motion = PreparedMotion::new(&model, &m, Some(6.0), MissingCoordinate::Zero, &motion_p).unwrap();
    let bare_forces = model.forces.len();
    sinew_simulation::hybrid::contact::add_ground_from_str(&mut model, &spheres, &dir.join("spheres.toml"), None).unwrap();
    assert_eq!(model.forces.len(), bare_forces + 12);
    assert_eq!(hs.model.model.forces.len(), model.forces.len(), "the study's model carries the exo file's spheres");
    let hm = HybridModel::new(model);
    let spec = HybridSpec {
        free: vec![],
        so: SoSettings { exponent: 2.0, ..Default::default() },
        recruitment: Recruitment::OpenSimEffort,
        method: OdeMethod::Merson { accuracy: 1e-6, max_step_s: None },
        t_initial_s: 0.6,
        t_final_s: 1.4,
        report_interval_s: None,
    };
    let run = run_hybrid(&hm, Some(&motion), &spec, &sinew_simulation::hybrid::Device::default(), &sinew_simulation::Controls::zero(0), None).unwrap();
    let req = sinew_analyses::joint_reaction_analysis::reaction_requests(&hm.model, &["ankle_r".into()], &["child".into()], &["ground".into()]).unwrap();
    let jr = sinew_simulation::hybrid::reactions::hybrid_joint_reactions(&hm, &spec, &sinew_simulation::hybrid::Device::default(), &run, &req).unwrap();
    let peak = sinew_simulation::hybrid::reactions::peak_reaction_force_n(&jr)[0];
    assert_eq!(d.objectives.as_ref().unwrap(), &Objectives::of(&run));
    assert_eq!(d.score, peak);
    // Without the ground the feet carry nothing (the pelvis residuals do): another answer.
    let no_ground = HybridStudy::from_toml_str(&study.replace("exo = \"spheres.toml\"\n", ""), &dir.join("study.toml")).unwrap_or_else(|e| panic!("{e}"));
    let d0 = &no_ground.run_grid()[0];
    println!(
        "g10 study on 12 foot spheres: peak ankle_r reaction {:.1} N (direct run {peak:.1} N), effort {:.4e}; without the ground {:.1} N",
        d.score,
        d.objectives.as_ref().unwrap().effort_integral,
        d0.score
    );
    assert!((d.score - d0.score).abs() > 1.0, "the ground must change the reactions");
}
