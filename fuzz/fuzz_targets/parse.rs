//! Fuzz target: no input makes the parser (or the formatter on what it accepts) panic, and
//! every diagnostic span lies inside the input. Run with `cargo fuzz run parse`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mindart_lang::source::FileId;
use mindart_lang::syntax::{format_file, parse_file};

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    let mut next_id = 0;
    let (file, diags) = parse_file(src, FileId(0), &mut next_id);
    for d in &diags {
        assert!(d.primary.span.end as usize <= src.len());
    }
    if diags.is_empty() {
        let text = format_file(&file);
        let mut again = 0;
        let (_, d2) = parse_file(&text, FileId(0), &mut again);
        assert!(d2.is_empty(), "formatter produced unparsable text");
    }
});
