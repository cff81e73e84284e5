//! The hazards of `docs/spec.md` Part 3, per state: E0301 unbounded priority inversion, E0302 blocking
//! past a deadline, E0303 re-entrancy, E0304 deadlock, E0305 device race, E0306 re-entrant
//! lock (rules H-inversion ... H-relock in `docs/spec.md`), and the lint W0415 (a lock-order
//! cycle that no schedule can close).
//!
//! Knows the IR and the facts of [`super::blocking`]; must not know the AST or the runtime.
//! Every diagnostic names the parties in the paper's words and points at the statements.

use super::blocking::{devices_at, held_floor, preemptible, protocol};
use super::{BlockingTerm, BlockingWhat, StateFacts};
use crate::codes::Code;
use crate::diag::{Applicability, Diagnostic};
use crate::ir::timing::Clock;
use crate::ir::{BehaviorIr, Bound, DeviceId, Instr, Module, Pc, StateIr};
use crate::source::Span;
use crate::syntax::ast::Protocol;
use petgraph::graph::{DiGraph, NodeIndex};
use std::collections::{HashMap, HashSet};

pub(crate) fn dev_name(module: &Module, d: DeviceId) -> &str {
    module
        .platform
        .devices
        .get(d)
        .map(|x| x.name.as_str())
        .unwrap_or("?")
}

fn dev_list(module: &Module, ds: &[DeviceId]) -> String {
    ds.iter()
        .map(|&d| dev_name(module, d))
        .collect::<Vec<_>>()
        .join(", ")
}

fn span_at(b: &BehaviorIr, pc: Pc) -> Span {
    b.spans.get(pc).copied().unwrap_or(b.span)
}

/// The span of the instruction at `pc`, or of its resource list when it is a `Lock`.
fn point_span(b: &BehaviorIr, pc: Pc) -> Span {
    b.sections
        .iter()
        .find(|s| s.start == pc)
        .map_or_else(|| span_at(b, pc), |s| s.span)
}

/// All hazards of state `sid`.
pub fn state_hazards(module: &Module, sid: usize, facts: &StateFacts) -> Vec<Diagnostic> {
    let Some(state) = module.states.get(sid) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    inversion(module, state, facts, &mut out);
    deadlines(module, state, facts, &mut out);
    reentrancy(module, state, &mut out);
    deadlock(module, state, &mut out);
    races(module, state, &mut out);
    relock(module, state, &mut out);
    out
}

/// E0301 (rule H-inversion): R under `none`; L < M < H; L and H lock R; M does not; L's
/// section on R is preemptible. One diagnostic per (H, R), naming the closest such L and the
/// highest such M.
///
/// Also, for every inversion the blocking bound found (`BehaviorFacts::inversions`: a lower
/// holder H can wait on, directly, through a nested lock or through a chain, that a middle
/// behavior can starve, whether or not the middle behavior locks the resource on some path)
/// and that the rule above did not already report for (H, the holder's section): E0301, so
/// an unbounded B(H) from a preempted holder never goes unreported.
fn inversion(module: &Module, state: &StateIr, facts: &StateFacts, out: &mut Vec<Diagnostic>) {
    let bs = &state.behaviors;
    let mut by_prio: Vec<usize> = (0..bs.len()).collect();
    by_prio.sort_by_key(|&i| std::cmp::Reverse(bs[i].priority));
    let ceil = state.ceilings.clone();
    let mut reported: HashSet<(usize, usize, Pc)> = HashSet::new();
    for r in 0..module.platform.devices.len() {
        if protocol(module, r) != Protocol::None {
            continue;
        }
        // Lockers and non-lockers of R, each in `by_prio` order (priority descending): the
        // first non-locker below H is the highest middle behavior, and only a holder below it
        // can be starved by it (a holder's floor is at least its priority).
        let (lockers, others): (Vec<usize>, Vec<usize>) = by_prio
            .iter()
            .copied()
            .partition(|&i| bs[i].devices_locked.contains(&r));
        for &h in &lockers {
            let hb = &bs[h];
            let m = others
                .get(others.partition_point(|&m| bs[m].priority >= hb.priority))
                .copied();
            let found = m.and_then(|m| {
                let mp = bs[m].priority;
                let from = lockers.partition_point(|&l| bs[l].priority >= mp);
                lockers.get(from..)?.iter().find_map(|&l| {
                    let lb = &bs[l];
                    lb.sections
                        .iter()
                        .filter(|s| s.resources.contains(&r) && preemptible(module, lb, s))
                        // Ceiling resources held with R keep L above anything up to them.
                        .find(|sec| mp > held_floor(module, &ceil, lb, sec))
                        .map(|sec| (l, sec, m))
                })
            });
            let Some((l, lsec, m)) = found else { continue };
            if !reported.insert((h, l, lsec.start)) {
                continue;
            }
            let rn = dev_name(module, r);
            let hspan = hb
                .sections
                .iter()
                .find(|s| s.resources.contains(&r))
                .map_or(hb.name_span, |s| s.span);
            let (ln, mn, hn) = (&bs[l].name, &bs[m].name, &hb.name);
            let d = Diagnostic::error(
                    Code::E0301,
                    format!("unbounded priority inversion: {hn} can wait on `{rn}` for as long as {mn} runs"),
                    hspan,
                    format!("{hn} (priority {}) locks `{rn}` here", hb.priority),
                )
                .with_label(lsec.span, format!("held here by lower-priority {ln} (priority {}), which can be preempted inside", bs[l].priority))
                .with_label(bs[m].name_span, format!("{mn} (priority {}) preempts {ln} while {hn} waits", bs[m].priority))
                .with_note(format!("`{rn}` has protocol `none`: {ln} keeps its base priority while it holds `{rn}`"))
                .with_help(format!("declare `resource {rn}: ceiling` (or `inherit`)"));
            out.push(redeclare(
                module,
                r,
                "ceiling",
                Applicability::MachineApplicable,
                d,
            ));
        }
    }
    for &h in &by_prio {
        let (Some(hb), Some(hf)) = (bs.get(h), facts.behaviors.get(h)) else {
            continue;
        };
        // One per (H, resource): the holder at the lowest floor, the one a middle behavior
        // starves first (the others on a chain wait on it).
        let mut invs: Vec<(u32, &super::Inversion)> = hf
            .inversions
            .iter()
            .filter_map(|inv| {
                let lb = bs.get(inv.holder)?;
                let sec = lb.sections.get(inv.section)?;
                Some((held_floor(module, &ceil, lb, sec), inv))
            })
            .collect();
        invs.sort_by_key(|(f, inv)| (inv.resource, *f, inv.holder, inv.section));
        let mut done: Vec<DeviceId> = Vec::new();
        for (floor, inv) in invs {
            let (Some(lb), Some(mb)) = (bs.get(inv.holder), bs.get(inv.preempter)) else {
                continue;
            };
            let Some(lsec) = lb.sections.get(inv.section) else {
                continue;
            };
            let r = inv.resource;
            if done.contains(&r) {
                continue;
            }
            done.push(r);
            if !reported.insert((h, inv.holder, lsec.start)) {
                continue;
            }
            let rn = dev_name(module, r);
            let (ln, mn, hn) = (&lb.name, &mb.name, &hb.name);
            let p = match protocol(module, r) {
                Protocol::None => "none",
                Protocol::Inherit => "inherit",
                Protocol::Ceiling => "ceiling",
            };
            let d = Diagnostic::error(
                    Code::E0301,
                    format!("unbounded priority inversion: {hn} can wait on `{rn}` for as long as {mn} runs"),
                    hb.name_span,
                    format!("{hn} (priority {}) can wait, directly or through the locks it waits on, for `{rn}`", hb.priority),
                )
                .with_label(lsec.span, format!("held here by lower-priority {ln} (priority {}), which can be preempted inside", lb.priority))
                .with_label(mb.name_span, format!("{mn} (priority {}) preempts {ln} while {hn} waits", mb.priority))
                .with_note(format!("`{rn}` has protocol `{p}`: {ln} runs at priority {floor} while it holds `{rn}`, below {mn}"))
                .with_help(format!("declare `resource {rn}: inherit` (or a `ceiling` at least {hn}'s)"));
            // Already `inherit`: the fix is a ceiling whose height is the programmer's call.
            out.push(if p == "inherit" {
                d
            } else {
                redeclare(module, r, "inherit", Applicability::MaybeIncorrect, d)
            });
        }
    }
}

