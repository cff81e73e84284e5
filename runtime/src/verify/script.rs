//! Counterexample export and replay (rules V-9, V-10 of `docs/spec.md`): a path of the search
//! is re-run with the nondeterministic port logging its answers, which become a sensor script
//! in the TOML format of [`crate::scripted`]; the script is then replayed by the real
//! interpreter on the real scripted port, with the same monitor watching, to confirm the
//! violation (or call it spurious) and to draw the timeline.
//!
//! Owns the translation of answers to script text and the replay.

use super::monitor::{Kind, Monitor, MonitorSink};
use super::port::{Answer, NondetPort};
use crate::interp::Interp;
use crate::scripted::{Script, ScriptError, ScriptedPort};
use crate::trace::{NoTrace, TraceEvent, VecTrace};
use mindart_lang::ir::{Module, Value};
use mindart_lang::types::COLORS;
use std::fmt::Write;

/// A value in the script's TOML syntax (see `scripted::to_value`).
fn toml_value(v: Value) -> String {
    match v {
        Value::Unit => "0".into(),
        Value::Bool(b) => b.to_string(),
        Value::Int(i) => i.to_string(),
        Value::Num(x) => format!("{x:?}"),
        Value::Pos(x, y) => format!("[{x:?}, {y:?}]"),
        Value::Pose(x, y, t) => format!("[{x:?}, {y:?}, {t:?}]"),
        Value::Color(c) => format!("\"{}\"", COLORS.get(c as usize).copied().unwrap_or("red")),
        Value::None => "\"none\"".into(),
    }
}

fn toml_str(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

/// Re-runs the path `choices` (one vector per tick) and returns the port's answers per tick.
pub fn answers(m: &Module, choices: &[Box<[u8]>], dt: u32) -> Vec<Vec<Answer>> {
    let mut interp = Interp::new(m);
    let mut port = NondetPort::new(m);
    let mut out = Vec::new();
    for (k, c) in choices.iter().enumerate() {
        port.begin_tick(&interp, c);
        port.log = Some(Vec::new());
        interp.tick(&mut port, k as u32 * dt, dt, &mut NoTrace);
        out.push(port.log.take().unwrap_or_default());
    }
    out
}

/// The script that makes the scripted port answer as `answers` did, for `ticks` ticks of `dt`.
pub fn to_script(m: &Module, answers: &[Vec<Answer>], dt: u32, header: &str) -> String {
    let p = &m.platform;
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "# {line}");
    }
    let _ = writeln!(s, "until = \"{}ms\"", answers.len() as u64 * dt as u64);
    let _ = writeln!(s, "tick = \"{dt}ms\"");
    let draws: Vec<String> = answers
        .iter()
        .flatten()
        .filter_map(|a| match a {
            Answer::Random(u) => Some(format!("{u:?}")),
            _ => None,
        })
        .collect();
    if !draws.is_empty() {
        let _ = writeln!(s, "random = [{}]", draws.join(", "));
    }
    let mut last: Vec<Value> = p.sensors.iter().map(|x| Value::zero(&x.ty)).collect();
    for (k, tick) in answers.iter().enumerate() {
        for a in tick {
            if let Answer::Sensor(id, v) = a {
                if last.get(*id) != Some(v) {
                    if let Some(l) = last.get_mut(*id) {
                        *l = *v;
                    }
                    let _ = writeln!(
                        s,
                        "\n[[sensor]]\nname = {}\nat = \"{}ms\"\nvalue = {}",
                        toml_str(&p.sensors[*id].name),
                        k as u64 * dt as u64,
                        toml_value(*v)
                    );
                }
            }
        }
    }
    // Per op: the duration of each start (aborted and unfinished runs take the bound) and
    // the result of each completion.
    for (op, o) in p.ops.iter().enumerate() {
        let mut durations: Vec<u32> = Vec::new();
        let mut open: Option<usize> = None;
        let mut results = Vec::new();
        for a in answers.iter().flatten() {
            match *a {
                Answer::OpStart(x, _) if x == op => {
                    durations.push(o.takes_ms);
                    open = Some(durations.len() - 1);
                }
                Answer::OpDone(x, d, v) if x == op => {
                    if let Some(i) = open.take() {
                        durations[i] = d;
                    }
                    if o.ret.is_some() {
                        results.push(toml_value(v));
                    }
                }
                Answer::OpAbort(x) if x == op => open = None,
                _ => {}
            }
        }
        if durations.is_empty() {
            continue;
        }
        let _ = writeln!(s, "\n[[op]]\nname = {}", toml_str(&o.name));
        let ds: Vec<String> = durations.iter().map(|d| format!("\"{d}ms\"")).collect();
        let _ = writeln!(s, "durations = [{}]", ds.join(", "));
        if !results.is_empty() {
            let _ = writeln!(s, "results = [{}]", results.join(", "));
        }
    }
    s
}

/// One tick of a replay: its time, who ran (index in the state) and at which pc, the events.
#[derive(Clone, Debug)]
pub struct TickView {
    pub t_ms: u32,
    pub state: usize,
    pub ran: Option<(usize, usize)>,
    pub events: Vec<TraceEvent>,
    pub found: Vec<Kind>,
}

/// The replay of a script on the real scripted port.
pub struct Replay<'m> {
    pub ticks: Vec<TickView>,
    pub interp: Interp<'m>,
}

/// Replays `script` for `ticks` ticks of `dt` (the script's own `until`/`tick` when `None`).
pub fn replay<'m>(
    m: &'m Module,
    script: &Script,
    ticks: Option<u32>,
    dt: Option<u32>,
) -> Result<Replay<'m>, ScriptError> {
    let dt = match dt {
        Some(d) => d.max(1),
        None => script.tick_ms()?,
    };
    let n = match ticks {
        Some(n) => n,
        None => script.until_ms()?.unwrap_or(0).div_ceil(dt),
    };
    let mut port = ScriptedPort::new(m, script)?;
    port.record = false;
    let mut interp = Interp::new(m);
    let mut mon = Monitor::new(m);
    let mut out = Vec::new();
    let mut before = Vec::new();
    for k in 0..n {
        let now = k.saturating_mul(dt);
        let state = interp.state();
        let n_beh = m.states.get(state).map_or(0, |s| s.behaviors.len());
        before.clear();
        before.extend((0..n_beh).map(|b| {
            interp
                .activation(b)
                .filter(|a| a.ready)
                .map_or((now, 0), |a| (a.ready_since, a.blocking_ms))
        }));
        let mut waiting = Vec::new();
        super::monitor::waiting(&interp, &mut waiting);
        port.set_time(now);
        let mut trace = VecTrace::new(0);
        let mut sink = MonitorSink {
            m,
            mon: &mut mon,
            inner: &mut trace,
            before: &before,
            now,
            found: Vec::new(),
            starts: Vec::new(),
            finished: None,
        };
        interp.tick(&mut port, now, dt, &mut sink);
        let mut found = sink.found;
        let finished = sink.finished;
        let w = super::monitor::winner(&interp, state, &waiting, finished);
        if let Some(w) = w {
            super::monitor::inversions(m, &interp, state, w, &mut found);
        }
        let ran = w.map(|b| {
            let pc = interp
                .activation(b)
                .filter(|a| a.started && Some(b) != finished)
                .map_or(usize::MAX, |a| a.pc);
            (b, pc)
        });
        out.push(TickView {
            t_ms: now,
            state,
            ran,
            events: trace.events,
            found,
        });
    }
    Ok(Replay { ticks: out, interp })
}
