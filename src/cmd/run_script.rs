//! `mindartc run --script FILE.toml PROGRAM`: one robot on the scripted port (no simulator),
//! for replaying `verify` counterexamples and golden traces; prints what D-20 measured.

use super::{usage_error, write_atomic};
use mindart_lang::ir::Module;
use mindart_runtime::interp::Interp;
use mindart_runtime::observe::{Observation, ProgramObserver};
use mindart_runtime::provenance::content_hash;
use mindart_runtime::scripted::{Script, ScriptedPort};
use mindart_runtime::trace::{header_tables, Event, JsonlTrace, TraceSink, VecTrace};
use std::path::Path;

/// Where a scripted run's results go.
pub struct Outputs<'a> {
    pub trace: Option<&'a Path>,
    pub html: Option<&'a Path>,
    pub program: &'a Path,
    pub json: bool,
}

/// The events in memory (for the summary) and, when a trace or page is wanted, the trace file's
/// records with the program observations of TEAM-5b.
struct ScriptSink {
    events: VecTrace,
    file: Option<JsonlTrace<Vec<u8>>>,
}

impl TraceSink for ScriptSink {
    fn record(&mut self, t_ms: u32, event: Event) {
        if let Some(f) = &mut self.file {
            f.record(t_ms, event.clone());
        }
        self.events.record(t_ms, event);
    }
    fn enabled(&self) -> bool {
        true
    }
    fn observes(&self) -> bool {
        self.file.as_ref().is_some_and(TraceSink::observes)
    }
    fn observe(&mut self, t_ms: u32, what: Observation<'_>) {
        if let Some(f) = &mut self.file {
            f.observe(t_ms, what);
        }
    }
}

/// The module, unless an error other than a hazard (E03xx) stops it.
pub fn runnable(c: &mindart_lang::pipeline::Compiled) -> Option<&Module> {
    let stop = c
        .diagnostics
        .iter()
        .any(|d| d.severity == mindart_lang::diag::Severity::Error && !d.code.starts_with("E03"));
    c.module.as_ref().filter(|_| !stop)
}

pub fn run(
    c: &mindart_lang::pipeline::Compiled,
    m: &Module,
    script: &Path,
    until: u32,
    out: Outputs<'_>,
) -> u8 {
    let json = out.json;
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
    let mut sink = ScriptSink {
        events: VecTrace::new(0),
        file: (out.trace.is_some() || out.html.is_some()).then(|| {
            let mut f = JsonlTrace::new(0, Vec::new());
            f.write_record(&script_header(c, m, script, &text, until, dt, out.program));
            f
        }),
    };
    let mut observer = ProgramObserver::new(m, 1);
    if sink.observes() {
        observer.start(0, 0, &interp, &mut sink);
    }
    let mut now = 0u32;
    while now < until {
        port.set_time(now);
        interp.tick(&mut port, now, dt, &mut sink);
        if sink.observes() {
            observer.after_tick(now, 0, &interp, &mut sink);
            observer.programs(now, std::iter::once(&interp), &mut sink);
        }
        now = match now.checked_add(dt) {
            Some(n) => n,
            None => break,
        };
    }
    let events = sink.events;
    if let Some(f) = sink.file {
        let bytes = match f.finish() {
            Ok(b) => b,
            Err(e) => return usage_error(format!("trace: {e}")),
        };
        if let Some(path) = out.trace {
            if let Err(e) = write_atomic(path, &bytes) {
                return usage_error(format!("cannot write {}: {e}", path.display()));
            }
        }
        if let Some(path) = out.html {
            let code = super::replay::write_page(
                &String::from_utf8_lossy(&bytes),
                path,
                mindart_runtime::replay::DEFAULT_MAX_POSES,
                "the run's trace",
            );
            if code != 0 {
                return code;
            }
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

/// The header of a scripted run's trace (TEAM-5b): the tables of every trace, one robot, no
/// scenario (no arena), and the script that drove the port.
fn script_header(
    c: &mindart_lang::pipeline::Compiled,
    m: &Module,
    script: &Path,
    script_text: &str,
    until: u32,
    dt: u32,
    program: &Path,
) -> serde_json::Value {
    let mut h = header_tables(m, dt, 1);
    h["program"]["path"] = serde_json::json!(program.display().to_string());
    h["program"]["hash"] = serde_json::json!(super::program_hash(c));
    h["script"] = serde_json::json!({
        "path": script.display().to_string(),
        "hash": content_hash(script_text.as_bytes()),
    });
    h["until_ms"] = until.into();
    h["trace_every"] = 1.into();
    h["scenario"] = serde_json::Value::Null;
    h["source"] = super::replay::source_header(c, m);
    h
}