/// `d` with the edit that rewrites `r`'s `resource` declaration to `protocol`, when it has one.
fn redeclare(
    module: &Module,
    r: DeviceId,
    protocol: &str,
    sure: Applicability,
    d: Diagnostic,
) -> Diagnostic {
    let decl = format!("resource {}: {protocol}", dev_name(module, r));
    match module
        .resources
        .iter()
        .find(|x| x.device == r)
        .and_then(|x| x.span)
    {
        Some(span) => d.with_suggestion(span, decl, sure),
        // Undeclared (protocol `none` by default): declare it before the first state, at the
        // canonical indent (program members come in any order).
        None => match module.states.iter().map(|s| s.span).min_by_key(|s| s.start) {
            Some(first) => {
                let at = first.start as usize;
                d.with_suggestion(
                    Span::new(first.file, at, at),
                    format!("{decl}\n\n    "),
                    sure,
                )
            }
            None => d,
        },
    }
}

fn describe(module: &Module, state: &StateIr, t: &BlockingTerm) -> String {
    match &t.what {
        BlockingWhat::AtomicRun { op, .. } => {
            let name = module
                .platform
                .ops
                .get(*op)
                .map_or("?", |o| o.name.as_str());
            format!("{} ({name} in {}, atomic)", t.duration, t.behavior_name)
        }
        BlockingWhat::Section { resources, .. } => format!(
            "{} (section on {} in {})",
            t.duration,
            dev_list(module, resources),
            t.behavior_name
        ),
        BlockingWhat::Preempted {
            resources,
            preempter,
            ..
        } => format!(
            "{} (section on {} in {}, preempted by {})",
            t.duration,
            dev_list(module, resources),
            t.behavior_name,
            state
                .behaviors
                .get(*preempter)
                .map_or("?", |b| b.name.as_str())
        ),
    }
}

/// The blocking equation as a note: `B(H) = 5s (localize in L, atomic) + 0ms = 5s`.
pub(crate) fn equation(
    module: &Module,
    state: &StateIr,
    name: &str,
    total: Bound,
    chain: &[BlockingTerm],
) -> String {
    let terms = if chain.is_empty() {
        "0ms".to_string()
    } else {
        chain
            .iter()
            .map(|t| describe(module, state, t))
            .collect::<Vec<_>>()
            .join(" + ")
    };
    format!("B({name}) = {terms} = {total}")
}

