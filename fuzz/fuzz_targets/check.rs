//! Fuzz target: the whole front half (check, lower, analyze) and both renderings of every
//! diagnostic never panic, and every diagnostic is located inside its file
//! (docs/spec.md CLI-1, CLI-2). Run with `cargo +nightly fuzz run check -- -dict=mbl.dict`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mindart_lang::{diag, pipeline};

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    let c = pipeline::compile_str("fuzz.mbl", src, &[]);
    for d in c.diagnostics.iter().take(200) {
        let f = c.sources.get(d.primary.span.file);
        assert!(d.primary.span.end as usize <= f.text.len(), "{d:?}");
        let _ = diag::render(d, &c.sources, false);
        let _ = diag::to_json(d, &c.sources);
    }
});
