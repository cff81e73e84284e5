//! Fuzz target: any plan TOML is a plan whose echo reads back equal, or a located error
//! (docs/spec.md EXP-13). Run with `cargo fuzz run plan -s none`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mindart_runtime::experiment::Plan;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(p) = Plan::from_toml(text, "fuzz.toml") {
        let back = Plan::from_toml(&p.to_toml(), "echo");
        assert_eq!(back.as_ref().ok(), Some(&p), "{back:?}");
        let _ = p.validate();
    }
});
