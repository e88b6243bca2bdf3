//! Arbitrary text through the scenario parser and checker, and on success through the
//! preparation (compensator synthesis, sampling plan): errors are fine, panics are not.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let path = std::path::Path::new("scenarios/fuzz.ron");
        if let Ok(loaded) = testbench::scenario::from_text(text.to_string(), path) {
            let _ = testbench::run::Plan::new(loaded);
        }
    }
});
