//! `sinew study` as a newcomer meets it: the console names the objective's own baseline, a best
//! design on the search boundary is warned about, a run that is piped prints progress lines,
//! `best.toml` runs as a study and reproduces the best score, a study in which no design solves
//! its frames exits non-zero, and misleading messages (a repeated OS error, an empty time window
//! accepted) are gone. Uses the elbow examples (examples/elbow/, examples/studies/).

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sinew_studies_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sinew<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).env_remove("SLURM_ARRAY_TASK_ID").env_remove("SLURM_ARRAY_TASK_COUNT").output().unwrap()
}

fn text(o: &Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn console_reports_the_objectives_baseline_boundary_and_progress_and_best_toml_runs() {
    let out = temp_dir("cable");
    let o = sinew(&[
        OsStr::new("study"),
        root().join("examples/studies/elbow_cable_grid.toml").as_os_str(),
        OsStr::new("--out"),
        out.as_os_str(),
        OsStr::new("--no-report"),
    ]);
    let (stdout, stderr) = text(&o);
    println!("{stdout}{stderr}");
    assert!(o.status.success());
    let kind = std::fs::read_to_string(root().join("examples/studies/elbow_cable_grid.toml")).unwrap();
    let objective = kind.split("[objective]").nth(1).unwrap().lines().find_map(|l| l.trim().strip_prefix("kind = ")).unwrap().trim_matches('"').to_string();
    assert!(stdout.contains(&format!("no-device {objective} ")), "the baseline of the objective '{objective}' is printed");
    // stdout is a pipe here: no progress bar; progress lines appear for runs longer than 5 s.
    assert!(!stderr.contains('\u{2588}'), "no bar drawn into a pipe");
    // results.csv: design values without float noise.
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    for line in csv.lines().skip(1) {
        let n_vars = csv.lines().next().unwrap().split(',').position(|h| h == "score").unwrap() - 1;
        for v in line.split(',').skip(1).take(n_vars) {
            assert!(v.len() <= 12, "design value with float noise: {v} in {line}");
        }
    }
    // best.toml is a study: run it and get the best design's score back.
    let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
    let score: f64 = best.lines().find_map(|l| l.strip_prefix("score = ")).unwrap().parse().unwrap();
    let again = temp_dir("cable_best");
    let o2 = sinew(&[OsStr::new("study"), out.join("best.toml").as_os_str(), OsStr::new("--out"), again.as_os_str(), OsStr::new("--no-report")]);
    let (s2, e2) = text(&o2);
    println!("{s2}{e2}");
    assert!(o2.status.success(), "best.toml runs: {e2}");
    let csv2 = std::fs::read_to_string(again.join("results.csv")).unwrap();
    assert_eq!(csv2.lines().count(), 2, "one design");
    let score2: f64 = csv2.lines().nth(1).unwrap().split(',').nth(1).unwrap().parse().unwrap();
    println!("best score {score}, best.toml rerun {score2}");
    assert!((score - score2).abs() <= 1e-9 * score.abs().max(1.0), "{score} vs {score2}");
}

#[test]
fn a_best_on_the_range_bound_is_warned_about() {
    // The seed-001-like study of tests/studies.rs puts its best anchor at the bound; here a
    // 1-variable band: the shortest rest length (the lower bound) is the best.
    let dir = temp_dir("boundary");
    let elbow = root().join("examples/elbow");
    let study = format!(
        "[study]\nname = \"b\"\nmodel = \"{m}\"\n[[motion]]\nname = \"flexion\"\nfile = \"{f}\"\n[[load]]\nbody = \"forearm\"\nmass_kg = 3.0\nlocation_m = [0.0, -0.33, 0.0]\n[[device]]\nname = \"band\"\nkind = \"exotendon\"\nstiffness_npm = \"$k\"\nrest_length_m = 0.2\npoint = [{{ body = \"humerus\", location_m = [0.05, -0.10, 0.0] }}, {{ body = \"forearm\", location_m = [0.04, -0.12, 0.0] }}]\n[[variable]]\nname = \"k\"\nrange = [1.0, 10.0]\nsteps = 2\n[objective]\nkind = \"muscle_effort\"\n",
        m = elbow.join("elbow.osim").display(),
        f = elbow.join("elbow_flexion.mot").display()
    );
    let p = dir.join("boundary.toml");
    std::fs::write(&p, study).unwrap();
    let o = sinew(&[OsStr::new("study"), p.as_os_str(), OsStr::new("--out"), dir.join("out").as_os_str(), OsStr::new("--no-report")]);
    let (stdout, stderr) = text(&o);
    println!("{stdout}{stderr}");
    assert!(o.status.success());
    assert!(stderr.contains("warning: the best design has k = ") && stderr.contains("on the bound of its range"), "{stderr}");
}

#[test]
fn a_study_in_which_no_design_solves_its_frames_exits_non_zero() {
    let dir = temp_dir("failing");
    let elbow = root().join("examples/elbow");
    let study = format!(
        "[study]\nname = \"f\"\nmodel = \"{m}\"\n[[motion]]\nname = \"flexion\"\nfile = \"{f}\"\n[[device]]\nname = \"exo\"\nkind = \"joint_assist\"\ncoordinate = \"elbow_flexion\"\nprofile = \"gravity_compensation\"\ngain = \"$k\"\n[[variable]]\nname = \"k\"\nrange = [1e5, 2e5]\nsteps = 2\n[objective]\nkind = \"effort\"\n",
        m = elbow.join("elbow.osim").display(),
        f = elbow.join("elbow_flexion.mot").display()
    );
    let p = dir.join("failing.toml");
    std::fs::write(&p, study).unwrap();
    let o = sinew(&[OsStr::new("study"), p.as_os_str(), OsStr::new("--out"), dir.join("out").as_os_str(), OsStr::new("--no-report")]);
    let (stdout, stderr) = text(&o);
    println!("{stdout}{stderr}");
    assert!(!o.status.success(), "every frame failed, yet exit 0");
    assert!(stderr.contains("no design solved every frame") && !stdout.contains("best design"), "{stderr}");
    assert!(!stderr.contains("panicked"));
}

#[test]
fn a_missing_file_names_its_os_error_once() {
    let o = sinew(&["inspect", "/nonexistent/model.osim"]);
    let (_, stderr) = text(&o);
    println!("{stderr}");
    assert!(!o.status.success());
    assert_eq!(stderr.matches("No such file").count(), 1, "{stderr}");
}

#[test]
fn an_empty_time_window_is_refused() {
    let elbow = root().join("examples/elbow");
    let out = temp_dir("window");
    let o = sinew(&[
        OsStr::new("inverse-dynamics"),
        OsStr::new("--model"),
        elbow.join("elbow.osim").as_os_str(),
        OsStr::new("--motion"),
        elbow.join("elbow_flexion.mot").as_os_str(),
        OsStr::new("--start"),
        OsStr::new("5"),
        OsStr::new("--end"),
        OsStr::new("1"),
        OsStr::new("--out"),
        out.join("id.sto").as_os_str(),
    ]);
    let (_, stderr) = text(&o);
    println!("{stderr}");
    assert!(!o.status.success() && stderr.contains("--start 5 is after --end 1"), "{stderr}");
    assert!(!out.join("id.sto").exists(), "no empty file written");
}

#[test]
fn a_piped_run_prints_progress_lines() {
    let out = temp_dir("progress");
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args([
            OsStr::new("study"),
            root().join("examples/studies/elbow_cable_grid.toml").as_os_str(),
            OsStr::new("--out"),
            out.as_os_str(),
            OsStr::new("--no-report"),
        ])
        .env("SINEW_PROGRESS_INTERVAL_S", "0")
        .output()
        .unwrap();
    let (stdout, stderr) = text(&o);
    println!("{stdout}{stderr}");
    assert!(o.status.success());
    let lines: Vec<&str> = stdout.lines().filter(|l| l.starts_with("progress: ")).collect();
    assert!(!lines.is_empty() && lines.iter().all(|l| l.contains("/25 designs in ")), "{stdout}");
}
