//! Effective priorities and the worst-case blocking bound B(H) of every behavior of a state
//! (rules H-eff, H-run, H-block in `docs/spec.md`). Ceilings are lowering's
//! (`StateIr::ceilings`, rule H-ceiling); every duration comes from the timing model
//! (`ir::timing`, rule H-time), so each bound is a whole number of ticks.
//!
//! Knows the IR only. The bound is the one the runtime's soundness tests compare with the
//! blocked time they observe, so every term here must be an upper bound on what the scheduler
//! of rule D-winner can do; tightness comes from counting each lower-priority behavior once.

use super::{BehaviorFacts, BlockingTerm, BlockingWhat, Inversion, StateFacts};
use crate::ir::timing::Clock;
use crate::ir::{BehaviorIr, Bound, CriticalSection, DeviceId, Instr, Module, Pc, StateIr};
use crate::syntax::ast::Protocol;

/// The protocol of device `d` (`none` when out of range).
pub(crate) fn protocol(module: &Module, d: DeviceId) -> Protocol {
    module
        .resources
        .iter()
        .find(|r| r.device == d)
        .map(|r| r.protocol)
        .unwrap_or(Protocol::None)
}

/// The devices the instruction at `pc` uses through an op call.
pub(crate) fn devices_at<'m>(module: &'m Module, ins: &Instr) -> &'m [DeviceId] {
    match ins {
        Instr::Call { op, .. } => module
            .platform
            .ops
            .get(*op)
            .map(|o| o.devices.as_slice())
            .unwrap_or(&[]),
        _ => &[],
    }
}

/// Whether the instruction can hand the robot to another behavior (the timing model's
/// preemption point, rule H-time).
pub(crate) fn is_preemption_point(module: &Module, ins: &Instr) -> bool {
    Clock::of(module).instr(ins).preemption_point
}

