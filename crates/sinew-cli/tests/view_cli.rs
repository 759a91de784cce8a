//! `sinew view`: the standalone page of arm26 over its IK motion with the generated meshes
//! (`scripts/make_view_test_meshes.py`), and its errors for bad inputs. The page is drawn and
//! checked in headless Chromium by `tests/browser/run.sh`.

use sinew_model::reference::{opensim_models, opensim_reference};
use std::path::{Path, PathBuf};
use std::process::Command;

fn meshes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../sinew-model/tests/data/vtp")
}

#[test]
fn writes_a_self_contained_view_with_meshes() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("view_cli");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("arm26.html");
    let r = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["view", "--model"])
        .arg(opensim_models().join("Models/Arm26/arm26.osim"))
        .arg("--motion")
        .arg(opensim_reference().join("arm26/arm26_InverseKinematics.mot"))
        .arg("--meshes")
        .arg(meshes())
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&r.stdout), String::from_utf8_lossy(&r.stderr));
    assert!(r.status.success(), "{text}");
    assert!(text.contains("meshes: 4 of 36"), "{text}");
    assert!(text.contains("32 meshes not drawn") && text.contains("ground_skull.vtp"), "{text}");
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(html.contains("class=\"sv-frames\"") && html.contains("class=\"sv-meshes\"") && html.contains("getContext(\"webgl\""));
    let lower = html.to_ascii_lowercase();
    for bad in ["<script src", "<link", "http://", "https://"] {
        assert!(!lower.contains(bad), "view.html contains `{bad}`");
    }
    println!("arm26 view: {} bytes", html.len());
}

#[test]
fn bad_inputs_are_errors_naming_them() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("view_cli_bad");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let model = opensim_models().join("Models/Arm26/arm26.osim");
    let run = |args: &[&std::ffi::OsStr]| {
        let r = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("view").args(args).output().unwrap();
        (r.status.success(), String::from_utf8_lossy(&r.stderr).to_string())
    };
    let out = dir.join("v.html");
    let (ok, e) = run(&["--model".as_ref(), model.as_os_str(), "--study-output".as_ref(), dir.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(!ok && e.contains("view_cli_bad") && e.contains("no view_frames"), "{e}");
    let nowhere = dir.join("no-such-folder");
    let (ok, e) = run(&["--model".as_ref(), model.as_os_str(), "--meshes".as_ref(), nowhere.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(!ok && e.contains("no-such-folder") && e.contains("not a folder"), "{e}");
    // A view file that is not one.
    std::fs::write(dir.join("view_frames_x.bin"), b"garbage").unwrap();
    let (ok, e) = run(&["--model".as_ref(), model.as_os_str(), "--study-output".as_ref(), dir.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(!ok && e.contains("view_frames_x.bin") && e.contains("SNWVIEW1"), "{e}");
    let missing = dir.join("missing.mot");
    let (ok, e) = run(&["--model".as_ref(), model.as_os_str(), "--motion".as_ref(), missing.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert!(!ok && e.contains("missing.mot"), "{e}");
}
