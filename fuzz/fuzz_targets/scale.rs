//! ScaleTool setups and the `.osim` patch writer: any bytes give a setup or an error; any model
//! the reader accepts is written back by `patch_osim` or refused with an error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let p = std::path::Path::new("fuzz.xml");
        let _ = sinew_analyses::setup::ToolSetup::parse(text, p);
        if let Ok(model) = sinew_model::io::osim::parse_osim(text, p) {
            let _ = sinew_model::io::osim::patch::patch_osim(text, p, &model);
        }
    }
});
