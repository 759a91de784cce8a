//! Sharded studies through the `sinew` binary: shard identity (`shard.json`), `sinew study merge`
//! (byte-identical to an unsharded grid run; clear errors for bad shard sets) and the driver
//! script of `sinew study slurm`. Uses the elbow cable grid example (25 designs).

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn elbow_study() -> PathBuf {
    root().join("examples/studies/elbow_cable_grid.toml")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sinew_shards_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sinew<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sinew")).args(args).env_remove("SLURM_ARRAY_TASK_ID").env_remove("SLURM_ARRAY_TASK_COUNT").output().unwrap()
}

fn ok<S: AsRef<OsStr> + std::fmt::Debug>(args: &[S]) -> String {
    let o = sinew(args);
    assert!(o.status.success(), "sinew {args:?} failed:\n{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Asserts failure (non-zero exit, an `error:` message, no panic) and returns stderr.
fn fails(o: Output) -> String {
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "expected failure; stdout {}", String::from_utf8_lossy(&o.stdout));
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    stderr
}

/// Runs `study` as shard `i` of `n` into `dir`.
fn run_shard(study: &Path, dir: &Path, i: usize, n: usize) {
    ok(&[
        OsStr::new("study"),
        study.as_os_str(),
        OsStr::new("--out"),
        dir.as_os_str(),
        OsStr::new("--shard"),
        OsStr::new(&format!("{i}/{n}")),
        OsStr::new("--threads"),
        OsStr::new("2"),
        OsStr::new("--no-report"),
    ]);
}

fn merge(dirs: &[PathBuf], out: &Path) -> Output {
    let mut args: Vec<&OsStr> = vec![OsStr::new("study"), OsStr::new("merge")];
    args.extend(dirs.iter().map(|d| d.as_os_str()));
    args.extend([OsStr::new("--out"), out.as_os_str()]);
    sinew(&args)
}

fn read(p: PathBuf) -> Vec<u8> {
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn four_shards_merge_to_the_unsharded_run_byte_for_byte() {
    let d = temp_dir("grid");
    let study = elbow_study();
    ok(&[OsStr::new("study"), study.as_os_str(), OsStr::new("--out"), d.join("single").as_os_str()]);
    let single_info = String::from_utf8(read(d.join("single/shard.json"))).unwrap();
    assert!(single_info.contains("\"shard\": 0,") && single_info.contains("\"shards\": 1,") && single_info.contains("\"designs\": 25,"), "{single_info}");
    let dirs: Vec<PathBuf> = (0..4).map(|i| d.join(format!("shard_{i}"))).collect();
    for (i, dir) in dirs.iter().enumerate() {
        run_shard(&study, dir, i, 4);
        let info = String::from_utf8(read(dir.join("shard.json"))).unwrap();
        assert!(info.contains(&format!("\"shard\": {i},")) && info.contains("\"shards\": 4,") && info.contains("\"search\": \"grid\""), "{info}");
        assert!(info.contains(&format!("\"designs\": {},", (0..25).filter(|id| id % 4 == i).count())), "{info}");
    }
    // Any order of the shard folders.
    let shuffled = vec![dirs[2].clone(), dirs[0].clone(), dirs[3].clone(), dirs[1].clone()];
    let o = merge(&shuffled, &d.join("merged"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["results.csv", "best.toml", "study.toml", "series_flexion.json"] {
        assert!(read(d.join("single").join(f)) == read(d.join("merged").join(f)), "merged {f} differs from the unsharded run's");
    }
    let merged_info = String::from_utf8(read(d.join("merged/shard.json"))).unwrap();
    assert!(merged_info.contains("\"merged_from\": 4") && merged_info.contains("\"designs\": 25,"), "{merged_info}");
    // The merged folder must not be one of the shards.
    let e = fails(merge(&dirs, &dirs[0]));
    assert!(e.contains("is one of the shard folders"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn shard_index_out_of_range_is_refused() {
    let d = temp_dir("range");
    let study = elbow_study();
    for spec in ["4/4", "7/4", "0/0", "x/4", "1", "-1/4"] {
        let o = sinew(&[OsStr::new("study"), study.as_os_str(), OsStr::new("--out"), d.join("o").as_os_str(), OsStr::new(&format!("--shard={spec}"))]);
        let e = fails(o);
        assert!(e.contains("shard"), "--shard {spec}: {e}");
        if spec == "4/4" {
            assert!(e.contains("out of range") && e.contains("0..4"), "{e}");
        }
    }
    // The same from the Slurm array environment.
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args([OsStr::new("study"), study.as_os_str(), OsStr::new("--out"), d.join("o").as_os_str()])
        .env("SLURM_ARRAY_TASK_ID", "4")
        .env("SLURM_ARRAY_TASK_COUNT", "4")
        .output()
        .unwrap();
    let e = fails(o);
    assert!(e.contains("out of range"), "{e}");
    assert!(!d.join("o/results.csv").exists(), "a refused shard must not write results");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn merging_shards_of_different_studies_is_refused() {
    let d = temp_dir("different");
    // A different study: the elbow grid at 2x2, with absolute model/motion paths.
    let text = std::fs::read_to_string(elbow_study()).unwrap();
    let elbow = root().join("examples/elbow");
    let other = text
        .replace("../elbow/elbow.osim", &elbow.join("elbow.osim").to_string_lossy())
        .replace("../elbow/elbow_flexion.mot", &elbow.join("elbow_flexion.mot").to_string_lossy())
        .replace("steps = 5", "steps = 2");
    assert_ne!(other, text);
    let other_file = d.join("other.toml");
    std::fs::write(&other_file, other).unwrap();
    run_shard(&elbow_study(), &d.join("a0"), 0, 2);
    run_shard(&other_file, &d.join("b1"), 1, 2);
    let e = fails(merge(&[d.join("a0"), d.join("b1")], &d.join("m")));
    assert!(e.contains("different study") && e.contains(&d.join("b1").display().to_string()), "{e}");
    assert!(!d.join("m/results.csv").exists());
    // Different shard counts of the same study.
    run_shard(&elbow_study(), &d.join("c1"), 1, 3);
    let e = fails(merge(&[d.join("a0"), d.join("c1")], &d.join("m")));
    assert!(e.contains("shard 1 of 3") && e.contains("same shard count"), "{e}");
    // Not a shard folder at all.
    let e = fails(merge(&[d.join("a0"), d.clone()], &d.join("m")));
    assert!(e.contains("no shard.json"), "{e}");
    let e = fails(merge(&[d.join("a0"), d.join("does_not_exist")], &d.join("m")));
    assert!(e.contains("no such folder"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn merging_with_a_missing_or_duplicate_shard_is_refused() {
    let d = temp_dir("missing");
    let dirs: Vec<PathBuf> = (0..4).map(|i| d.join(format!("s{i}"))).collect();
    for (i, dir) in dirs.iter().enumerate() {
        if i != 2 {
            run_shard(&elbow_study(), dir, i, 4);
        }
    }
    let e = fails(merge(&[dirs[0].clone(), dirs[1].clone(), dirs[3].clone()], &d.join("m")));
    assert!(e.contains("4 shards") && e.contains("missing shard 2"), "{e}");
    let e = fails(merge(&[dirs[0].clone(), dirs[3].clone()], &d.join("m")));
    assert!(e.contains("missing shards 1, 2"), "{e}");
    let e = fails(merge(&[dirs[0].clone(), dirs[1].clone(), dirs[1].clone(), dirs[3].clone()], &d.join("m")));
    assert!(e.contains("missing shard 2") && e.contains("more than once: 1"), "{e}");
    assert!(!d.join("m/results.csv").exists());
    // A truncated shard (results.csv shorter than its shard.json says).
    run_shard(&elbow_study(), &dirs[2], 2, 4);
    let csv = String::from_utf8(read(dirs[2].join("results.csv"))).unwrap();
    let cut: String = csv.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(dirs[2].join("results.csv"), cut).unwrap();
    let e = fails(merge(&dirs, &d.join("m")));
    assert!(e.contains("2 rows") && e.contains("6 designs"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn slurm_driver_script_submits_an_array_and_a_dependent_merge() {
    let d = temp_dir("slurm");
    let study = elbow_study();
    let script = ok(&[
        OsStr::new("study"),
        OsStr::new("slurm"),
        study.as_os_str(),
        OsStr::new("--shards"),
        OsStr::new("3"),
        OsStr::new("--out"),
        d.join("out").as_os_str(),
    ]);
    assert!(script.starts_with("#!/usr/bin/env bash\n"), "{script}");
    for needle in ["--array=0-2", "--dependency=afterok:\"$array\"", "study merge", "shard_\\${SLURM_ARRAY_TASK_ID}", "SHARDS=3"] {
        assert!(script.contains(needle), "missing {needle:?} in\n{script}");
    }
    if let Ok(s) = Command::new("bash").arg("-n").arg("-c").arg(&script).status() {
        assert!(s.success(), "the driver script is not valid bash:\n{script}");
    }
    let e = fails(sinew(&[OsStr::new("study"), OsStr::new("slurm"), study.as_os_str(), OsStr::new("--shards"), OsStr::new("0")]));
    assert!(e.contains("--shards"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}
