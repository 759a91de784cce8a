//! Study TOML reader and validation: any bytes give a validated study or an error naming the
//! line, never a panic. The study file sits in a scratch `studies/` folder beside a link to the
//! repository's `examples/elbow`, so the example studies' relative model paths resolve.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

fn scratch() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let root = std::env::temp_dir().join(format!("sinew-fuzz-study-{}", std::process::id()));
        let studies = root.join("studies");
        std::fs::create_dir_all(&studies).unwrap();
        let examples = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
        for d in ["elbow", "arm"] {
            let _ = std::os::unix::fs::symlink(examples.join(d), root.join(d));
        }
        studies.join("fuzz.toml")
    })
}

fuzz_target!(|data: &[u8]| {
    if std::str::from_utf8(data).is_err() {
        return;
    }
    let file = scratch();
    std::fs::write(file, data).unwrap();
    let _ = sinew_design::study::Study::load(file);
});
