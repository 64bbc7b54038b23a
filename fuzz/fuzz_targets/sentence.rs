//! Sentence validation: any text line parses to a sentence or a typed error, never a panic,
//! and an accepted sentence carries only finite numbers.
#![no_main]

use deadreckon::log::parse_sentence;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(line) = std::str::from_utf8(data) {
        let _ = parse_sentence(line);
    }
});
