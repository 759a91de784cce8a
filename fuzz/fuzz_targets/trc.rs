//! `.trc` marker-trajectory reader: any bytes give trajectories or an error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = sinew_model::io::trc::MarkerTrajectories::parse(text, std::path::Path::new("fuzz.trc"));
    }
});