/// Effective priorities (rule H-eff): base; raised to ceiling(R) for each `ceiling` resource it
/// locks; raised to the priority at which another behavior may wait on an `inherit` resource
/// it also locks, to a fixpoint (transitive inheritance).
pub fn effective_priorities(module: &Module, state: &StateIr, ceil: &[Option<u32>]) -> Vec<u32> {
    let bs = &state.behaviors;
    let mut eff: Vec<u32> = bs
        .iter()
        .map(|b| {
            b.devices_locked
                .iter()
                .filter(|&&d| protocol(module, d) == Protocol::Ceiling)
                .filter_map(|&d| ceil.get(d).copied().flatten())
                .fold(b.priority, u32::max)
        })
        .collect();
    let inherit_locks: Vec<Vec<DeviceId>> = bs
        .iter()
        .map(|b| {
            b.devices_locked
                .iter()
                .copied()
                .filter(|&d| protocol(module, d) == Protocol::Inherit)
                .collect()
        })
        .collect();
    loop {
        let mut changed = false;
        for j in 0..bs.len() {
            for s in &bs[j].sections {
                // The priority j waits at when it blocks on this lock: its base, raised by
                // the ceilings it holds there, or (if it holds an `inherit` resource there)
                // anything it may have inherited.
                let waiter = if s
                    .outer
                    .iter()
                    .any(|&d| protocol(module, d) == Protocol::Inherit)
                {
                    eff[j]
                } else {
                    s.outer
                        .iter()
                        .filter(|&&d| protocol(module, d) == Protocol::Ceiling)
                        .filter_map(|&d| ceil.get(d).copied().flatten())
                        .fold(bs[j].priority, u32::max)
                };
                for i in 0..bs.len() {
                    if i != j
                        && waiter > eff[i]
                        && s.resources.iter().any(|d| {
                            protocol(module, *d) == Protocol::Inherit
                                && inherit_locks[i].contains(d)
                        })
                    {
                        eff[i] = waiter;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            return eff;
        }
    }
}

fn flow_max(cont: &[Bound], ins: &Instr, pc: Pc, n: usize) -> Bound {
    let mut m = Bound::ZERO;
    for s in ins.successors(pc) {
        // Lowering only jumps forward within a tick; a backward flow edge would be a cycle
        // with no yield point, so assume the worst.
        if s <= pc {
            return Bound::Unbounded;
        }
        if s < n {
            m = m.max(cont[s]);
        }
    }
    m
}

/// Whether the holder can be preempted while inside the section (rule H-preemptible).
pub fn preemptible(module: &Module, b: &BehaviorIr, s: &CriticalSection) -> bool {
    s.yields.iter().any(|&pc| {
        b.code
            .get(pc)
            .is_some_and(|i| is_preemption_point(module, i))
    })
}

/// The least effective priority `b` runs at anywhere inside section `s`: its base, raised by
/// the ceilings of the `ceiling` resources it holds there (the section's own and the outer).
pub(crate) fn held_floor(
    module: &Module,
    ceil: &[Option<u32>],
    b: &BehaviorIr,
    s: &CriticalSection,
) -> u32 {
    s.resources
        .iter()
        .chain(s.outer.iter())
        .filter(|&&d| protocol(module, d) == Protocol::Ceiling)
        .filter_map(|&d| ceil.get(d).copied().flatten())
        .fold(b.priority, u32::max)
}

/// A section's duration as blocking: its wcet plus what carries on after its `Unlock`
/// without H getting the robot back (`hold`, rule H-hold).
fn section_block(hold: &[Bound], s: &CriticalSection) -> Bound {
    let tail = hold.get(s.end + 1).copied().unwrap_or(Bound::ZERO);
    s.wcet.add(tail)
}

/// What a waited-on section costs beyond its own ticks because its holder was preempted in
/// it (rule H-resume): the waiter (or a behavior below it) paused the holder, so the holder's
/// resume repeats its restore step (D-9), and an op it was in starts over (D-7, D-15) one
/// turn later than it would have ended: the resume turn is then not one the holder would
/// have spent anyway, one tick more. Only one such resume falls in one wait: the holder runs
/// at or above the waiter's priority from there, and a behavior above that which could
/// preempt it again makes the section unbounded (H-restart, H-restore).
fn resume_cost(module: &Module, b: &BehaviorIr, s: &CriticalSection) -> Bound {
    let clock = Clock::of(module);
    let restarts = b
        .code
        .get(s.start + 1..s.end)
        .is_some_and(|c| c.iter().any(|i| clock.instr(i).restarts));
    clock.bound(Some(clock.resume_ticks(b) + u64::from(restarts)))
}

/// Whether `m` holds `d` at every instruction where it can spend time or be preempted, other
/// than its `Lock`s, `End` and `Goto` (rule H-middle): while another behavior holds `d`, `m`
/// can only be before (or blocked at) a `Lock`, so it runs at most the turn in which it
/// reaches a `Lock` of `d` and blocks there.
/// Every path from its start must reach such a `Lock` before it can finish (a behavior that
/// can finish without it could run again and again).
fn blocks_at_once_on(module: &Module, m: &BehaviorIr, d: DeviceId) -> bool {
    let clock = Clock::of(module);
    let mut seen = vec![false; m.code.len()];
    let mut todo = vec![0];
    while let Some(pc) = todo.pop() {
        let Some(ins) = m.code.get(pc) else {
            return false;
        };
        if std::mem::replace(&mut seen[pc], true) {
            continue;
        }
        match ins {
            Instr::Lock { resources } if resources.contains(&d) => continue,
            Instr::End | Instr::Goto { .. } => return false,
            _ => todo.extend(ins.successors(pc)),
        }
    }
    m.code.iter().enumerate().all(|(pc, ins)| {
        let t = clock.instr(ins);
        matches!(ins, Instr::Lock { .. })
            || t.finishes
            || (!t.ends_turn && t.ticks == Some(0) && !t.preemption_point)
            || m.held.get(pc).is_some_and(|h| h.contains(&d))
    })
}

/// `hold[pc]`: the longest time the behavior keeps H out from `pc` on until it reaches a
/// preemption point at which it holds nothing that keeps H out (rule H-hold). Like the
/// non-preemptible run of H-run, but a `Lock` of a section that keeps H out (`keeps_out`:
/// a resource H's waits reach, or a ceiling at or above H) chains: the holder releases and
/// retakes in the same turn, so H waits through the next section's wcet and what follows it.
fn hold_runs(
    module: &Module,
    b: &BehaviorIr,
    keeps_out: impl Fn(&CriticalSection) -> bool,
) -> Vec<Bound> {
    let clock = Clock::of(module);
    let n = b.code.len();
    let mut hold = vec![Bound::ZERO; n + 1];
    for pc in (0..n).rev() {
        let ins = &b.code[pc];
        let chained = match ins {
            Instr::Lock { .. } => b
                .sections
                .iter()
                .find(|s| s.start == pc && s.end > pc)
                .filter(|s| keeps_out(s)),
            _ => None,
        };
        let t = clock.instr(ins);
        hold[pc] = if let Some(s) = chained {
            let after = hold.get(s.end + 1).copied().unwrap_or(Bound::ZERO);
            s.wcet.add(after).max(flow_max(&hold, ins, pc, n))
        } else if clock.is_atomic_run(ins) {
            // An atomic op keeps its behavior the winner through its ticks (D-6).
            clock.bound(t.ticks).add(flow_max(&hold, ins, pc, n))
        } else if t.preemption_point && !matches!(ins, Instr::Lock { .. }) {
            Bound::ZERO
        } else {
            flow_max(&hold, ins, pc, n)
        };
    }
    hold.truncate(n);
    hold
}

/// A behavior that can preempt `b` inside section `s` while H waits on it and so abort a
/// non-atomic timed op of the section, which restarts (D-7, D-15): one above both H and the
/// least priority the holder runs at there (rule H-restart); or one that preempts it there
/// when it preserves a device with a restore step, which each resume repeats (H-restore).
/// How often it does so is bounded only by its triggers, so such a section is unbounded.
fn restarter(
    module: &Module,
    state: &StateIr,
    ceil: &[Option<u32>],
    b: &BehaviorIr,
    s: &CriticalSection,
    hp: u32,
) -> Option<usize> {
    let clock = Clock::of(module);
    let restartable = b
        .code
        .get(s.start + 1..s.end)
        .is_some_and(|c| c.iter().any(|i| clock.instr(i).restarts));
    // Each resume inside the section costs the restore step of D-9 (rule H-restore).
    let restores = preemptible(module, b, s)
        && b.preserves.iter().any(|&d| {
            module
                .platform
                .devices
                .get(d)
                .is_some_and(|dev| dev.restore_ms > 0)
        });
    if !restartable && !restores {
        return None;
    }
    let f = held_floor(module, ceil, b, s).max(hp);
    state
        .behaviors
        .iter()
        .enumerate()
        .filter(|(_, m)| m.priority > f && !stalled_on_section(module, m, s))
        .max_by_key(|(_, m)| m.priority)
        .map(|(i, _)| i)
}

/// Whether `x` is stalled (H-middle) on a resource of `s`: preempting the holder there, it
/// blocks on that resource in the same turn and stays blocked until the holder releases it,
/// so it costs the holder one resume and not an unbounded number (rule H-restart).
fn stalled_on_section(module: &Module, x: &BehaviorIr, s: &CriticalSection) -> bool {
    s.resources.iter().any(|&d| blocks_at_once_on(module, x, d))
}

/// What the behaviors above H and the holder's floor that are stalled on `s` add to it
/// (rule H-restart): each can preempt the holder once while H waits, and the holder then
/// repeats its restore step and starts an aborted op over (at most the op's ticks of lost
/// progress, its start turn included); a turn lost to X alone is not the holder's.
fn stall_cost(
    module: &Module,
    state: &StateIr,
    ceil: &[Option<u32>],
    b: &BehaviorIr,
    s: &CriticalSection,
    hp: u32,
) -> Bound {
    let f = held_floor(module, ceil, b, s).max(hp);
    let n = state
        .behaviors
        .iter()
        .filter(|m| m.priority > f && stalled_on_section(module, m, s))
        .count() as u64;
    preempted_cost(module, b, s, n)
}

/// What `n` preemptions of the holder `b` inside `s` while H waits cost it (rules H-restart,
/// H-middle): each repeats its restore step (D-9) and starts an aborted op over, losing at
/// most the op's ticks of progress, its start turn included (D-7, D-15). Zero when `s` has no
/// preemption point (it is never seen held).
fn preempted_cost(module: &Module, b: &BehaviorIr, s: &CriticalSection, n: u64) -> Bound {
    let clock = Clock::of(module);
    if n == 0 || !preemptible(module, b, s) {
        return Bound::ZERO;
    }
    let op = b
        .code
        .get(s.start + 1..s.end)
        .into_iter()
        .flatten()
        .map(|i| clock.instr(i))
        .filter(|t| t.restarts)
        .filter_map(|t| t.ticks)
        .max()
        .unwrap_or(0);
    clock.bound(Some(
        n.saturating_mul(clock.resume_ticks(b).saturating_add(op)),
    ))
}

/// Sections of `b` nested inside `outer` (strictly).
fn nested<'a>(
    b: &'a BehaviorIr,
    outer: &'a CriticalSection,
) -> impl Iterator<Item = &'a CriticalSection> + 'a {
    b.sections
        .iter()
        .filter(move |s| s.start > outer.start && s.end < outer.end)
}

/// All facts of state `sid`.
pub fn state_facts(module: &Module, sid: usize) -> StateFacts {
    let Some(state) = module.states.get(sid) else {
        return StateFacts {
            name: String::new(),
            ceilings: Vec::new(),
            behaviors: Vec::new(),
        };
    };
    let ceil = state.ceilings.clone();
    let eff = effective_priorities(module, state, &ceil);
    let behaviors = state
        .behaviors
        .iter()
        .enumerate()
        .map(|(h, b)| {
            let (blocking, chain, inversions) = blocking_of(module, state, &ceil, h, false);
            let (start_blocking, start_chain, _) = blocking_of(module, state, &ceil, h, true);
            let slack_ms = match (b.deadline_ms, start_blocking) {
                (Some(d), Bound::Ms(bl)) => Some(i64::from(d) - bl.min(i64::MAX as u64) as i64),
                _ => None,
            };
            BehaviorFacts {
                name: b.name.clone(),
                base_priority: b.priority,
                effective_priority: eff.get(h).copied().unwrap_or(b.priority),
                locks: b.devices_locked.clone(),
                uses: b.devices_used.clone(),
                blocking,
                blocking_chain: chain,
                start_blocking,
                start_chain,
                inversions,
                deadline_ms: b.deadline_ms,
                slack_ms,
            }
        })
        .collect();
    StateFacts {
        name: state.name.clone(),
        ceilings: ceil,
        behaviors,
    }
}

/// The resources a behavior's waits can reach (rule H-reach): `inherit` resources locked by
/// any behavior of priority >= H (one of them blocking hands H's priority down), `none`
/// resources H itself locks, closed under nesting in lower-priority behaviors (a holder may
/// itself block on an inner lock).
///
/// Before H starts (`before_start`), H itself waits on no lock: only `inherit` resources of
/// strictly higher behaviors count (a lower holder runs at their priority while H is ready).
fn reach(module: &Module, state: &StateIr, h: usize, before_start: bool) -> Vec<DeviceId> {
    let hp = state.behaviors[h].priority;
    let mut r: Vec<DeviceId> = Vec::new();
    for (i, b) in state.behaviors.iter().enumerate() {
        for &d in &b.devices_locked {
            let p = protocol(module, d);
            let start = if before_start {
                p == Protocol::Inherit && b.priority > hp
            } else {
                (p == Protocol::Inherit && b.priority >= hp) || (p == Protocol::None && i == h)
            };
            if start && !r.contains(&d) {
                r.push(d);
            }
        }
    }
    // A lower section keeps H out when H's waits reach it or it holds a ceiling at or above
    // H; a lock nested in it can block its holder, and H then waits for that lock's holder
    // too (rule H-reach: the ceiling case is issue 11's classes 1 and 2).
    let ceiling_reaches = |d: &DeviceId| {
        protocol(module, *d) == Protocol::Ceiling
            && state
                .ceilings
                .get(*d)
                .copied()
                .flatten()
                .is_some_and(|c| c >= hp)
    };
    loop {
        let mut changed = false;
        for b in state.behaviors.iter().filter(|b| b.priority < hp) {
            for s in &b.sections {
                let waited = s.resources.iter().any(|d| r.contains(d));
                if waited || s.resources.iter().any(ceiling_reaches) {
                    for inner in nested(b, s) {
                        for &d in &inner.resources {
                            // Through a ceiling section only a lock that can be held by a
                            // preemptible holder blocks: a `ceiling` resource's holder runs at
                            // or above every locker of it, so a locker never finds it held.
                            let blocks = waited || protocol(module, d) != Protocol::Ceiling;
                            if blocks && !r.contains(&d) {
                                r.push(d);
                                changed = true;
                            }
                        }
                    }
                }
            }
        }
        if !changed {
            r.sort_unstable();
            return r;
        }
    }
}

/// One candidate term with the resource it is charged to (for the per-resource bound).
struct Item {
    term: Cand,
    resource: Option<DeviceId>,
}

/// A candidate term, allocation-free until it makes the final bound.
#[derive(Clone, Copy)]
struct Cand {
    behavior: usize,
    what: What,
    duration: Bound,
    span: crate::source::Span,
}

#[derive(Clone, Copy)]
enum What {
    Atomic {
        op: usize,
        pc: Pc,
    },
    /// Index into the behavior's sections.
    Section(usize),
    Preempted(usize, usize),
}

fn materialize(state: &StateIr, c: &Cand) -> BlockingTerm {
    let b = &state.behaviors[c.behavior];
    let sec = |i: usize| {
        b.sections
            .get(i)
            .map_or((Vec::new(), 0), |s| (s.resources.clone(), s.start))
    };
    let what = match c.what {
        What::Atomic { op, pc } => BlockingWhat::AtomicRun { op, pc },
        What::Section(i) => {
            let (resources, start) = sec(i);
            BlockingWhat::Section { resources, start }
        }
        What::Preempted(i, m) => {
            let (resources, start) = sec(i);
            BlockingWhat::Preempted {
                resources,
                start,
                preempter: m,
            }
        }
    };
    BlockingTerm {
        behavior: c.behavior,
        behavior_name: b.name.clone(),
        what,
        duration: c.duration,
        span: c.span,
    }
}

/// B(H) and its terms (rule H-block).
///
/// For each lower-priority L: `first(L)` is what L can hold H up with if it is the one
/// running when H becomes ready (its longest non-preemptible run, or its longest section on a
/// `ceiling` resource with ceiling >= prio(H)); `chain(L)` is its longest section on a resource
/// H's waits can reach. Then
/// `B_beh = max over L0 of first(L0) + sum over L != L0 of chain(L)` (each lower behavior blocks
/// once), `B_res = max first + sum over reached R of the longest lower section on R` (each
/// resource blocks once), and B(H) = min(B_beh, B_res).
///
/// With `before_start`, the bound covers only the time from ready to start (what a `deadline`
/// limits): the same terms, with the reach of rule H-reach-start.
fn blocking_of(
    module: &Module,
    state: &StateIr,
    ceil: &[Option<u32>],
    h: usize,
    before_start: bool,
) -> (Bound, Vec<BlockingTerm>, Vec<Inversion>) {
    let hp = state.behaviors[h].priority;
    let reached = reach(module, state, h, before_start);
    let mut inversions = Vec::new();
    let lower: Vec<usize> = (0..state.behaviors.len())
        .filter(|&l| state.behaviors[l].priority < hp)
        .collect();
    let mut firsts: Vec<Option<Cand>> = Vec::new();
    let mut chains: Vec<Vec<Item>> = Vec::new();
    for &l in &lower {
        let b = &state.behaviors[l];
        let keeps_out = |s: &CriticalSection| {
            s.resources.iter().any(|&d| {
                reached.contains(&d)
                    || (protocol(module, d) == Protocol::Ceiling
                        && ceil.get(d).copied().flatten().is_some_and(|c| c >= hp))
            })
        };
        let hold = hold_runs(module, b, keeps_out);
        let cont = &hold;
        let mut first: Option<Cand> = None;
        let mut consider = |t: Cand| {
            if first.as_ref().is_none_or(|f| t.duration > f.duration) {
                first = Some(t);
            }
        };
        let clock = Clock::of(module);
        for (pc, ins) in b.code.iter().enumerate() {
            if let (true, Instr::Call { op, .. }) = (clock.is_atomic_run(ins), ins) {
                let span = b.spans.get(pc).copied().unwrap_or(b.span);
                consider(Cand {
                    behavior: l,
                    what: What::Atomic { op: *op, pc },
                    duration: cont[pc],
                    span,
                });
            }
        }
        let mut items = Vec::new();
        for (si, s) in b.sections.iter().enumerate() {
            let counts_ceiling = s.resources.iter().any(|&d| {
                protocol(module, d) == Protocol::Ceiling
                    && ceil.get(d).copied().flatten().is_some_and(|c| c >= hp)
            });
            if counts_ceiling {
                consider(match restarter(module, state, ceil, b, s, hp) {
                    Some(m) => Cand {
                        behavior: l,
                        what: What::Preempted(si, m),
                        duration: Bound::Unbounded,
                        span: s.span,
                    },
                    None => Cand {
                        behavior: l,
                        what: What::Section(si),
                        duration: section_block(cont, s)
                            .add(stall_cost(module, state, ceil, b, s, hp)),
                        span: s.span,
                    },
                });
            }
            for &d in s.resources.iter().filter(|d| reached.contains(d)) {
                let p = protocol(module, d);
                // A holder under `none` (or a ceiling below H) runs only if nothing between it
                // and H is ready: anything in between can starve it (rule H-block, case none).
                let floor = match p {
                    Protocol::Inherit => None,
                    Protocol::None | Protocol::Ceiling => Some(held_floor(module, ceil, b, s)),
                };
                // Middle behaviors that hold `d` wherever they take time cannot starve the
                // holder: each runs at most the one tick in which it blocks on `d` (rule
                // H-middle); any other middle behavior can.
                let mut stalled = 0u64;
                let middle = floor.and_then(|f| {
                    state
                        .behaviors
                        .iter()
                        .enumerate()
                        .filter(|(_, m)| m.priority > f && m.priority < hp)
                        .filter(|(_, m)| {
                            let immune = blocks_at_once_on(module, m, d);
                            stalled += u64::from(immune);
                            !immune
                        })
                        .max_by_key(|(_, m)| m.priority)
                        .map(|(i, _)| i)
                });
                // Each stalled middle behavior runs its one tick, and that tick preempts the
                // holder: its restore step and the progress of an aborted op are lost too.
                let stalled = Clock::of(module)
                    .bound(Some(stalled))
                    .add(preempted_cost(module, b, s, stalled));
                let preempter = middle.or_else(|| restarter(module, state, ceil, b, s, hp));
                // A section with no preemption point is never seen held by a waiter: its
                // holder keeps the robot from `Lock` to `Unlock` (that is `first`).
                let pre = preemptible(module, b, s);
                if let (true, Some(m)) = (pre, middle) {
                    // A middle behavior can starve the holder while H waits: an inversion
                    // (E0301, rule H-inversion), whatever else the bound picks.
                    inversions.push(Inversion {
                        holder: l,
                        section: si,
                        preempter: m,
                        resource: d,
                    });
                }
                if pre {
                    let t = match preempter {
                        Some(m) => Cand {
                            behavior: l,
                            what: What::Preempted(si, m),
                            duration: Bound::Unbounded,
                            span: s.span,
                        },
                        _ => Cand {
                            behavior: l,
                            what: What::Section(si),
                            duration: section_block(cont, s)
                                .add(resume_cost(module, b, s))
                                .add(stalled)
                                .add(stall_cost(module, state, ceil, b, s, hp)),
                            span: s.span,
                        },
                    };
                    items.push(Item {
                        term: t,
                        resource: Some(d),
                    });
                }
            }
        }
        firsts.push(first);
        chains.push(items);
    }
    // Per-behavior bound: durations first, terms only for the winning choice of L0.
    let chain_of = |i: usize| -> Option<&Cand> {
        chains[i]
            .iter()
            .map(|it| &it.term)
            .max_by(|a, b| a.duration.cmp(&b.duration))
    };
    let chain_d: Vec<Bound> = (0..lower.len())
        .map(|i| chain_of(i).map_or(Bound::ZERO, |t| t.duration))
        .collect();
    let own_of = |i0: usize| -> Option<&Cand> {
        match (firsts[i0].as_ref(), chain_of(i0)) {
            (Some(f), Some(c)) if c.duration > f.duration => Some(c),
            (Some(f), _) => Some(f),
            (None, c) => c,
        }
    };
    let mut best: (Bound, Option<usize>) =
        (chain_d.iter().copied().fold(Bound::ZERO, Bound::add), None);
    for i0 in 0..lower.len() {
        let Some(own) = own_of(i0) else { continue };
        let total = chain_d
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != i0)
            .fold(own.duration, |acc, (_, d)| acc.add(*d));
        if total > best.0 {
            best = (total, Some(i0));
        }
    }
    let mut beh_terms: Vec<Cand> = best.1.and_then(own_of).copied().into_iter().collect();
    beh_terms.extend(
        (0..lower.len())
            .filter(|&i| Some(i) != best.1)
            .filter_map(|i| chain_of(i).copied()),
    );
    let best_beh = (best.0, beh_terms);
    // Per-resource bound.
    let mut res_terms: Vec<Cand> = firsts
        .iter()
        .flatten()
        .max_by(|a, b| a.duration.cmp(&b.duration))
        .copied()
        .into_iter()
        .collect();
    for &d in &reached {
        if let Some(t) = chains
            .iter()
            .flatten()
            .filter(|it| it.resource == Some(d))
            .map(|it| &it.term)
            .max_by(|a, b| a.duration.cmp(&b.duration))
        {
            res_terms.push(*t);
        }
    }
    let res_total = res_terms
        .iter()
        .map(|t| t.duration)
        .fold(Bound::ZERO, Bound::add);
    let (total, mut terms) = if res_total < best_beh.0 {
        (res_total, res_terms)
    } else {
        best_beh
    };
    terms.retain(|t| t.duration != Bound::ZERO);
    (
        total,
        terms.iter().map(|c| materialize(state, c)).collect(),
        inversions,
    )
}
