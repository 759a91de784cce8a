//! `.osim` reader: any bytes give a model or an error, never a panic, abort or unbounded run.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = sinew_model::io::osim::parse_osim(text, std::path::Path::new("fuzz.osim"));
    }
});
