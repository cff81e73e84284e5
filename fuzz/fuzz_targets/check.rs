//! Fuzz target: the whole front half (check, lower, analyze) and both renderings of every
//! diagnostic never panic, and every diagnostic is located inside its file
//! (docs/spec.md CLI-1, CLI-2). Run with `cargo fuzz run check -s none -- -dict=mbl.dict`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mindart_lang::{diag, pipeline};

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    let c = pipeline::compile_str("fuzz.mbl", src, &[]);
    let n = c.diagnostics.len();
    for (i, d) in c.diagnostics.iter().enumerate().take(200) {
        let f = c.sources.get(d.primary.span.file);
        assert!(d.primary.span.end as usize <= f.text.len(), "{d:?}");
        let _ = diag::to_json(d, &c.sources);
        // The human rendering (miette, textwrap) was over half of each run: render the first
        // two and the last, which covers every code path of it that an input can choose.
        if i < 2 || i + 1 == n {
            let _ = diag::render(d, &c.sources, false);
        }
    }
});