/// E0302 (rule H-deadline): B(H) > deadline.
fn deadlines(module: &Module, state: &StateIr, facts: &StateFacts, out: &mut Vec<Diagnostic>) {
    for (h, b) in state.behaviors.iter().enumerate() {
        let (Some(dl), Some(f)) = (b.deadline_ms, facts.behaviors.get(h)) else {
            continue;
        };
        let dlb = Bound::Ms(u64::from(dl));
        if f.start_blocking <= dlb {
            continue;
        }
        let span = b.deadline_span.unwrap_or(b.name_span);
        let mut d = Diagnostic::error(
            Code::E0302,
            format!(
                "{} can be kept from starting by lower-priority behaviors for {}, longer than its deadline {}",
                b.name, f.start_blocking, dlb
            ),
            span,
            format!("deadline {dlb}"),
        );
        for t in &f.start_chain {
            let msg = match &t.what {
                BlockingWhat::AtomicRun { op, .. } => format!(
                    "{} runs atomic `{}` here for {}: it cannot be preempted",
                    t.behavior_name,
                    module
                        .platform
                        .ops
                        .get(*op)
                        .map_or("?", |o| o.name.as_str()),
                    t.duration
                ),
                BlockingWhat::Section { resources, .. } => format!(
                    "{} holds {} here for {}",
                    t.behavior_name,
                    dev_list(module, resources),
                    t.duration
                ),
                BlockingWhat::Preempted {
                    resources,
                    preempter,
                    ..
                } => format!(
                    "{} holds {} here and can be preempted by {} for an unbounded time",
                    t.behavior_name,
                    dev_list(module, resources),
                    state
                        .behaviors
                        .get(*preempter)
                        .map_or("?", |x| x.name.as_str())
                ),
            };
            d = d.with_label(t.span, msg);
        }
        d = d.with_note(format!(
            "{} > deadline {dlb}",
            equation(module, state, &b.name, f.start_blocking, &f.start_chain)
        ));
        let mut fixes = Vec::new();
        if let Bound::Ms(_) = f.blocking {
            fixes.push(format!(
                "give {} a deadline of at least {}",
                b.name, f.blocking
            ));
        }
        for t in &f.blocking_chain {
            let fix = match &t.what {
                BlockingWhat::AtomicRun { op, .. } => format!(
                    "make `{}` non-atomic or shorter",
                    module
                        .platform
                        .ops
                        .get(*op)
                        .map_or("?", |o| o.name.as_str())
                ),
                BlockingWhat::Section { resources, .. } => {
                    let mut s = format!(
                        "shorten the section on {} in {}",
                        dev_list(module, resources),
                        t.behavior_name
                    );
                    if resources
                        .iter()
                        .any(|&r| protocol(module, r) != Protocol::Ceiling)
                    {
                        s.push_str(" or use `ceiling`");
                    }
                    s
                }
                BlockingWhat::Preempted { resources, .. } => format!(
                    "declare {} with protocol `ceiling` (or `inherit`)",
                    resources
                        .iter()
                        .map(|&r| format!("`resource {}`", dev_name(module, r)))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            if !fixes.contains(&fix) {
                fixes.push(fix);
            }
        }
        d = d.with_help(fixes.join(", or "));
        // Lengthening the deadline is one of the fixes, and maybe not the one wanted.
        if let (Bound::Ms(_), Some(ds)) = (f.blocking, b.deadline_span) {
            d = d.with_suggestion(ds, f.blocking.to_string(), Applicability::MaybeIncorrect);
        }
        out.push(d);
    }
}

// ---- Who can run while a behavior is suspended (rules H-suspend, H-meanwhile) ----
//
// E0303, E0304 and E0305 all ask the same question of the scheduler of D-5..D-13: when a
// behavior's turn ends at some instruction, which other behaviors can run before it continues?
// The helpers below answer it from the IR alone; they use none of the blocking module's
// timing model.

fn uses_dev(module: &Module, ins: &Instr, d: DeviceId) -> bool {
    devices_at(module, ins).contains(&d)
}

/// `held(b, pc)`: the devices lexically held before `code[pc]`.
fn held_at(b: &BehaviorIr, pc: Pc) -> &[DeviceId] {
    b.held.get(pc).map_or(&[][..], |h| h.as_slice())
}

/// The first pc of `b` that uses `d` (for the other party's label).
fn first_use(module: &Module, b: &BehaviorIr, d: DeviceId) -> Option<Pc> {
    b.code.iter().position(|i| uses_dev(module, i, d))
}

/// What E0303-E0305 know about who can run when, per state.
struct Sched {
    /// Rule H-ceiling-only: every resource a behavior of the state locks is under `ceiling`.
    ceiling_only: bool,
    /// Rule H-eff-hi: an upper bound of each behavior's effective priority (D-5).
    eff_hi: Vec<u32>,
    /// Per locked device: how many behaviors lock it, and one of them.
    lockers: HashMap<DeviceId, (usize, usize)>,
    /// Each behavior's `inherit` component (union-find root), and per root the highest
    /// member eff with one member that has it, and the highest of the other members.
    root: Vec<usize>,
    top: HashMap<usize, (u32, usize, u32)>,
}

impl Sched {
    fn new(module: &Module, state: &StateIr) -> Sched {
        let bs = &state.behaviors;
        let ceiling_only = bs.iter().all(|b| {
            b.devices_locked
                .iter()
                .all(|&d| protocol(module, d) == Protocol::Ceiling)
        });
        let ceil = |d: DeviceId| state.ceilings.get(d).copied().flatten();
        let mut eff: Vec<u32> = bs
            .iter()
            .map(|b| {
                b.devices_locked
                    .iter()
                    .filter(|&&d| protocol(module, d) == Protocol::Ceiling)
                    .filter_map(|&d| ceil(d))
                    .fold(b.priority, u32::max)
            })
            .collect();
        // A holder of an `inherit` resource runs at the priority of a behavior blocked on it,
        // transitively: sharing an `inherit` resource is symmetric, so the fixpoint gives each
        // behavior the highest priority of its component (union-find, near-linear).
        let mut parent: Vec<usize> = (0..bs.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        let mut first_locker: HashMap<DeviceId, usize> = HashMap::new();
        let mut lockers: HashMap<DeviceId, (usize, usize)> = HashMap::new();
        for (i, b) in bs.iter().enumerate() {
            for &d in &b.devices_locked {
                let e = lockers.entry(d).or_insert((0, i));
                if e.1 != i || e.0 == 0 {
                    e.0 += 1;
                }
                if protocol(module, d) != Protocol::Inherit {
                    continue;
                }
                match first_locker.get(&d) {
                    Some(&j) => {
                        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                        parent[a] = b;
                    }
                    None => {
                        first_locker.insert(d, i);
                    }
                }
            }
        }
        let roots: Vec<usize> = (0..bs.len()).map(|i| root(&mut parent, i)).collect();
        let mut top: HashMap<usize, (u32, usize, u32)> = HashMap::new();
        for (i, &e) in eff.iter().enumerate() {
            let t = top.entry(roots[i]).or_insert((e, i, 0));
            if t.1 == i {
                continue;
            }
            if e > t.0 {
                *t = (e, i, t.0);
            } else {
                t.2 = t.2.max(e);
            }
        }
        for (i, e) in eff.iter_mut().enumerate() {
            *e = top.get(&roots[i]).map_or(*e, |t| t.0);
        }
        Sched {
            ceiling_only,
            eff_hi: eff,
            lockers,
            root: roots,
            top,
        }
    }

    /// H-eff-hi while `b` is not blocked: an upper bound of `x`'s effective priority when
    /// `x` cannot inherit from `b` (D-5: only a behavior blocked on a resource passes its
    /// priority to the holder), so the component's top is taken over its other members.
    fn eff_hi_without(&self, x: usize, b: usize) -> u32 {
        let (Some(&rx), Some(&rb)) = (self.root.get(x), self.root.get(b)) else {
            return self.eff_hi.get(x).copied().unwrap_or(0);
        };
        match self.top.get(&rx) {
            Some(&(_, who, second)) if rx == rb && who == b => second,
            Some(&(first, _, _)) => first,
            None => self.eff_hi.get(x).copied().unwrap_or(0),
        }
    }

    /// Rule H-block-at: a `Lock` of behavior `bi` can find a resource held by another behavior.
    fn can_block(&self, _state: &StateIr, bi: usize, ins: &Instr) -> bool {
        let Instr::Lock { resources } = ins else {
            return false;
        };
        !self.ceiling_only
            && resources.iter().any(|r| {
                self.lockers
                    .get(r)
                    .is_some_and(|&(n, one)| n >= 2 || one != bi)
            })
    }

    /// Rule H-suspend: the turn of behavior `bi` can end at this instruction with the behavior
    /// still started, so that others may run before it continues: `for`, `wait`, `wait until`,
    /// a loop back-edge, a non-atomic op with `takes > 0` (D-15) and a `Lock` that can block
    /// (D-13). An atomic op ends turns too, but keeps its behavior the winner (D-6).
    /// Which instructions these are is the timing model's `preemption_point`; only whether a
    /// `Lock` can block is decided here, from the other behaviors' locks.
    fn suspends(&self, module: &Module, state: &StateIr, bi: usize, ins: &Instr) -> bool {
        let t = Clock::of(module).instr(ins);
        if let Instr::Lock { .. } = ins {
            return t.preemption_point && self.can_block(state, bi, ins);
        }
        t.preemption_point
    }

    /// The least effective priority `b` has at `pc`: its base, raised by the ceilings of the
    /// `ceiling` resources it holds there.
    fn floor(&self, module: &Module, state: &StateIr, b: &BehaviorIr, pc: Pc) -> u32 {
        held_at(b, pc)
            .iter()
            .filter(|&&d| protocol(module, d) == Protocol::Ceiling)
            .filter_map(|&d| state.ceilings.get(d).copied().flatten())
            .fold(b.priority, u32::max)
    }

    /// Rule H-meanwhile: whether behavior `x` can run while behavior `b` is suspended at `pc`.
    fn meanwhile(&self, module: &Module, state: &StateIr, x: usize, b: usize, pc: Pc) -> bool {
        let (Some(xb), Some(bb)) = (state.behaviors.get(x), state.behaviors.get(b)) else {
            return false;
        };
        if x == b {
            return false;
        }
        if self.ceiling_only {
            return xb.priority > self.floor(module, state, bb, pc);
        }
        if xb.priority > bb.priority {
            return true;
        }
        if bb.code.get(pc).is_some_and(|i| self.can_block(state, b, i)) {
            return true;
        }
        // b is not blocked here, so x inherits at most from others (H-eff-hi).
        self.eff_hi_without(x, b) >= bb.priority
    }

    /// Whether some behavior other than `b` that locks `r` can run while `b` is suspended
    /// at a point where it is not blocked (H-meanwhile without the blocking `Lock` case).
    fn other_locker_runs(&self, state: &StateIr, b: usize, r: DeviceId) -> bool {
        let Some(bb) = state.behaviors.get(b) else {
            return true;
        };
        state.behaviors.iter().enumerate().any(|(z, zb)| {
            z != b
                && zb.devices_locked.contains(&r)
                && (zb.priority > bb.priority || self.eff_hi_without(z, b) >= bb.priority)
        })
    }

    /// Per pc of behavior `bi`, the resources no other behavior can hold when `bi` reaches
    /// it (rule H-block-at in context): `bi` held each since its last suspension point at
    /// which another behavior that locks it could run. A `Lock` of only such resources cannot
    /// block. A `Lock` that can block lets any behavior run (D-6), so afterwards only what
    /// `bi` holds is free of others. `None`: not reached.
    fn unshared(&self, module: &Module, state: &StateIr, bi: usize) -> Vec<Option<Vec<DeviceId>>> {
        let Some(b) = state.behaviors.get(bi) else {
            return Vec::new();
        };
        let n = b.code.len();
        let mut input: Vec<Option<Vec<DeviceId>>> = vec![None; n];
        if n == 0 {
            return input;
        }
        input[0] = Some(Vec::new());
        let mut work = vec![0usize];
        while let Some(pc) = work.pop() {
            let Some(st) = input[pc].clone() else {
                continue;
            };
            let ins = &b.code[pc];
            let held = held_at(b, pc);
            let mut cur: Vec<DeviceId> = st.iter().chain(held).copied().collect();
            cur.sort_unstable();
            cur.dedup();
            let out: Vec<DeviceId> = match ins {
                Instr::Lock { resources } => {
                    let free = resources.iter().all(|r| cur.contains(r));
                    let mut o = if free || !self.suspends(module, state, bi, ins) {
                        cur
                    } else {
                        held.to_vec()
                    };
                    o.extend(resources.iter().copied());
                    o
                }
                _ if self.suspends(module, state, bi, ins) => cur
                    .into_iter()
                    .filter(|&r| held.contains(&r) || !self.other_locker_runs(state, bi, r))
                    .collect(),
                _ => cur,
            };
            let mut out = out;
            out.sort_unstable();
            out.dedup();
            for s in ins.successors(pc) {
                if s >= n {
                    continue;
                }
                let new = match &input[s] {
                    None => out.clone(),
                    Some(old) => old.iter().copied().filter(|r| out.contains(r)).collect(),
                };
                if input[s].as_ref() != Some(&new) {
                    input[s] = Some(new);
                    work.push(s);
                }
            }
        }
        input
    }
}

/// Dataflow fact for E0303: whether device D has been used in this activation, and the
/// first suspension point since that use at which D was not held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Use {
    Fresh,
    Used,
    Yielded(Pc),
}

impl Use {
    fn join(self, o: Use) -> Use {
        match (self, o) {
            (Use::Yielded(a), Use::Yielded(b)) => Use::Yielded(a.min(b)),
            (Use::Yielded(a), _) | (_, Use::Yielded(a)) => Use::Yielded(a),
            (Use::Used, _) | (_, Use::Used) => Use::Used,
            _ => Use::Fresh,
        }
    }
}

/// E0303 (rule H-reentrancy): for each behavior L and stateful device D it uses and does not
/// preserve, and each other user X of D in the state (higher or lower priority): a forward
/// dataflow over L's CFG finds a use of D reached after a point where L is suspended without
/// holding D while X can run (H-suspend, H-meanwhile). A suspension point that is itself a use
/// (a non-atomic op on D) counts: the op restarts after preemption. One diagnostic per (L, D),
/// on the first such use, naming the X that reaches it (higher-priority parties first).
fn reentrancy(module: &Module, state: &StateIr, out: &mut Vec<Diagnostic>) {
    let sched = Sched::new(module, state);
    let bs = &state.behaviors;
    for (li, lb) in bs.iter().enumerate() {
        for &d in &lb.devices_used {
            let Some(dev) = module.platform.devices.get(d) else {
                continue;
            };
            if !dev.stateful || lb.preserves.contains(&d) {
                continue;
            }
            let mut xs: Vec<usize> = (0..bs.len())
                .filter(|&x| x != li && bs[x].devices_used.contains(&d))
                .collect();
            xs.sort_by_key(|&x| {
                (
                    bs[x].priority < lb.priority,
                    std::cmp::Reverse(bs[x].priority),
                )
            });
            let mut best: Option<(usize, Pc, Pc)> = None;
            let unshared = sched.unshared(module, state, li);
            // A `Lock` of resources no one else can hold then does not block (H-block-at).
            let free_lock = |pc: Pc, ins: &Instr| match ins {
                Instr::Lock { resources } => unshared
                    .get(pc)
                    .and_then(|u| u.as_ref())
                    .is_some_and(|u| resources.iter().all(|r| u.contains(r))),
                _ => false,
            };
            for &x in &xs {
                let hit = second_use(module, lb, d, |pc, ins| {
                    !free_lock(pc, ins)
                        && sched.suspends(module, state, li, ins)
                        && sched.meanwhile(module, state, x, li, pc)
                });
                if let Some((u, y)) = hit {
                    if best.is_none_or(|(_, bu, _)| u < bu) {
                        best = Some((x, u, y));
                    }
                }
            }
            let Some((xi, use_pc, yield_pc)) = best else {
                continue;
            };
            let xb = &bs[xi];
            let xpc = first_use(module, xb, d).unwrap_or(0);
            let dn = &dev.name;
            let higher = xb.priority > lb.priority;
            let blocked = lb
                .code
                .get(yield_pc)
                .is_some_and(|i| matches!(i, Instr::Lock { .. }));
            let mut diag = Diagnostic::error(
                Code::E0303,
                format!(
                    "re-entrancy hazard: {} uses `{dn}` again after it may have been moved by {}",
                    lb.name, xb.name
                ),
                span_at(lb, use_pc),
                format!("uses `{dn}` expecting the state it left it in"),
            );
            if yield_pc != use_pc {
                let how = if blocked { "blocked" } else { "preempted" };
                diag = diag.with_label(
                    point_span(lb, yield_pc),
                    format!("{} can be {how} here without holding `{dn}`", lb.name),
                );
            } else {
                diag = diag.with_note(format!(
                    "this op yields while it runs and restarts when {} resumes",
                    lb.name
                ));
            }
            let rank = if higher { "higher" } else { "lower" };
            diag = diag.with_label(
                span_at(xb, xpc),
                format!(
                    "{rank}-priority {} (priority {}) uses `{dn}` meanwhile",
                    xb.name, xb.priority
                ),
            );
            if !higher {
                diag = diag.with_note(if blocked {
                    format!(
                        "while {} is blocked in a `lock` it cannot run (D-13, D-6): any behavior of the state can run meanwhile, lower-priority ones included",
                        lb.name
                    )
                } else {
                    format!(
                        "{} can run at or above {}'s priority while it holds a lock (D-5: `ceiling`, or `inherit` from a waiting higher behavior)",
                        xb.name, lb.name
                    )
                });
            }
            let mut diag = diag.with_help(format!(
                "add `preserves {dn}` to {}, or hold `lock {dn}` across the yield",
                lb.name
            ));
            // A second `preserves` clause would be an error (S-12): only a first one is added.
            if lb.preserves.is_empty() {
                let at = lb.priority_span.end as usize;
                diag = diag.with_suggestion(
                    Span::new(lb.priority_span.file, at, at),
                    format!(" preserves {dn}"),
                    Applicability::MachineApplicable,
                );
            }
            out.push(diag);
        }
    }
}

/// The first (by pc) use of `d` reached after a suspension point (as `susp` says) where `d` is
/// not held, with that point.
fn second_use(
    module: &Module,
    b: &BehaviorIr,
    d: DeviceId,
    susp: impl Fn(Pc, &Instr) -> bool,
) -> Option<(Pc, Pc)> {
    let n = b.code.len();
    if n == 0 {
        return None;
    }
    let mut input: Vec<Option<Use>> = vec![None; n];
    input[0] = Some(Use::Fresh);
    let mut work = vec![0usize];
    let mut found: Option<(Pc, Pc)> = None;
    while let Some(pc) = work.pop() {
        let Some(st) = input[pc] else { continue };
        let ins = &b.code[pc];
        let uses = uses_dev(module, ins, d);
        let unheld = !held_at(b, pc).contains(&d);
        let yields = st != Use::Fresh && unheld && susp(pc, ins);
        if uses {
            let hit = match st {
                Use::Yielded(y) => Some(y),
                _ if yields => Some(pc),
                _ => None,
            };
            if let Some(y) = hit {
                if found.is_none_or(|(u, _)| pc < u) {
                    found = Some((pc, y));
                }
            }
        }
        let outst = if uses {
            Use::Used
        } else if yields {
            match st {
                Use::Yielded(y) => Use::Yielded(y),
                _ => Use::Yielded(pc),
            }
        } else {
            st
        };
        for s in ins.successors(pc) {
            if s >= n {
                continue;
            }
            let new = match input[s] {
                None => outst,
                Some(old) => old.join(outst),
            };
            if input[s] != Some(new) {
                input[s] = Some(new);
                work.push(s);
            }
        }
    }
    found
}

/// One lock-order edge instance: section `sec` of behavior `by` takes the edge's inner
/// resource while holding its outer one.
struct Edge {
    by: usize,
    sec: usize,
}

/// One edge of a cycle: (outer, inner, behavior, section index).
type CycleEdge = (DeviceId, DeviceId, usize, usize);

/// How a cycle can close (rule H-deadlock): edge `edge` of the cycle is open because its
/// behavior can end a turn holding the outer resource before it has the inner one.
struct Opening {
    edge: usize,
    why: Why,
}

enum Why {
    /// A suspension point at `pc` between taking the outer lock and the inner `Lock`.
    Between { pc: Pc },
    /// The inner `Lock` can block: behavior `holder` can be suspended at `pc` holding `res`.
    Blocks {
        holder: usize,
        pc: Pc,
        res: DeviceId,
    },
}

/// E0304 (rule H-deadlock): a cycle in the lock-order graph of the state that involves a
/// resource under `none` or `inherit`, whose edges are taken by distinct behaviors (one
/// behavior holds one nest of locks at a time), and which some schedule can close: one of its
/// edges is open (a behavior can be suspended holding the edge's outer lock without its inner
/// one). A cycle whose edges are all closed is never observed deadlocked and is accepted,
/// with the warning W0415.
fn deadlock(module: &Module, state: &StateIr, out: &mut Vec<Diagnostic>) {
    let sched = Sched::new(module, state);
    let nd = module.platform.devices.len();
    let mut g: DiGraph<DeviceId, Vec<Edge>> = DiGraph::new();
    let nodes: Vec<NodeIndex> = (0..nd).map(|d| g.add_node(d)).collect();
    for (bi, b) in state.behaviors.iter().enumerate() {
        for (si, s) in b.sections.iter().enumerate() {
            for &o in &s.outer {
                for &r in &s.resources {
                    if o == r || o >= nd || r >= nd {
                        continue;
                    }
                    let e = match g.find_edge(nodes[o], nodes[r]) {
                        Some(e) => e,
                        None => g.add_edge(nodes[o], nodes[r], Vec::new()),
                    };
                    if let Some(w) = g.edge_weight_mut(e) {
                        w.push(Edge { by: bi, sec: si });
                    }
                }
            }
        }
    }
    for scc in petgraph::algo::tarjan_scc(&g) {
        if scc.len() < 2 {
            continue;
        }
        if scc
            .iter()
            .all(|&n| protocol(module, g[n]) == Protocol::Ceiling)
        {
            continue;
        }
        let found = find_cycle(&g, &scc, |c| opening(module, state, &sched, c));
        let (cycle, open) = match found {
            Found::Open(c, o) => (c, Some(o)),
            Found::Unproved(c) => (c, None),
            Found::Closed(Some(c)) => {
                out.push(closed_cycle(module, state, &c));
                continue;
            }
            Found::Closed(None) => continue,
        };
        let bs = &state.behaviors;
        let sec_span = |by: usize, sec: usize| {
            bs.get(by)
                .and_then(|b| b.sections.get(sec))
                .map_or(state.span, |s| s.span)
        };
        let desc = cycle_desc(module, bs, &cycle);
        let (a0, b0, by0, sec0) = cycle[0];
        let mut d = Diagnostic::error(
            Code::E0304,
            format!("deadlock: locks taken in a cycle ({desc})"),
            sec_span(by0, sec0),
            format!(
                "{} takes `{}` while holding `{}`",
                bs[by0].name,
                dev_name(module, b0),
                dev_name(module, a0)
            ),
        );
        for &(a, b, by, sec) in cycle.iter().skip(1) {
            d = d.with_label(
                sec_span(by, sec),
                format!(
                    "{} takes `{}` while holding `{}`",
                    bs[by].name,
                    dev_name(module, b),
                    dev_name(module, a)
                ),
            );
        }
        match open {
            Some(Opening { edge, why }) => {
                let (o, r, by, _) = cycle[edge];
                let (on, rn, bn) = (dev_name(module, o), dev_name(module, r), &bs[by].name);
                d = match why {
                    Why::Between { pc } => d.with_label(
                        point_span(&bs[by], pc),
                        format!("{bn} can be suspended here holding `{on}` before it takes `{rn}`"),
                    ),
                    Why::Blocks { holder, pc, res } => d.with_label(
                        point_span(&bs[holder], pc),
                        format!(
                            "{} can be suspended here holding `{}`, so {bn} can block on it while holding `{on}`",
                            bs[holder].name,
                            dev_name(module, res)
                        ),
                    ),
                };
            }
            None => {
                d = d.with_note(
                    "the search for a schedule that cannot close this cycle reached its bound"
                        .to_string(),
                );
            }
        }
        let names: Vec<&str> = cycle.iter().map(|(a, ..)| dev_name(module, *a)).collect();
        out.push(
            d.with_note(format!("lock order: {desc}"))
                .with_help(format!(
            "take the locks in one order, or lock them at once: `lock {}`, or use `ceiling`",
            names.join(", ")
        )),
        );
    }
}

/// Whether `target` is reachable from `from`'s successors through pcs strictly between `lo`
/// and `hi` (inside one critical section).
fn reaches(b: &BehaviorIr, from: Pc, target: Pc, lo: Pc, hi: Pc) -> bool {
    let mut seen = vec![false; b.code.len()];
    let mut work: Vec<Pc> = b
        .code
        .get(from)
        .map_or_else(Vec::new, |i| i.successors(from));
    while let Some(p) = work.pop() {
        if p <= lo || p >= hi || p >= seen.len() || seen[p] {
            continue;
        }
        if p == target {
            return true;
        }
        seen[p] = true;
        work.extend(b.code[p].successors(p));
    }
    false
}

/// Rule H-deadlock's openness of a cycle: the first edge whose behavior can end a turn holding
/// the edge's outer resource without its inner one, if any.
fn opening(
    module: &Module,
    state: &StateIr,
    sched: &Sched,
    cycle: &[CycleEdge],
) -> Option<Opening> {
    let bs = &state.behaviors;
    let at_cycle_lock = |z: usize, p: Pc| {
        cycle.iter().any(|&(_, _, by, sec)| {
            by == z
                && bs
                    .get(by)
                    .and_then(|b| b.sections.get(sec))
                    .is_some_and(|s| s.start == p)
        })
    };
    // (a) a suspension point after taking `o` from which the inner `Lock` is reached
    for (edge, &(o, _, by, sec)) in cycle.iter().enumerate() {
        let Some(b) = bs.get(by) else { continue };
        let Some(s) = b.sections.get(sec) else {
            continue;
        };
        let outer = b
            .sections
            .iter()
            .filter(|e| e.start < s.start && e.end > s.end && e.resources.contains(&o))
            .max_by_key(|e| e.start);
        let Some(e) = outer else { continue };
        for pc in (e.start + 1)..e.end {
            if pc == s.start {
                continue;
            }
            let Some(ins) = b.code.get(pc) else { continue };
            // Another behavior of the cycle must be able to run meanwhile (H-meanwhile): a
            // behavior waiting at a `wait` stays the winner, so a lower one cannot take its
            // first lock then (V-11's false alarms).
            let others_run = cycle
                .iter()
                .any(|&(_, _, z, _)| z != by && sched.meanwhile(module, state, z, by, pc));
            if sched.suspends(module, state, by, ins)
                && others_run
                && reaches(b, pc, s.start, e.start, e.end)
            {
                return Some(Opening {
                    edge,
                    why: Why::Between { pc },
                });
            }
        }
    }
    // (b) the inner `Lock` finds a resource held by a behavior suspended elsewhere than at a
    // `Lock` of this cycle, at a point where it holds nothing the blocked behavior holds
    for (edge, &(_, _, by, sec)) in cycle.iter().enumerate() {
        let Some(b) = bs.get(by) else { continue };
        let Some(s) = b.sections.get(sec) else {
            continue;
        };
        let mine = held_at(b, s.start);
        for &x in &s.resources {
            for (z, zb) in bs.iter().enumerate() {
                if z == by {
                    continue;
                }
                for (pc, ins) in zb.code.iter().enumerate() {
                    let h = held_at(zb, pc);
                    if h.contains(&x)
                        && !h.iter().any(|r| mine.contains(r))
                        && !at_cycle_lock(z, pc)
                        && sched.suspends(module, state, z, ins)
                        && sched.meanwhile(module, state, by, z, pc)
                    {
                        return Some(Opening {
                            edge,
                            why: Why::Blocks {
                                holder: z,
                                pc,
                                res: x,
                            },
                        });
                    }
                }
            }
        }
    }
    None
}

enum Found {
    /// A cycle some schedule can close, and how.
    Open(Vec<CycleEdge>, Opening),
    /// The search bound was reached with this cycle found and not shown open: reported.
    Unproved(Vec<CycleEdge>),
    /// Every cycle of distinct behaviors is closed; the first one found, if any.
    Closed(Option<Vec<CycleEdge>>),
}

/// W0415 (rule H-deadlock): a lock-order cycle that no schedule can close, with what would
/// make it a deadlock.
fn closed_cycle(module: &Module, state: &StateIr, cycle: &[CycleEdge]) -> Diagnostic {
    let bs = &state.behaviors;
    let sec_span = |by: usize, sec: usize| {
        bs.get(by)
            .and_then(|b| b.sections.get(sec))
            .map_or(state.span, |s| s.span)
    };
    let step = |&(a, b, by, _): &CycleEdge| {
        format!(
            "{} takes `{}` while holding `{}`",
            bs[by].name,
            dev_name(module, b),
            dev_name(module, a)
        )
    };
    let desc = cycle_desc(module, bs, cycle);
    let (_, _, by0, sec0) = cycle[0];
    let mut d = Diagnostic::warning(
        Code::W0415,
        format!("lock-order cycle that no schedule can close ({desc})"),
        sec_span(by0, sec0),
        step(&cycle[0]),
    );
    for e in cycle.iter().skip(1) {
        d = d.with_label(sec_span(e.2, e.3), step(e));
    }
    let inner: Vec<String> = cycle
        .iter()
        .map(|(_, b, ..)| format!("`{}`", dev_name(module, *b)))
        .collect();
    d.with_note(
        "each behavior takes its inner lock in the same turn as its outer one, and no other behavior holds an inner lock across a turn: at every tick boundary each holds both locks or neither",
    )
    .with_help(format!(
        "a suspension point between the two locks (a `wait`, a `for`, a loop, a non-atomic op, a `lock` that can block), or another behavior holding {} across a turn, would make this a deadlock (E0304); taking the locks in one order keeps it safe",
        inner.join(" or ")
    ))
}

/// The first simple cycle inside `scc` whose edges are taken by pairwise distinct behaviors and
/// which `open` shows can close. The search is bounded (device counts are small; the bound
/// keeps a hostile input cheap); reaching it with a cycle found reports that cycle.
fn find_cycle(
    g: &DiGraph<DeviceId, Vec<Edge>>,
    scc: &[NodeIndex],
    open: impl Fn(&[CycleEdge]) -> Option<Opening>,
) -> Found {
    let mut search = Search {
        g,
        scc,
        open: &open,
        budget: 20_000,
        first: None,
        path: Vec::new(),
        visited: Vec::new(),
    };
    let mut starts = scc.to_vec();
    starts.sort();
    for &start in &starts {
        search.path.clear();
        search.visited = vec![start];
        if let Some(o) = search.dfs(start, start) {
            return Found::Open(search.path, o);
        }
        if search.budget == 0 {
            break;
        }
    }
    match (search.budget, search.first) {
        (0, Some(c)) => Found::Unproved(c),
        (_, first) => Found::Closed(first),
    }
}

struct Search<'a, F: Fn(&[CycleEdge]) -> Option<Opening>> {
    g: &'a DiGraph<DeviceId, Vec<Edge>>,
    scc: &'a [NodeIndex],
    open: &'a F,
    budget: usize,
    first: Option<Vec<CycleEdge>>,
    path: Vec<CycleEdge>,
    visited: Vec<NodeIndex>,
}

impl<F: Fn(&[CycleEdge]) -> Option<Opening>> Search<'_, F> {
    fn dfs(&mut self, start: NodeIndex, at: NodeIndex) -> Option<Opening> {
        use petgraph::visit::EdgeRef;
        let g = self.g;
        let mut nexts: Vec<_> = g.edges(at).collect();
        nexts.sort_by_key(EdgeRef::target);
        for e in nexts {
            let to = e.target();
            if !self.scc.contains(&to) {
                continue;
            }
            for edge in e.weight() {
                if self.budget == 0 {
                    return None;
                }
                self.budget -= 1;
                if self.path.iter().any(|p| p.2 == edge.by) {
                    continue;
                }
                self.path.push((g[at], g[to], edge.by, edge.sec));
                if to == start {
                    if let Some(o) = (self.open)(&self.path) {
                        return Some(o);
                    }
                    if self.first.is_none() {
                        self.first = Some(self.path.clone());
                    }
                } else if !self.visited.contains(&to) {
                    self.visited.push(to);
                    if let Some(o) = self.dfs(start, to) {
                        return Some(o);
                    }
                    self.visited.pop();
                }
                self.path.pop();
            }
        }
        None
    }
}

