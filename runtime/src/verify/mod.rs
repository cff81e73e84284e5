//! `mindartc verify`: explicit-state model checking of one robot's program under the tick
//! semantics (Part 9, rules V-n, of `docs/spec.md`). The real [`crate::interp::Interp`] is run
//! over a nondeterministic port ([`port`]) breadth first ([`search`]), watched by the hazard
//! monitors ([`monitor`]); every violation's shortest schedule is exported as a sensor script
//! and replayed on the real scripted port ([`script`]) before it is reported.
//!
//! Owns the verification result as plain data and its text and JSON renderings. Must not
//! know the AST or the checker: it reads the IR, and source locations through a closure.

mod live;
pub mod monitor;
pub mod port;
pub mod script;
pub mod search;
mod walk;

use mindart_lang::ir::{secs_to_ms, Bound, ExprKind, Instr, Module, Trigger};
use mindart_lang::source::Span;
use monitor::Kind;
use std::fmt::Write;

/// What to explore.
#[derive(Clone, Debug)]
pub struct Options {
    /// Ticks below this time are explored; `None`: [`default_horizon`].
    pub horizon_ms: Option<u32>,
    pub dt_ms: u32,
    /// Stop after this many distinct states (the result then says it is incomplete).
    pub max_states: usize,
    /// Report only this behavior (by name; all states).
    pub behavior: Option<String>,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            horizon_ms: None,
            dt_ms: 100,
            max_states: 2_000_000,
            behavior: None,
        }
    }
}

/// V-4: the default horizon covers every behavior's longest path, run one after another,
/// in the initial state: the sum of the bounded `wcet`s plus one tick per instruction
/// (each yield point may take a tick), plus the longest constant `every` period or `after`
/// delay when it is at most twice that sum (so a periodic behavior can run twice, a delayed
/// one once), at least 1 s, at most 60 s.
pub fn default_horizon(m: &Module, dt: u32) -> u32 {
    let mut total: u64 = 0;
    if let Some(st) = m.states.get(m.initial) {
        let period = st
            .behaviors
            .iter()
            .filter_map(|b| match &b.trigger {
                Trigger::Every { period, .. } => match &period.kind {
                    ExprKind::Const(v) => Some(secs_to_ms(v.as_f32())),
                    ExprKind::Param(p) => m.params.get(*p).map(|p| secs_to_ms(p.value.as_f32())),
                    _ => None,
                },
                Trigger::After { delay_ms } => Some(*delay_ms),
                _ => None,
            })
            .max()
            .unwrap_or(0);
        for b in &st.behaviors {
            if let Bound::Ms(ms) = b.wcet {
                total += ms;
            }
            total += b.code.len() as u64 * dt as u64;
        }
        if period as u64 <= 2 * total {
            total += period as u64;
        }
    }
    total.clamp(1000, 60_000) as u32
}

/// The worst case of one behavior.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BehaviorResult {
    pub state: String,
    pub behavior: String,
    /// D-20: the most blocking of one activation, over every explored schedule.
    pub blocking_ms: u64,
    /// The blocking of an activation before it started (what `B_start` bounds).
    pub start_blocking_ms: u64,
    /// The longest ready-to-start time; exact only for a behavior with a deadline (V-2), so
    /// given only for those.
    pub ready_to_start_ms: Option<u64>,
    pub deadline_ms: Option<u32>,
    /// Whether some schedule started it within the horizon.
    pub started: bool,
    /// Whether the replay of the worst blocking's schedule showed the same value.
    pub blocking_confirmed: bool,
    /// Its longest path (H-time's `wcet`, ms; `None`: unbounded), to compare with the
    /// horizon (V-4).
    pub longest_path_ms: Option<u64>,
}

/// One violation with its shortest schedule.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Violation {
    pub code: &'static str,
    pub state: String,
    #[serde(flatten)]
    pub kind: Kind,
    pub message: String,
    /// Where (the behavior's header).
    pub location: String,
    /// Ticks of the counterexample.
    pub ticks: usize,
    /// The tick the replay shows it in.
    pub at_ms: u32,
    /// The counterexample as a sensor script (`mindartc run --script`).
    pub script: String,
    /// One line per tick: who runs, holds, waits, is preempted; the events.
    pub timeline: Vec<String>,
}

