//! The bounded-exhaustive soundness harness of `check` against `verify` (rule V-11 of
//! docs/spec.md): an enumerator of every program of a small shape grammar, and the
//! comparison of the static facts (`B(H)`, `B_start(H)`, hazard codes) with what `verify`
//! finds exactly within its horizon.

use mindart_lang::analysis::Analysis;
use mindart_lang::diag::Severity;
use mindart_lang::ir::{Bound, Module};
use mindart_lang::pipeline::compile_str;
use mindart_runtime::verify::{verify, Options};
use std::collections::BTreeMap;

/// The statement shapes a behavior body is made of (each uses the MinDART turret and/or
/// camera): non-atomic and atomic ops, sections, nested locks, waits, repeats.
pub const BODIES: &[&str] = &[
    "aim_turret(0deg)",
    "lock turret {\n                aim_turret(0deg)\n            }",
    "lock turret {\n                aim_turret(0deg)\n            }\n            wait 200ms\n            lock turret {\n                aim_turret(0deg)\n            }",
    "lock camera, turret {\n                b = find_beacon()\n            }",
    "lock camera {\n                lock turret {\n                    aim_turret(0deg)\n                }\n            }",
    "lock turret {\n                wait 100ms\n                lock camera {\n                    b = find_beacon()\n                }\n            }",
    "fix = localize()",
    "lock camera, turret {\n                fix = localize()\n            }",
    "repeat 2 {\n                aim_turret(0deg)\n            }",
    "wait 300ms",
];

pub const H_TRIGGERS: &[&str] = &["when ir_front", "every 1s"];
pub const L_TRIGGERS: &[&str] = &["always", "when ir_left"];
pub const PROTOCOLS: &[&str] = &["none", "inherit", "ceiling"];