/// The other party of a race on a device (rule H-race).
enum Partner {
    /// Behavior `by` can run while this use (a non-atomic op) is under way, and uses the
    /// device at `pc`.
    Preempts { by: usize, pc: Pc },
    /// This use can run while the non-atomic op of behavior `of` at `pc` on the device is
    /// under way.
    Interrupts { of: usize, pc: Pc },
}

/// Whether the use of `d` at `pc` of behavior `u` (made without holding `d`) can overlap in
/// time with a use of `d` by another behavior `users` lists, and with which.
fn race_partner(
    module: &Module,
    state: &StateIr,
    sched: &Sched,
    d: DeviceId,
    users: &[usize],
    u: usize,
    pc: Pc,
) -> Option<Partner> {
    let bs = &state.behaviors;
    let ins = bs.get(u)?.code.get(pc)?;
    let mut others: Vec<usize> = users.iter().copied().filter(|&o| o != u).collect();
    others.sort_by_key(|&o| std::cmp::Reverse(bs[o].priority));
    // this op is under way across turns and another user runs meanwhile
    if sched.suspends(module, state, u, ins) {
        for &c in &others {
            if sched.meanwhile(module, state, c, u, pc) {
                let cpc = first_use(module, &bs[c], d).unwrap_or(0);
                return Some(Partner::Preempts { by: c, pc: cpc });
            }
        }
    }
    // this use runs while another user's op on the device is under way
    for &c in &others {
        for (cp, ci) in bs[c].code.iter().enumerate() {
            if uses_dev(module, ci, d)
                && sched.suspends(module, state, c, ci)
                && sched.meanwhile(module, state, u, c, cp)
            {
                return Some(Partner::Interrupts { of: c, pc: cp });
            }
        }
    }
    None
}

