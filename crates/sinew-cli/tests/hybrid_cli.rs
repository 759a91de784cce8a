//! `sinew hybrid` end to end on the strapped thigh exoskeleton of
//! `crates/sinew-simulation/tests/data/hybrid/` (written by `scripts/make_hybrid_exo_model.py`):
//! the four output files with their columns, strap displacements within 1 mm on the stiff
//! straps, and bad inputs as errors naming the file and element.

use std::path::{Path, PathBuf};
use std::process::Command;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-simulation/tests/data/hybrid")
}

fn run(extra: &[&str], exo: &Path, out: &Path) -> std::process::Output {
    let d = data();
    let mut args: Vec<String> = vec![
        "hybrid".into(),
        "--model".into(),
        d.join("thigh_exo_free.osim").display().to_string(),
        "--motion".into(),
        d.join("hip_swing.mot").display().to_string(),
        "--exo".into(),
        exo.display().to_string(),
        "--t-final".into(),
        "0.5".into(),
        "--out".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(&args).output().unwrap()
}

const FREE: &str = "exo_rx,exo_ry,exo_rz,exo_tx,exo_ty,exo_tz";

#[test]
fn hybrid_writes_states_activations_straps_and_controller_torques() {
    let out = std::env::temp_dir().join(format!("sinew_hybrid_cli_{}", std::process::id()));
    let o = run(&["--free", FREE], &data().join("exo_straps.toml"), &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let straps = sinew_model::io::table::Table::read(&out.join("thigh_exo_free_hybrid_straps.sto")).unwrap();
    assert_eq!(straps.labels.len(), 18);
    assert_eq!(straps.time.len(), 51);
    let mut worst = 0.0f64;
    for s in ["upper", "lower", "front"] {
        for row in 0..straps.time.len() {
            let d: f64 = ["dx", "dy", "dz"].iter().map(|k| straps.column(&format!("{s}_{k}")).unwrap()[row].powi(2)).sum();
            worst = worst.max(d.sqrt());
        }
    }
    println!("sinew hybrid: max strap displacement {worst:.3e} m");
    assert!(worst < 1e-3);
    let act = sinew_model::io::table::Table::read(&out.join("thigh_exo_free_hybrid_activation.sto")).unwrap();
    assert_eq!(act.labels, vec!["hip_motor".to_string()]);
    let tq = sinew_model::io::table::Table::read(&out.join("thigh_exo_free_hybrid_controller_torques.sto")).unwrap();
    assert_eq!(tq.labels, vec!["exo_interference".to_string()]);
    assert!(tq.columns[0].iter().any(|v| *v != 0.0));
    let st = sinew_model::io::table::Table::read(&out.join("thigh_exo_free_hybrid_states.sto")).unwrap();
    assert_eq!(st.labels.len(), 14);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn hybrid_bad_inputs_are_errors_naming_the_file_and_element() {
    let tmp = std::env::temp_dir().join(format!("sinew_hybrid_bad_{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let good = std::fs::read_to_string(data().join("exo_straps.toml")).unwrap();
    let cases: Vec<(&str, String, Vec<&str>, &str)> = vec![
        ("unknown_body", good.replace("exo_body = \"exo\"", "exo_body = \"exo_shin\""), vec!["--free", FREE], "no body 'exo_shin'"),
        ("unknown_key", good.replace("name = \"upper\"", "name = \"upper\"\nstifness = 3"), vec!["--free", FREE], "stifness"),
        ("negative", good.replace("stiffness_n_per_m = [1e6, 1e6, 1e6]", "stiffness_n_per_m = [-1e6, 1e6, 1e6]"), vec!["--free", FREE], "must be >= 0"),
        ("bad_strap_ref", good.replace("strap = \"lower\"", "strap = \"knee\""), vec!["--free", FREE], "no strap 'knee'"),
        ("bad_axis", good.replace("axis = 0", "axis = 3"), vec!["--free", FREE], "axis must be 0, 1 or 2"),
        ("bad_coord", good.replace("actuated_coordinate = \"exo_rz\"", "actuated_coordinate = \"exo_qq\""), vec!["--free", FREE], "no coordinate 'exo_qq'"),
        ("syntax", good.replace("[[strap]]", "[[strap]"), vec!["--free", FREE], "syntax"),
        ("free_unknown", good.clone(), vec!["--free", "exo_rx,knee"], "--free: no coordinate 'knee'"),
        ("fixed_step", good.clone(), vec!["--free", FREE, "--fixed-step", "0"], "fixed step must be positive"),
    ];
    for (name, text, extra, want) in cases {
        let f = tmp.join(format!("{name}.toml"));
        std::fs::write(&f, text).unwrap();
        let o = run(&extra, &f, &tmp.join("out"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name}: accepted");
        assert!(err.contains(want), "{name}: {err}");
        if !name.starts_with("free") && name != "fixed_step" {
            assert!(err.contains(&format!("{name}.toml")), "{name}: file not named: {err}");
        }
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

/// `--exo-bodies`: the thigh-only model plus the exoskeleton fragment writes the same straps
/// file as the model with the exoskeleton in it.
#[test]
fn hybrid_with_an_exo_fragment_equals_the_model_with_it() {
    let d = data();
    let (o1, o2) = (
        std::env::temp_dir().join(format!("sinew_hybrid_frag1_{}", std::process::id())),
        std::env::temp_dir().join(format!("sinew_hybrid_frag2_{}", std::process::id())),
    );
    let a = run(&["--free", FREE], &d.join("exo_straps.toml"), &o1);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let mut args: Vec<String> = ["hybrid", "--model"].iter().map(|s| s.to_string()).collect();
    args.push(d.join("thigh_only.osim").display().to_string());
    for (k, v) in
        [("--exo-bodies", d.join("exo_fragment.osim")), ("--motion", d.join("hip_swing.mot")), ("--exo", d.join("exo_straps.toml")), ("--out", o2.clone())]
    {
        args.push(k.into());
        args.push(v.display().to_string());
    }
    args.extend(["--free", FREE, "--t-final", "0.5"].iter().map(|s| s.to_string()));
    let b = Command::new(env!("CARGO_BIN_EXE_sinew")).args(&args).output().unwrap();
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    let f = "thigh_exo_free_hybrid_straps.sto";
    assert_eq!(std::fs::read_to_string(o1.join(f)).unwrap(), std::fs::read_to_string(o2.join(f)).unwrap());
    let _ = std::fs::remove_dir_all(&o1);
    let _ = std::fs::remove_dir_all(&o2);
}

/// `--sweep`: the row of the exo file's own gain (0.05) equals the peaks of the plain run's
/// strap file, and a larger interference gain lowers the lower strap's fore-aft peak.
#[test]
fn hybrid_sweep_rows_match_single_runs() {
    let d = data();
    let (o1, o2) = (
        std::env::temp_dir().join(format!("sinew_hybrid_sw1_{}", std::process::id())),
        std::env::temp_dir().join(format!("sinew_hybrid_sw2_{}", std::process::id())),
    );
    let a = run(&["--free", FREE], &d.join("exo_straps.toml"), &o1);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let b = run(&["--free", FREE, "--sweep", "exo_interference=0.05,0.35"], &d.join("exo_straps.toml"), &o2);
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    let csv = std::fs::read_to_string(o2.join("thigh_exo_free_hybrid_sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = header.iter().position(|h| *h == "lower_peak_fx_n").unwrap();
    let val = |l: &str| l.split(',').nth(col).unwrap().parse::<f64>().unwrap();
    let straps = sinew_model::io::table::Table::read(&o1.join("thigh_exo_free_hybrid_straps.sto")).unwrap();
    let peak = straps.column("lower_fx").unwrap().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    println!("sweep: lower strap fore-aft peak {:.6} N (gain 0.05; single run {peak:.6} N), {:.6} N (gain 0.35)", val(lines[1]), val(lines[2]));
    assert!((val(lines[1]) - peak).abs() < 1e-8, "{} vs {peak}", val(lines[1]));
    assert!(val(lines[2]) < val(lines[1]));
    let bad = run(&["--free", FREE, "--sweep", "nope=1"], &d.join("exo_straps.toml"), &o2);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no controller 'nope'"));
    let _ = std::fs::remove_dir_all(&o1);
    let _ = std::fs::remove_dir_all(&o2);
}

/// `--reactions`: the hip reaction of the thigh carrying the 2 kg exoskeleton on stiff straps
/// (free, integrated) equals that of the model with the exoskeleton welded to the thigh, to 1 %
/// of its peak (the straps carry the exo's weight and inertia to the thigh), after the first
/// report time: at t = 0 the straps are unstretched (the exo starts where the motion puts it, at
/// rest in the straps), so they carry nothing yet and the hip misses the exo's weight (19.6 N),
/// which a weld carries from the start. A bad joint is an error naming it.
#[test]
fn hybrid_reactions_of_stiff_straps_match_a_weld() {
    let d = data();
    let out = std::env::temp_dir().join(format!("sinew_hybrid_jr_{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let straps_only = std::fs::read_to_string(d.join("exo_straps.toml")).unwrap();
    let straps_only = straps_only.split("[[controller]]").next().unwrap().to_string();
    let exo = out.join("straps_only.toml");
    std::fs::write(&exo, straps_only).unwrap();
    let o = run(&["--free", FREE, "--fixed-step", "2e-4", "--reactions", "hip"], &exo, &out.join("free"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let free = sinew_model::io::table::Table::read(&out.join("free/thigh_exo_free_hybrid_reactions.sto")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["hybrid", "--model", &d.join("thigh_exo_weld.osim").display().to_string(), "--motion", &d.join("hip_swing.mot").display().to_string()])
        .args(["--t-final", "0.5", "--reactions", "hip", "--out", &out.join("weld").display().to_string()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let weld_dir = out.join("weld");
    let weld_file = std::fs::read_dir(&weld_dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().ends_with("_hybrid_reactions.sto"))
        .unwrap();
    let weld = sinew_model::io::table::Table::read(&weld_file).unwrap();
    assert_eq!(free.time, weld.time);
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    for a in ["fx", "fy", "fz"] {
        let f = free.column(&format!("hip_on_thigh_in_ground_{a}")).unwrap();
        let w = weld.column(&format!("hip_on_thigh_in_ground_{a}")).unwrap();
        for (x, y) in f.iter().zip(w).skip(1) {
            worst = worst.max((x - y).abs());
            peak = peak.max(y.abs());
        }
    }
    println!("hip reaction, exo on stiff straps vs welded: max |dF| = {worst:.4} N of peak {peak:.3} N ({:.3} %)", 100.0 * worst / peak);
    assert!(peak > 1.0);
    assert!(worst <= 0.01 * peak, "{worst} vs {peak}");
    let o = run(&["--reactions", "elbow"], &exo, &out.join("bad"));
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("elbow") && e.contains("thigh_exo_free.osim"), "{e}");
    let _ = std::fs::remove_dir_all(&out);
}
