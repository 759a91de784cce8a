//! `sinew forward --integrator`: the semi-implicit ROS2 (adaptive and fixed step) and RK4 on
//! Tug_of_War run and write their states, ending within the error each scheme's own test states
//! (`sinew-simulation/tests/semi_implicit.rs`) of the Runge-Kutta-Merson run at accuracy 1e-9;
//! an unknown integrator, and a fixed-step scheme without `--step`, are refused with a message.

use std::path::Path;
use std::process::Command;

fn sinew(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).output().unwrap()
}

/// Last row of the written states: the block position (m).
fn final_block_position(dir: &Path) -> f64 {
    let t = sinew_model::io::table::Table::read(&dir.join("Tug_of_War_states.sto")).unwrap();
    let i = t.labels.iter().position(|l| l.ends_with("/block_tz/value")).expect("block_tz column");
    *t.columns[i].last().unwrap()
}

#[test]
fn integrators_run_and_bad_choices_are_refused() {
    let model = sinew_model::reference::opensim_models().join("Models/Tug_of_War/Tug_of_War.osim");
    let tmp = std::env::temp_dir().join(format!("sinew_forward_integrators_{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let controls = tmp.join("controls.sto");
    std::fs::write(&controls, "controls\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\ntime\tmuscle1\tmuscle2\n0\t0.8\t0.2\n0.5\t0.8\t0.2\n")
        .unwrap();
    let (m, c) = (model.to_str().unwrap(), controls.to_str().unwrap());
    let run = |name: &str, extra: &[&str]| {
        let out = tmp.join(name);
        let mut args = vec!["forward", "--model", m, "--controls", c, "--t-final", "0.5", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = sinew(&args);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        println!("{name}: {}", String::from_utf8_lossy(&o.stdout).trim());
        final_block_position(&out)
    };
    let reference = run("rkm", &["--accuracy", "1e-9"]);
    for (name, extra, tol) in [
        ("ros2", &["--integrator", "ros2", "--accuracy", "1e-4"][..], 2e-3),
        ("ros2-fixed", &["--integrator", "ros2-fixed", "--step", "5e-4"][..], 1e-3),
        ("rk4", &["--integrator", "rk4", "--step", "2e-4"][..], 1e-5),
    ] {
        let q = run(name, extra);
        // Tug_of_War's block moves about 0.1 m over the run: compare against that range.
        let e = (q - reference).abs() / 0.1;
        println!("{name}: final block position {q} m, RKM 1e-9 {reference} m ({e:.2e} of 0.1 m)");
        assert!(e < tol, "{name}: {e:e}");
    }
    for (extra, want) in [(&["--integrator", "euler"][..], "unknown --integrator"), (&["--integrator", "rk4"][..], "needs --step")] {
        let out = tmp.join("bad");
        let mut args = vec!["forward", "--model", m, "--controls", c, "--t-final", "0.5", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = sinew(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(want), "{extra:?}: {err}");
        println!("{extra:?}: {}", err.trim());
    }
}