/// E0305 (rule H-race): a device used (through ops) by two or more behaviors of the state,
/// used by one of them where it is not held, at a use that can overlap in time with another
/// behavior's use: it is a non-atomic op that can be under way while the other runs, or it can
/// run while the other's non-atomic op is under way. An atomic op is never under way while
/// another behavior runs (D-6). One diagnostic per (b, D), on the first such call.
fn races(module: &Module, state: &StateIr, out: &mut Vec<Diagnostic>) {
    let sched = Sched::new(module, state);
    let bs = &state.behaviors;
    for d in 0..module.platform.devices.len() {
        let users: Vec<usize> = (0..bs.len())
            .filter(|&i| bs[i].devices_used.contains(&d))
            .collect();
        if users.len() < 2 {
            continue;
        }
        let dn = dev_name(module, d);
        for &u in &users {
            let b = &bs[u];
            let found = b.code.iter().enumerate().find_map(|(pc, i)| {
                if !uses_dev(module, i, d) || held_at(b, pc).contains(&d) {
                    return None;
                }
                race_partner(module, state, &sched, d, &users, u, pc).map(|p| (pc, p))
            });
            let Some((pc, partner)) = found else {
                continue;
            };
            let others: Vec<&str> = users
                .iter()
                .filter(|&&o| o != u)
                .map(|&o| bs[o].name.as_str())
                .collect();
            let mut diag = Diagnostic::error(
                Code::E0305,
                format!(
                    "device race: {} uses `{dn}` without holding its lock",
                    b.name
                ),
                span_at(b, pc),
                format!("uses `{dn}` outside a `lock {dn}`"),
            );
            diag = match partner {
                Partner::Preempts { by, pc: cpc } => {
                    let c = &bs[by];
                    diag.with_label(
                        span_at(c, cpc),
                        format!(
                            "{} (priority {}) can run while that op is under way and uses `{dn}` here",
                            c.name, c.priority
                        ),
                    )
                    .with_note(format!(
                        "the op is not atomic and takes time: {} can lose the robot while it runs (D-15, D-7), and the aborted op leaves `{dn}` part-way for the next user",
                        b.name
                    ))
                }
                Partner::Interrupts { of, pc: cpc } => {
                    let c = &bs[of];
                    diag.with_label(
                        span_at(c, cpc),
                        format!(
                            "{} (priority {}) can be suspended in this op on `{dn}`, and {} can run meanwhile",
                            c.name, c.priority, b.name
                        ),
                    )
                }
            };
            out.push(
                diag.with_note(format!(
                    "`{dn}` is shared by {} and {}",
                    b.name,
                    others.join(", ")
                ))
                .with_help(format!("wrap the use in `lock {dn} {{ ... }}`")),
            );
        }
    }
}

