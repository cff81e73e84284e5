//! Fuzz target: any scenario TOML is either a scenario within the limits or a located error,
//! never a panic or a huge allocation (docs/spec.md D-sim-3, D-sim-3a); a parsed scenario
//! builds a world for a small team. Run with `cargo fuzz run -s none scenario`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mindart_runtime::sim::Scenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(s) = Scenario::from_toml_str("fuzz.toml", text) {
        assert!(s.arena.width <= 10_000.0 && s.arena.height <= 10_000.0);
        let _ = s.check_team(2);
        let _ = s.clone().set("robots.speed", "0.3m/s");
    }
});
