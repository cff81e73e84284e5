//! `mindartc run --script FILE.toml PROGRAM`: one robot on the scripted port (no simulator),
//! for replaying `verify` counterexamples and golden traces; prints what D-20 measured.

use super::{usage_error, write_atomic};
use mindart_lang::ir::Module;
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::{Script, ScriptedPort};
use mindart_runtime::trace::VecTrace;
use std::fmt::Write as _;
use std::path::Path;

/// The module, unless an error other than a hazard (E03xx) stops it.
pub fn runnable(c: &mindart_lang::pipeline::Compiled) -> Option<&Module> {
    let stop = c
        .diagnostics
        .iter()
        .any(|d| d.severity == mindart_lang::diag::Severity::Error && !d.code.starts_with("E03"));
    c.module.as_ref().filter(|_| !stop)
}

pub fn run(m: &Module, script: &Path, until: u32, trace: Option<&Path>, json: bool) -> u8 {
    let text = match std::fs::read_to_string(script) {
        Ok(t) => t,
        Err(e) => return usage_error(format!("cannot read {}: {e}", script.display())),
    };
    let bad = |e: mindart_runtime::scripted::ScriptError| {
        let at = e
            .span
            .as_ref()
            .map(|r| {
                let line = text.get(..r.start).map_or(0, |t| t.lines().count().max(1));
                format!(":{line}")
            })
            .unwrap_or_default();
        usage_error(format!("{}{at}: {}", script.display(), e.message))
    };
    let s = match Script::parse(&text) {
        Ok(s) => s,
        Err(e) => return bad(e),
    };
    let (until, dt) = match (s.until_ms(), s.tick_ms()) {
        (Ok(u), Ok(dt)) => (u.unwrap_or(until), dt),
        (Err(e), _) | (_, Err(e)) => return bad(e),
    };
    let mut port = match ScriptedPort::new(m, &s) {
        Ok(p) => p,
        Err(e) => return bad(e),
    };
    port.record = false;
    let mut interp = Interp::new(m);
    let mut events = VecTrace::new(0);
    let mut now = 0u32;
    while now < until {
        port.set_time(now);
        interp.tick(&mut port, now, dt, &mut events);
        now = match now.checked_add(dt) {
            Some(n) => n,
            None => break,
        };
    }
    if let Some(path) = trace {
        let mut buf = String::new();
        for e in &events.events {
            let _ = writeln!(buf, "{}", e.to_json_line());
        }
        if let Err(e) = write_atomic(path, buf.as_bytes()) {
            return usage_error(format!("cannot write {}: {e}", path.display()));
        }
    }
    let name = |st: usize, b: usize| {
        m.states
            .get(st)
            .and_then(|s| s.behaviors.get(b))
            .map_or_else(String::new, |x| x.name.clone())
    };
    let state_name = |st: usize| {
        m.states
            .get(st)
            .map_or_else(String::new, |s| s.name.clone())
    };
    let stats: Vec<_> = interp
        .stats()
        .iter()
        .filter(|s| s.starts > 0 || s.waiting_ms > 0)
        .collect();
    if json {
        let rows: Vec<serde_json::Value> = stats
            .iter()
            .map(|s| {
                let mut v = serde_json::to_value(s).unwrap_or_default();
                if let Some(o) = v.as_object_mut() {
                    o.insert("state_name".into(), state_name(s.state).into());
                    o.insert("behavior_name".into(), name(s.state, s.behavior).into());
                }
                v
            })
            .collect();
        let out = serde_json::json!({
            "program": m.name,
            "until_ms": until,
            "tick_ms": dt,
            "final_state": state_name(interp.state()),
            "deadlocks": interp.deadlocks(),
            "events": events.events.len(),
            "behaviors": rows,
        });
        println!("{out}");
    } else {
        println!(
            "{}: {} ticks of {dt}ms on the scripted port; final state {}; {} events; {} deadlock{}",
            m.name,
            until.div_ceil(dt),
            state_name(interp.state()),
            events.events.len(),
            interp.deadlocks(),
            if interp.deadlocks() == 1 { "" } else { "s" }
        );
        println!(
            "\n{:<16} {:<22} {:>7} {:>9} {:>11} {:>14} {:>8}",
            "state", "behavior", "starts", "preempts", "blocking", "ready-start", "misses"
        );
        for s in &stats {
            println!(
                "{:<16} {:<22} {:>7} {:>9} {:>9}ms {:>12}ms {:>8}",
                state_name(s.state),
                name(s.state, s.behavior),
                s.starts,
                s.preemptions,
                s.max_blocking_ms,
                s.max_ready_to_start_ms,
                s.deadline_misses
            );
        }
    }
    0
}