/// One behavior of a shape: trigger, body, `preserves turret`, and the state it ends with
/// a `goto` to (after its body), if any.
pub type Beh = (&'static str, &'static str, bool, Option<&'static str>);

/// One program of the grammar.
#[derive(Clone, Debug)]
pub struct Shape {
    pub protocol: &'static str,
    /// `(trigger, body, preserves turret)` per behavior of the initial state `S`, highest
    /// priority first.
    pub behaviors: Vec<(&'static str, &'static str, bool)>,
    /// A second state `T` (reached only by `goto`), with its behaviors; and the `goto T` of
    /// `S`'s behaviors, by index.
    pub second: Vec<Beh>,
    pub goto_from: Vec<usize>,
}

fn push_state(s: &mut String, name: &str, initial: bool, behs: &[Beh]) {
    s.push_str(&format!(
        "    {}state {name} {{\n",
        if initial { "initial " } else { "" }
    ));
    let n = behs.len();
    for (i, (trig, body, pres, goto)) in behs.iter().enumerate() {
        let bname = ["A", "B", "C", "D"].get(i).copied().unwrap_or("E");
        let pres = if *pres { " preserves turret" } else { "" };
        let goto = goto.map_or(String::new(), |t| format!("\n            goto {t}"));
        s.push_str(&format!(
            "        behavior {name}{bname} priority {} {trig}{pres} {{\n            let b: option<angle> = none\n            {body}{goto}\n        }}\n",
            n - i
        ));
    }
    s.push_str("    }\n");
}

impl Shape {
    pub fn one_state(
        protocol: &'static str,
        behaviors: Vec<(&'static str, &'static str, bool)>,
    ) -> Shape {
        Shape {
            protocol,
            behaviors,
            second: Vec::new(),
            goto_from: Vec::new(),
        }
    }

    pub fn source(&self) -> String {
        let mut s = format!(
            "import \"mindart\"\nprogram G on MinDART {{\n    var fix: option<pose> = none\n    resource camera: {p}\n    resource turret: {p}\n",
            p = self.protocol
        );
        let first: Vec<Beh> = self
            .behaviors
            .iter()
            .enumerate()
            .map(|(i, &(t, b, p))| (t, b, p, self.goto_from.contains(&i).then_some("T")))
            .collect();
        push_state(&mut s, "S", true, &first);
        if !self.second.is_empty() {
            push_state(&mut s, "T", false, &self.second);
        }
        s.push_str("}\n");
        s
    }
}

/// Every program of the grammar with two behaviors: 10 × 10 bodies, 2 × 2 triggers,
/// the low behavior preserving the turret or not, 3 protocols: 2 400 programs.
pub fn two_behaviors() -> Vec<Shape> {
    let mut out = Vec::new();
    for &protocol in PROTOCOLS {
        for &ht in H_TRIGGERS {
            for &lt in L_TRIGGERS {
                for &hb in BODIES {
                    for &lb in BODIES {
                        for pres in [false, true] {
                            out.push(Shape::one_state(
                                protocol,
                                vec![(ht, hb, false), (lt, lb, pres)],
                            ));
                        }
                    }
                }
            }
        }
    }
    out
}

/// Three behaviors: a middle one (`when bump_front`) with one of three bodies between two of
/// the two-behavior grammar's (first trigger each, no preserves): 10 × 3 × 10 × 3 = 900.
pub fn three_behaviors() -> Vec<Shape> {
    let mut out = Vec::new();
    for &protocol in PROTOCOLS {
        for &hb in BODIES {
            for &mb in &[BODIES[0], BODIES[1], BODIES[9]] {
                for &lb in BODIES {
                    out.push(Shape::one_state(
                        protocol,
                        vec![
                            ("when ir_front", hb, false),
                            ("when bump_front", mb, false),
                            ("always", lb, false),
                        ],
                    ));
                }
            }
        }
    }
    out
}

/// The second state's behaviors: a high one that returns to `S` after a section or an
/// op, and a low one that holds the turret (or uses it unlocked, or waits).
const T_HIGH: &[&str] = &[BODIES[1], BODIES[0], BODIES[7]];
const T_LOW: &[&str] = &[BODIES[3], BODIES[0], BODIES[9]];

/// Two states with `goto`: `S` of two behaviors (the two-behavior grammar's first triggers,
/// every body pair), one of which (the high or the low one) ends with `goto T`; `T` of two
/// behaviors, its high one (`when bump_front`) ending with `goto S`. In `cargo test` the
/// second state's bodies are the first of `T_HIGH` and `T_LOW` (3 × 10 × 10 × 2 = 600
/// programs); `all_t` takes every pair (5,400).
pub fn two_states(all_t: bool) -> Vec<Shape> {
    let n_t = if all_t { T_HIGH.len() } else { 1 };
    let mut out = Vec::new();
    for &protocol in PROTOCOLS {
        for &hb in BODIES {
            for &lb in BODIES {
                for from in [0, 1] {
                    for &th in &T_HIGH[..n_t] {
                        for &tl in &T_LOW[..n_t] {
                            out.push(Shape {
                                protocol,
                                behaviors: vec![
                                    ("when ir_front", hb, false),
                                    ("always", lb, false),
                                ],
                                second: vec![
                                    ("when bump_front", th, false, Some("S")),
                                    ("always", tl, false, None),
                                ],
                                goto_from: vec![from],
                            });
                        }
                    }
                }
            }
        }
    }
    out
}

/// Four behaviors in one state: two middle ones (a section on the turret, a wait; or an
/// unlocked op) between a high and a low one of the two-behavior grammar's bodies:
/// 3 × 10 × 10 = 300 programs (`all` adds the middle pair of unlocked op and wait: 600).
pub fn four_behaviors(all: bool) -> Vec<Shape> {
    let middles: &[(&str, &str)] = if all {
        &[(BODIES[1], BODIES[9]), (BODIES[0], BODIES[9])]
    } else {
        &[(BODIES[1], BODIES[9])]
    };
    let mut out = Vec::new();
    for &protocol in PROTOCOLS {
        for &hb in BODIES {
            for &(m1, m2) in middles {
                for &lb in BODIES {
                    out.push(Shape::one_state(
                        protocol,
                        vec![
                            ("when ir_front", hb, false),
                            ("when bump_front", m1, false),
                            ("when ir_right", m2, false),
                            ("always", lb, false),
                        ],
                    ));
                }
            }
        }
    }
    out
}

/// What disagreed, by class.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Finding {
    /// `B(H)` is below verify's exact worst case (no allowance: bounds are in whole ticks).
    BoundBelowExact {
        behavior: String,
        bound: Bound,
        exact: u64,
    },
    /// The same for `B_start(H)`.
    StartBoundBelowExact {
        behavior: String,
        bound: Bound,
        exact: u64,
    },
    /// verify found a hazard whose code check does not report.
    MissedHazard(&'static str),
    /// check reports a hazard verify does not find within the horizon.
    Unconfirmed(String),
    /// The search hit its state limit.
    Truncated,
    /// Tightness, not a fault: how far `B(H)` is above verify's exact worst case, bucketed
    /// in ticks (`"exact"`, `"+1 tick"`, `"+2..4 ticks"`, `"+5.. ticks"`, `"unbounded"`), for
    /// every behavior that has any blocking (bound or exact above 0).
    Slack(&'static str),
    /// verify's own search and replay disagree.
    Spurious(&'static str),
}

impl Finding {
    pub fn class(&self) -> String {
        match self {
            Finding::BoundBelowExact { .. } => "B(H) below exact".into(),
            Finding::StartBoundBelowExact { .. } => "B_start(H) below exact".into(),
            Finding::MissedHazard(c) => format!("missed {c}"),
            Finding::Unconfirmed(c) => format!("unconfirmed {c}"),
            Finding::Truncated => "truncated".into(),
            Finding::Slack(b) => format!("tightness: B(H) {b}"),
            Finding::Spurious(c) => format!("spurious {c}"),
        }
    }
    /// Whether this is a soundness violation of check (not merely imprecision).
    pub fn unsound(&self) -> bool {
        matches!(
            self,
            Finding::BoundBelowExact { .. }
                | Finding::StartBoundBelowExact { .. }
                | Finding::MissedHazard(_)
                | Finding::Spurious(_)
        )
    }
}

/// Compiles `src`, verifies it within `horizon_ms` and compares (V-11).
pub fn compare(src: &str, horizon_ms: u32) -> Result<Vec<Finding>, String> {
    let c = compile_str("g.mbl", src, &[]);
    let stop: Vec<_> = c
        .diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error && !d.code.starts_with("E03"))
        .map(|d| format!("{} {}", d.code, d.message))
        .collect();
    let (Some(m), Some(an)) = (c.module.as_ref(), c.analysis.as_ref()) else {
        return Err(format!("does not lower: {stop:?}"));
    };
    if !stop.is_empty() {
        return Err(format!("does not check: {stop:?}"));
    }
    let codes: Vec<&str> = c
        .diagnostics
        .iter()
        .filter(|d| d.code.starts_with("E030") && d.code != "E0306")
        .map(|d| d.code)
        .collect();
    Ok(findings(m, an, &codes, horizon_ms))
}

fn findings(m: &Module, an: &Analysis, codes: &[&str], horizon_ms: u32) -> Vec<Finding> {
    let opts = Options {
        horizon_ms: Some(horizon_ms),
        max_states: 200_000,
        ..Options::default()
    };
    let r = verify(m, &opts, &|_| String::new());
    let mut out = Vec::new();
    // A bound holds for the schedules that do not deadlock: a program that check rejects
    // with E0304 and in which verify confirms the deadlock has no finite worst case to meet.
    let deadlocks = codes.contains(&"E0304") && r.violations.iter().any(|v| v.code == "E0304");
    if r.truncated {
        out.push(Finding::Truncated);
    }
    for b in &r.behaviors {
        let Some(f) = an
            .states
            .iter()
            .find(|s| s.name == b.state)
            .and_then(|s| s.behaviors.iter().find(|x| x.name == b.behavior))
        else {
            continue;
        };
        if deadlocks {
            continue;
        }
        let dt = u64::from(r.dt_ms.max(1));
        match f.blocking {
            Bound::Unbounded => out.push(Finding::Slack("unbounded")),
            Bound::Ms(ms) if ms > 0 || b.blocking_ms > 0 => {
                let ticks = ms.saturating_sub(b.blocking_ms) / dt;
                out.push(Finding::Slack(match ticks {
                    0 => "exact",
                    1 => "+1 tick",
                    2..=4 => "+2..4 ticks",
                    _ => "+5.. ticks",
                }));
            }
            Bound::Ms(_) => {}
        }
        // D-20 and H-time: bounds are whole ticks the runtime cannot exceed; no allowance.
        if let Bound::Ms(ms) = f.blocking {
            if ms < b.blocking_ms {
                out.push(Finding::BoundBelowExact {
                    behavior: b.behavior.clone(),
                    bound: f.blocking,
                    exact: b.blocking_ms,
                });
            }
        }
        if let Bound::Ms(ms) = f.start_blocking {
            if ms < b.start_blocking_ms {
                out.push(Finding::StartBoundBelowExact {
                    behavior: b.behavior.clone(),
                    bound: f.start_blocking,
                    exact: b.start_blocking_ms,
                });
            }
        }
    }
    let mut found: Vec<&'static str> = r.violations.iter().map(|v| v.code).collect();
    found.sort_unstable();
    found.dedup();
    for c in &found {
        if !codes.contains(c) {
            out.push(Finding::MissedHazard(c));
        }
    }
    for c in codes {
        if !found.contains(c) {
            out.push(Finding::Unconfirmed((*c).to_string()));
        }
    }
    for v in &r.spurious {
        out.push(Finding::Spurious(v.code));
    }
    out.sort();
    // One tightness entry per behavior; any other finding once per program.
    out.dedup_by(|a, b| a == b && !matches!(a, Finding::Slack(_)));
    out
}

/// The harness's summary: counts by class and the smallest offenders' sources.
#[derive(Default)]
pub struct Summary {
    pub programs: usize,
    pub not_checked: usize,
    pub by_class: BTreeMap<String, usize>,
    /// Per class and protocol (of the program's resources).
    pub by_protocol: BTreeMap<(String, String), usize>,
    /// Per class, up to 2 offenders (source and findings), shortest source first.
    pub examples: BTreeMap<String, Vec<(String, Vec<Finding>)>>,
}

impl Summary {
    pub fn add(&mut self, src: String, r: Result<Vec<Finding>, String>) {
        self.programs += 1;
        let fs = match r {
            Ok(fs) => fs,
            Err(_) => {
                self.not_checked += 1;
                return;
            }
        };
        let protocol = src
            .lines()
            .find_map(|l| l.trim().strip_prefix("resource turret: "))
            .unwrap_or("?")
            .to_string();
        for f in &fs {
            let class = f.class();
            *self.by_class.entry(class.clone()).or_default() += 1;
            *self
                .by_protocol
                .entry((class.clone(), protocol.clone()))
                .or_default() += 1;
            let ex = self.examples.entry(class).or_default();
            ex.push((src.clone(), fs.clone()));
            ex.sort_by_key(|(s, _)| s.len());
            ex.truncate(2);
        }
    }

    pub fn render(&self) -> String {
        let mut s = format!(
            "{} programs ({} do not check)\n",
            self.programs, self.not_checked
        );
        for (c, n) in &self.by_class {
            s.push_str(&format!("  {n:>6}  {c}\n"));
        }
        for ((c, p), n) in &self.by_protocol {
            s.push_str(&format!("  {n:>6}  {c} under {p}\n"));
        }
        for (c, ex) in &self.examples {
            for (src, fs) in ex {
                s.push_str(&format!("\n--- {c}: {fs:?}\n{src}"));
            }
        }
        s
    }
}