/// The result of `verify`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    pub program: String,
    pub horizon_ms: u32,
    pub dt_ms: u32,
    pub states: usize,
    pub transitions: u64,
    /// Ticks fully explored (less than horizon/dt only when `truncated`).
    pub depth: u32,
    pub truncated: bool,
    pub key_bytes: usize,
    /// Distinct keys without the measurements (V-2).
    pub cores: usize,
    pub behaviors: Vec<BehaviorResult>,
    pub violations: Vec<Violation>,
    /// Found by the search but not reproduced by the interpreter on the scripted port.
    pub spurious: Vec<Violation>,
}

/// A source location, `file:line:col`, for a span (the CLI passes the source map's).
pub type Locate<'a> = &'a dyn Fn(Span) -> String;

fn beh_name(m: &Module, state: usize, b: usize) -> String {
    m.states
        .get(state)
        .and_then(|s| s.behaviors.get(b))
        .map_or_else(|| format!("#{b}"), |x| x.name.clone())
}

fn dev_name(m: &Module, d: usize) -> String {
    m.platform
        .devices
        .get(d)
        .map_or_else(|| format!("#{d}"), |x| x.name.clone())
}

fn message(m: &Module, state: usize, k: &Kind) -> String {
    let n = |b| beh_name(m, state, b);
    match *k {
        Kind::DeadlineMiss { behavior } => {
            let d = m
                .states
                .get(state)
                .and_then(|s| s.behaviors.get(behavior))
                .and_then(|b| b.deadline_ms)
                .unwrap_or(0);
            format!("{} starts later than its deadline {d}ms", n(behavior))
        }
        Kind::Deadlock { behavior } => {
            format!("deadlock: {} blocks in a cycle of lock waits", n(behavior))
        }
        Kind::Inversion {
            behavior,
            device,
            by,
        } => format!(
            "priority inversion: {} waits for `{}` (protocol none) held by a lower behavior while {} runs",
            n(behavior),
            dev_name(m, device),
            n(by)
        ),
        Kind::Reentrancy {
            behavior,
            device,
            by,
        } => format!(
            "re-entrancy: {} uses `{}` again after {} used it in between",
            n(behavior),
            dev_name(m, device),
            n(by)
        ),
        Kind::Race {
            behavior,
            device,
            by,
        } => format!(
            "race: {} uses `{}` while {}'s use of it is in progress",
            n(by),
            dev_name(m, device),
            n(behavior)
        ),
    }
}

