//! C3D reader (c3dio plus sinew's parameter and force-plate handling): any bytes give a trial or
//! an error, never a panic; the GRF table of a trial that reads is computed too.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(t) = sinew_model::io::c3d::C3dTrial::from_bytes(data, std::path::Path::new("fuzz.c3d")) {
        if !t.plates.is_empty() && t.analog.time_s.len() <= 4096 {
            let _ = t.grf_table(10.0);
        }
    }
});
