//! Arbitrary text through the transfer-function parser, and on success through the
//! operations the design core applies to user input: evaluation, norm, analysis.
#![no_main]
use libfuzzer_sys::fuzz_target;
use testbench::lti::{hinf_norm, parse_tf};

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(tf) = parse_tf(text) {
            let _ = tf.freq(1.0);
            if tf.is_proper() && tf.is_stable() && tf.poles.len() < 12 {
                let _ = hinf_norm(&tf);
            }
        }
    }
});
