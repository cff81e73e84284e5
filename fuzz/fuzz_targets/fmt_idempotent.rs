//! Fuzz target: what the formatter accepts it formats to text that parses, and formatting that
//! text again changes nothing (docs/spec.md, "Formatter"). Run with
//! `cargo fuzz run -s none fmt_idempotent -- -dict=mbl.dict`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mindart_lang::syntax::format_source;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(once) = format_source(src) {
        match format_source(&once) {
            Ok(twice) => assert_eq!(once, twice, "fmt is not idempotent"),
            Err(d) => panic!("fmt produced text that does not parse: {d:?}\n{once}"),
        }
    }
});