fn timeline(m: &Module, r: &script::Replay, loc: Locate) -> Vec<String> {
    use crate::trace::Event as E;
    let mut out = Vec::new();
    for t in &r.ticks {
        let st = m.states.get(t.state);
        let name = |b: usize| beh_name(m, t.state, b);
        let mut line = format!("{:>7}ms ", t.t_ms);
        match t.ran {
            Some((b, pc)) => {
                let at = st
                    .and_then(|s| s.behaviors.get(b))
                    .and_then(|x| x.spans.get(pc).or(Some(&x.name_span)))
                    .map(|s| loc(*s))
                    .unwrap_or_default();
                let _ = write!(line, "runs {} ({at})", name(b));
            }
            None => line.push_str("idle"),
        }
        let devs = |ds: &[usize]| {
            ds.iter()
                .map(|d| format!("`{}`", dev_name(m, *d)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut ev = Vec::new();
        for e in &t.events {
            let s = match &e.event {
                E::Ready { b } => format!("{} ready", name(b.1)),
                E::Unready { b } => format!("{} unready", name(b.1)),
                E::Start { b } => format!("{} starts", name(b.1)),
                E::Preempt { b, by } => format!("{} preempted by {}", name(b.1), name(by.1)),
                E::Resume { b } => format!("{} resumes", name(b.1)),
                E::Finish { b } => format!("{} finishes", name(b.1)),
                E::Stop { b } => format!("{} stopped", name(b.1)),
                E::Block { b, resource } => {
                    format!("{} waits for `{}`", name(b.1), dev_name(m, *resource))
                }
                E::Unblock { b, .. } => format!("{} unblocked", name(b.1)),
                E::Deadlock { b } => format!("DEADLOCK at {}", name(b.1)),
                E::LockTake { b, resources } => format!("{} holds {}", name(b.1), devs(resources)),
                E::LockRelease { b, resources } => {
                    format!("{} releases {}", name(b.1), devs(resources))
                }
                E::OpStart { b, op } => format!(
                    "{} starts {}",
                    name(b.1),
                    m.platform.ops.get(*op).map_or("?", |o| o.name.as_str())
                ),
                E::OpEnd { b, op } => format!(
                    "{} ends {}",
                    name(b.1),
                    m.platform.ops.get(*op).map_or("?", |o| o.name.as_str())
                ),
                E::OpAbort { b, op } => format!(
                    "{} aborts {}",
                    name(b.1),
                    m.platform.ops.get(*op).map_or("?", |o| o.name.as_str())
                ),
                E::SensorFault { sensor } => format!(
                    "sensor {} fails",
                    m.platform
                        .sensors
                        .get(*sensor)
                        .map_or("?", |s| s.name.as_str())
                ),
                E::OpFault { b, op } => format!(
                    "{} cuts {} off at its bound",
                    name(b.1),
                    m.platform.ops.get(*op).map_or("?", |o| o.name.as_str())
                ),
                E::StateChange { from, to } => format!(
                    "state {} -> {}",
                    m.states.get(*from).map_or("?", |s| s.name.as_str()),
                    m.states.get(*to).map_or("?", |s| s.name.as_str())
                ),
                E::Command { .. } | E::Save { .. } | E::Restore { .. } => continue,
                E::Grab { .. }
                | E::Drop { .. }
                | E::Returned { .. }
                | E::Collision { .. }
                | E::Localized { .. }
                | E::TargetAppear { .. }
                | E::Death
                | E::Dropout { .. } => continue,
            };
            ev.push(s);
        }
        if !ev.is_empty() {
            let _ = write!(line, ": {}", ev.join("; "));
        }
        for k in &t.found {
            let _ = write!(line, "  <-- {} {}", k.code(), message(m, t.state, k));
        }
        out.push(line);
    }
    out
}

/// Explores `m` and reports per behavior and per violation (V-1..V-10).
pub fn verify(m: &Module, opts: &Options, loc: Locate) -> Report {
    let dt = opts.dt_ms.max(1);
    let horizon = opts.horizon_ms.unwrap_or_else(|| default_horizon(m, dt));
    let lim = search::Limits {
        horizon_ms: horizon,
        dt_ms: dt,
        max_states: opts.max_states.max(1),
    };
    let ex = search::explore(m, &lim);
    let wanted = |state: usize, b: usize| {
        opts.behavior
            .as_ref()
            .is_none_or(|n| *n == beh_name(m, state, b))
    };
    let state_name = |s: usize| m.states.get(s).map_or_else(String::new, |x| x.name.clone());
    // Replays a node's path; `None` when the script does not bind (a bug: reported spurious).
    let replay_node = |node: u32, header: &str| {
        let path = ex.path(node);
        let ans = script::answers(m, &path, dt);
        let text = script::to_script(m, &ans, dt, header);
        let r = crate::scripted::Script::parse(&text)
            .ok()
            .and_then(|s| script::replay(m, &s, Some(path.len() as u32), Some(dt)).ok());
        (text, r, path.len())
    };
    let mut behaviors = Vec::new();
    for (&(state, b), me) in &ex.measured {
        if !wanted(state, b) {
            continue;
        }
        let confirmed = match me.blocking.node {
            None => me.blocking.ms == 0,
            Some(node) => {
                let (_, r, _) = replay_node(node, "");
                r.is_some_and(|r| {
                    r.interp.stats().iter().any(|s| {
                        s.state == state && s.behavior == b && s.max_blocking_ms == me.blocking.ms
                    })
                })
            }
        };
        let ir = m.states.get(state).and_then(|s| s.behaviors.get(b));
        let deadline = ir.and_then(|x| x.deadline_ms);
        let longest_path_ms = match ir.map(|x| x.wcet) {
            Some(Bound::Ms(ms)) => Some(ms),
            _ => None,
        };
        behaviors.push(BehaviorResult {
            state: state_name(state),
            behavior: beh_name(m, state, b),
            blocking_ms: me.blocking.ms,
            start_blocking_ms: me.start_blocking.ms,
            ready_to_start_ms: deadline.map(|_| me.ready_to_start.ms),
            deadline_ms: deadline,
            started: me.started,
            blocking_confirmed: confirmed,
            longest_path_ms,
        });
    }
    let mut violations = Vec::new();
    let mut spurious = Vec::new();
    for (&(state, kind), &node) in &ex.violations {
        if !wanted(state, kind.behavior()) {
            continue;
        }
        let msg = message(m, state, &kind);
        let header = format!(
            "{} {}: {msg}\nshortest schedule found by `mindartc verify`; replay it with\n`mindartc run --script THIS_FILE PROGRAM`",
            kind.code(),
            m.name
        );
        let (text, r, ticks) = replay_node(node, &header);
        let location = m
            .states
            .get(state)
            .and_then(|s| s.behaviors.get(kind.behavior()))
            .map(|x| loc(x.name_span))
            .unwrap_or_default();
        let at = r.as_ref().and_then(|r| {
            r.ticks
                .iter()
                .find(|t| t.state == state && t.found.contains(&kind))
                .map(|t| t.t_ms)
        });
        let v = Violation {
            code: kind.code(),
            state: state_name(state),
            kind,
            message: msg,
            location,
            ticks,
            at_ms: at.unwrap_or(0),
            script: text,
            timeline: r.as_ref().map(|r| timeline(m, r, loc)).unwrap_or_default(),
        };
        if at.is_some() {
            violations.push(v);
        } else {
            spurious.push(v);
        }
    }
    Report {
        program: m.name.clone(),
        horizon_ms: horizon,
        dt_ms: dt,
        states: ex.states,
        transitions: ex.transitions,
        depth: ex.depth,
        truncated: ex.truncated,
        key_bytes: ex.key_bytes,
        cores: ex.cores,
        behaviors,
        violations,
        spurious,
    }
}

impl Report {
    /// Whether verification found a confirmed violation.
    pub fn has_violations(&self) -> bool {
        !self.violations.is_empty()
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The human report (timelines included; scripts are written by the CLI).
    pub fn render_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "verify {}: horizon {}ms, tick {}ms: {} states, {} transitions{}",
            self.program,
            self.horizon_ms,
            self.dt_ms,
            self.states,
            self.transitions,
            if self.truncated {
                format!(
                    " -- INCOMPLETE: state limit reached after {} ticks",
                    self.depth
                )
            } else {
                String::new()
            }
        );
        let _ = writeln!(
            s,
            "\n{:<16} {:<22} {:>11} {:>14} {:>14} {:>9}",
            "state", "behavior", "blocking", "start-block", "ready-start", "deadline"
        );
        for b in &self.behaviors {
            let _ = writeln!(
                s,
                "{:<16} {:<22} {:>9}ms {:>12}ms {:>14} {:>9}{}",
                b.state,
                b.behavior,
                b.blocking_ms,
                b.start_blocking_ms,
                b.ready_to_start_ms.map_or("-".into(), |r| format!("{r}ms")),
                b.deadline_ms.map_or("-".into(), |d| format!("{d}ms")),
                if b.started { "" } else { "  (never started)" }
            );
        }
        let beyond: Vec<String> = self
            .behaviors
            .iter()
            .filter(|b| {
                b.longest_path_ms
                    .is_none_or(|ms| ms > self.horizon_ms as u64)
            })
            .map(|b| match b.longest_path_ms {
                Some(ms) => format!("{} ({ms}ms)", b.behavior),
                None => format!("{} (unbounded)", b.behavior),
            })
            .collect();
        if beyond.is_empty() {
            let _ = writeln!(
                s,
                "\nthe horizon covers every behavior's longest path (H-time)"
            );
        } else {
            let _ = writeln!(
                s,
                "\nlongest paths beyond the horizon: {}",
                beyond.join(", ")
            );
        }
        if self.violations.is_empty() {
            let _ = writeln!(s, "\nno violations within the horizon");
        }
        for v in &self.violations {
            let _ = writeln!(
                s,
                "\nviolation[{}]: {}\n  --> {}\n  shortest schedule, {} ticks:",
                v.code, v.message, v.location, v.ticks
            );
            for l in &v.timeline {
                let _ = writeln!(s, "  {l}");
            }
        }
        for v in &self.spurious {
            let _ = writeln!(
                s,
                "\nspurious[{}]: {} (found by the search, not reproduced by the interpreter)",
                v.code, v.message
            );
        }
        s
    }
}

/// Whether `code[pc]` of any behavior is a `Lock` (used by the harness to size programs).
pub fn has_locks(m: &Module) -> bool {
    m.states
        .iter()
        .flat_map(|s| &s.behaviors)
        .any(|b| b.code.iter().any(|i| matches!(i, Instr::Lock { .. })))
}