/// E0306 (rule H-relock): a `lock` of a resource already held.
fn relock(module: &Module, state: &StateIr, out: &mut Vec<Diagnostic>) {
    for b in &state.behaviors {
        for s in &b.sections {
            let mut seen: Vec<DeviceId> = Vec::new();
            for &r in &s.resources {
                let again = s.outer.contains(&r) || seen.contains(&r);
                seen.push(r);
                if !again {
                    continue;
                }
                let rn = dev_name(module, r);
                let mut d = Diagnostic::error(
                    Code::E0306,
                    format!(
                        "re-entrant lock: {} locks `{rn}` while it already holds it",
                        b.name
                    ),
                    s.span,
                    format!("`{rn}` is already held here"),
                );
                if let Some(o) = b
                    .sections
                    .iter()
                    .find(|o| o.start < s.start && o.end > s.end && o.resources.contains(&r))
                {
                    d = d.with_label(o.span, format!("`{rn}` first locked here"));
                }
                out.push(d.with_help(format!(
                    "remove the inner `lock {rn}`: the outer one already protects this code"
                )));
            }
        }
    }
}

/// `camera → turret in Track, turret → camera in Sweep`: a lock-order cycle in words, for
/// E0304 and W0415 alike.
fn cycle_desc(module: &Module, bs: &[BehaviorIr], cycle: &[CycleEdge]) -> String {
    cycle
        .iter()
        .map(|(a, b, by, _)| {
            format!(
                "{} → {} in {}",
                dev_name(module, *a),
                dev_name(module, *b),
                bs.get(*by).map_or("?", |x| x.name.as_str())
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}
