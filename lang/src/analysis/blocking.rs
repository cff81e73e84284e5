//! Effective priorities and the worst-case blocking bound B(H) of every behavior of a state
//! (rules H-eff, H-run, H-block in `docs/spec.md`). Ceilings are lowering's
//! (`StateIr::ceilings`, rule H-ceiling); every duration comes from the timing model
//! (`ir::timing`, rule H-time), so each bound is a whole number of ticks.
//!
//! Knows the IR only. The bound is the one the runtime's soundness tests compare with the
//! blocked time they observe, so every term here must be an upper bound on what the scheduler
//! of rule D-6 (winner) can do; tightness comes from counting each lower-priority behavior once.

use super::{BehaviorFacts, BlockingTerm, BlockingWhat, Inversion, StateFacts};
use crate::ir::timing::Clock;
use crate::ir::{BehaviorIr, Bound, CriticalSection, DeviceId, Instr, Module, Pc, StateIr};
use crate::syntax::ast::Protocol;
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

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
    // Per `inherit` device, the two highest waiter priorities from distinct behaviors, so each
    // sweep costs O(sections + locks) rather than O(n²): a locker takes the highest waiter
    // that is not itself. The least fixpoint is the same whatever the sweep order.
    loop {
        let mut top: HashMap<DeviceId, [Option<(u32, usize)>; 2]> = HashMap::new();
        for (j, b) in bs.iter().enumerate() {
            for s in &b.sections {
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
                        .fold(b.priority, u32::max)
                };
                for &d in &s.resources {
                    if protocol(module, d) != Protocol::Inherit {
                        continue;
                    }
                    let t = top.entry(d).or_insert([None, None]);
                    match t[0] {
                        Some((w, k)) if k == j => t[0] = Some((w.max(waiter), j)),
                        Some((w, _)) if waiter > w => {
                            t[1] = t[0];
                            t[0] = Some((waiter, j));
                        }
                        Some(_) => {
                            if t[1].is_none_or(|(w, _)| waiter > w) {
                                t[1] = Some((waiter, j));
                            }
                        }
                        None => t[0] = Some((waiter, j)),
                    }
                }
            }
        }
        let mut changed = false;
        for (i, locks) in inherit_locks.iter().enumerate() {
            for d in locks {
                let Some(t) = top.get(d) else { continue };
                let w = match t {
                    [Some((_, k)), second] if *k == i => second.map(|(w, _)| w),
                    [first, _] => first.map(|(w, _)| w),
                };
                if let Some(w) = w.filter(|&w| w > eff[i]) {
                    eff[i] = w;
                    changed = true;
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
/// non-preemptible run of H-run, but a `Lock` of a section that keeps H out (`keeps_out[i]`
/// is `Some(extra)` for section i: a resource H's waits reach, or a ceiling at or above H)
/// chains: the holder releases and retakes in the same turn, so H waits through the next
/// section's wcet, what its holder loses there to being preempted (`extra`, rule H-resume:
/// H can preempt it at its first preemption point and then block on it) and what follows it.
fn hold_runs(module: &Module, b: &BehaviorIr, keeps_out: &[Option<Bound>]) -> Vec<Bound> {
    let clock = Clock::of(module);
    let n = b.code.len();
    let mut hold = vec![Bound::ZERO; n + 1];
    for pc in (0..n).rev() {
        let ins = &b.code[pc];
        let chained = match ins {
            Instr::Lock { .. } => b
                .sections
                .iter()
                .zip(keeps_out)
                .find(|(s, _)| s.start == pc && s.end > pc)
                .and_then(|(s, k)| k.map(|extra| (s, extra))),
            _ => None,
        };
        let t = clock.instr(ins);
        hold[pc] = if let Some((s, extra)) = chained {
            let after = hold.get(s.end + 1).copied().unwrap_or(Bound::ZERO);
            s.wcet
                .add(extra)
                .add(after)
                .max(flow_max(&hold, ins, pc, n))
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

/// Sections of `b` nested inside `outer` (strictly).
fn nested<'a>(
    b: &'a BehaviorIr,
    outer: &'a CriticalSection,
) -> impl Iterator<Item = &'a CriticalSection> + 'a {
    b.sections
        .iter()
        .filter(move |s| s.start > outer.start && s.end < outer.end)
}

/// A bound, its terms and the inversions found on the way (rule H-block).
type Blocking = (Bound, Vec<BlockingTerm>, Vec<Inversion>);

/// All facts of state `sid`.
///
/// B(H) reads H only through its priority and the resources its waits reach (rule H-reach),
/// so behaviors that agree on both share one computation; everything B(H) asks of the other
/// behaviors is answered from [`Prep`]'s tables (issue 18: near-linear in behaviors).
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
    let prep = Prep::new(module, state, &ceil);
    let mut memo: HashMap<(u32, bool, Vec<DeviceId>), Rc<Blocking>> = HashMap::new();
    let mut bound = |h: usize, before_start: bool| {
        let reached = prep.reach(h, before_start);
        let key = (state.behaviors[h].priority, before_start, reached);
        if let Some(b) = memo.get(&key) {
            return Rc::clone(b);
        }
        let b = Rc::new(prep.blocking_of(h, &key.2));
        memo.insert(key, Rc::clone(&b));
        b
    };
    let behaviors = state
        .behaviors
        .iter()
        .enumerate()
        .map(|(h, b)| {
            let full = bound(h, false);
            let start = bound(h, true);
            let (blocking, start_blocking) = (full.0, start.0);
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
                blocking_chain: full.1.clone(),
                start_blocking,
                start_chain: start.1.clone(),
                inversions: full.2.clone(),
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

/// Behaviors split by a test (stalled on a section, held-at-once on a device), each side
/// sorted by (priority, index): "how many above f", "the highest below p" are binary searches.
struct Split {
    /// Priorities of the behaviors that pass, ascending.
    yes: Vec<u32>,
    /// (priority, index) of those that fail, ascending.
    no: Vec<(u32, usize)>,
}

impl Split {
    fn new(n: usize, prio: impl Fn(usize) -> u32, test: impl Fn(usize) -> bool) -> Split {
        let (mut yes, mut no) = (Vec::new(), Vec::new());
        for i in 0..n {
            if test(i) {
                yes.push(prio(i));
            } else {
                no.push((prio(i), i));
            }
        }
        yes.sort_unstable();
        no.sort_unstable();
        Split { yes, no }
    }
    /// Passing behaviors with priority strictly between `lo` and `hi`.
    fn yes_between(&self, lo: u32, hi: u32) -> u64 {
        let a = self.yes.partition_point(|&p| p <= lo);
        let b = self.yes.partition_point(|&p| p < hi);
        b.saturating_sub(a) as u64
    }
    /// The failing behavior of highest priority (the last index among equals) below `hi`.
    fn no_below(&self, hi: u32) -> Option<(u32, usize)> {
        let k = self.no.partition_point(|&(p, _)| p < hi);
        k.checked_sub(1).and_then(|k| self.no.get(k)).copied()
    }
}

/// What B(H) needs of one critical section, whatever H is.
struct Sec {
    /// [`held_floor`].
    floor: u32,
    /// The highest ceiling among the section's own `ceiling` resources.
    max_ceil: Option<u32>,
    preemptible: bool,
    /// [`resume_cost`].
    resume: Bound,
    /// Whether a preempting behavior can restart an op or repeat a restore step inside
    /// (the precondition of [`Prep::restarter`]).
    may_restart: bool,
    /// Ticks one preemption of the holder inside costs it (rule H-restart).
    per_preempt: u64,
}

/// One behavior's [`hold_runs`] for one mask of the sections that keep H out (with what a
/// chained one adds).
type HoldRuns = (Vec<Option<Bound>>, Rc<Vec<Bound>>);

/// Per-state tables for B(H) of every behavior (rules H-reach, H-middle, H-restart, H-hold).
struct Prep<'a> {
    module: &'a Module,
    state: &'a StateIr,
    ceil: &'a [Option<u32>],
    secs: Vec<Vec<Sec>>,
    /// (pc, op) of each atomic-run call, per behavior.
    atomics: Vec<Vec<(Pc, usize)>>,
    /// [`blocks_at_once_on`], by (behavior, device).
    at_once: RefCell<HashMap<(usize, DeviceId), bool>>,
    /// Behaviors split by [`blocks_at_once_on`] a device.
    by_dev: RefCell<HashMap<DeviceId, Rc<Split>>>,
    /// Behaviors split by whether they are stalled (H-middle) on some resource of a list.
    by_set: RefCell<HashMap<Vec<DeviceId>, Rc<Split>>>,
    /// [`hold_runs`] per behavior, by which of its sections keep H out (a behavior sees few
    /// such masks, so a short list beats hashing).
    holds: RefCell<Vec<Vec<HoldRuns>>>,
    /// Per behavior and section: the behaviors split by whether they are stalled on it.
    sec_split: Vec<Vec<std::cell::OnceCell<Rc<Split>>>>,
    /// Per `inherit` device: the highest priority of a behavior locking it.
    inherit_top: HashMap<DeviceId, u32>,
    /// Per device: for each section that takes it, its resources and the outer ones (what its
    /// behavior holds once the `Lock` succeeds), with the behavior (each list once per
    /// behavior).
    lock_sets: HashMap<DeviceId, Vec<(usize, Vec<DeviceId>)>>,
    /// Rule H-reach through a waited section: resource t reaches d when a behavior of
    /// priority below H nests a lock of d in a section on t; (d, least such priority).
    waited: HashMap<DeviceId, Vec<(DeviceId, u32)>>,
    /// Rule H-reach through a ceiling section: per non-`ceiling` d nested in a section with a
    /// `ceiling` resource, (that ceiling, the holder's priority) sorted by ceiling descending,
    /// with the priority replaced by its running minimum.
    ceiling_seeds: Vec<(DeviceId, Vec<(u32, u32)>)>,
}

impl<'a> Prep<'a> {
    fn new(module: &'a Module, state: &'a StateIr, ceil: &'a [Option<u32>]) -> Prep<'a> {
        let clock = Clock::of(module);
        let bs = &state.behaviors;
        let max_ceil_of = |ds: &[DeviceId]| {
            ds.iter()
                .filter(|&&d| protocol(module, d) == Protocol::Ceiling)
                .filter_map(|&d| ceil.get(d).copied().flatten())
                .max()
        };
        let secs = bs
            .iter()
            .map(|b| {
                b.sections
                    .iter()
                    .map(|s| {
                        let inside = b.code.get(s.start + 1..s.end);
                        let restartable =
                            inside.is_some_and(|c| c.iter().any(|i| clock.instr(i).restarts));
                        let pre = preemptible(module, b, s);
                        let restores = pre
                            && b.preserves.iter().any(|&d| {
                                module
                                    .platform
                                    .devices
                                    .get(d)
                                    .is_some_and(|dev| dev.restore_ms > 0)
                            });
                        let op = inside
                            .into_iter()
                            .flatten()
                            .map(|i| clock.instr(i))
                            .filter(|t| t.restarts)
                            .filter_map(|t| t.ticks)
                            .max()
                            .unwrap_or(0);
                        Sec {
                            floor: held_floor(module, ceil, b, s),
                            max_ceil: max_ceil_of(&s.resources),
                            preemptible: pre,
                            resume: resume_cost(module, b, s),
                            may_restart: restartable || restores,
                            per_preempt: clock.resume_ticks(b).saturating_add(op),
                        }
                    })
                    .collect()
            })
            .collect();
        let atomics = bs
            .iter()
            .map(|b| {
                b.code
                    .iter()
                    .enumerate()
                    .filter_map(|(pc, ins)| match ins {
                        Instr::Call { op, .. } if clock.is_atomic_run(ins) => Some((pc, *op)),
                        _ => None,
                    })
                    .collect()
            })
            .collect();
        let mut inherit_top: HashMap<DeviceId, u32> = HashMap::new();
        let mut lock_sets: HashMap<DeviceId, Vec<(usize, Vec<DeviceId>)>> = HashMap::new();
        for (i, b) in bs.iter().enumerate() {
            for sec in &b.sections {
                // What the locker holds once it has the `Lock`: its resources and the outer.
                let mut resources: Vec<DeviceId> =
                    sec.resources.iter().chain(&sec.outer).copied().collect();
                resources.sort_unstable();
                resources.dedup();
                let resources = &resources;
                for &d in &sec.resources {
                    let v = lock_sets.entry(d).or_default();
                    // This behavior's lists are the last ones pushed.
                    let seen = v
                        .iter()
                        .rev()
                        .take_while(|(w, _)| *w == i)
                        .any(|(_, set)| set == resources);
                    if !seen {
                        v.push((i, resources.clone()));
                    }
                }
            }
        }
        for b in bs {
            for &d in &b.devices_locked {
                if protocol(module, d) == Protocol::Inherit {
                    let t = inherit_top.entry(d).or_insert(b.priority);
                    *t = (*t).max(b.priority);
                }
            }
        }
        let mut waited_min: HashMap<(DeviceId, DeviceId), u32> = HashMap::new();
        let mut seeds: HashMap<DeviceId, Vec<(u32, u32)>> = HashMap::new();
        for b in bs {
            for s in &b.sections {
                let mc = max_ceil_of(&s.resources);
                for inner in nested(b, s) {
                    for &d in &inner.resources {
                        for &t in &s.resources {
                            let m = waited_min.entry((t, d)).or_insert(b.priority);
                            *m = (*m).min(b.priority);
                        }
                        if let (Some(c), false) = (mc, protocol(module, d) == Protocol::Ceiling) {
                            seeds.entry(d).or_default().push((c, b.priority));
                        }
                    }
                }
            }
        }
        let mut waited: HashMap<DeviceId, Vec<(DeviceId, u32)>> = HashMap::new();
        for ((t, d), m) in waited_min {
            waited.entry(t).or_default().push((d, m));
        }
        let mut ceiling_seeds: Vec<(DeviceId, Vec<(u32, u32)>)> = seeds
            .into_iter()
            .map(|(d, mut v)| {
                v.sort_unstable_by_key(|e| std::cmp::Reverse(e.0));
                let mut least = u32::MAX;
                for e in &mut v {
                    least = least.min(e.1);
                    e.1 = least;
                }
                (d, v)
            })
            .collect();
        ceiling_seeds.sort_unstable_by_key(|e| e.0);
        Prep {
            module,
            state,
            ceil,
            secs,
            atomics,
            at_once: RefCell::new(HashMap::new()),
            by_dev: RefCell::new(HashMap::new()),
            by_set: RefCell::new(HashMap::new()),
            holds: RefCell::new(vec![Vec::new(); bs.len()]),
            sec_split: bs
                .iter()
                .map(|b| {
                    b.sections
                        .iter()
                        .map(|_| std::cell::OnceCell::new())
                        .collect()
                })
                .collect(),
            inherit_top,
            lock_sets,
            waited,
            ceiling_seeds,
        }
    }

    fn at_once(&self, m: usize, d: DeviceId) -> bool {
        if let Some(&v) = self.at_once.borrow().get(&(m, d)) {
            return v;
        }
        let v = self
            .state
            .behaviors
            .get(m)
            .is_some_and(|b| blocks_at_once_on(self.module, b, d));
        self.at_once.borrow_mut().insert((m, d), v);
        v
    }

    fn split_dev(&self, d: DeviceId) -> Rc<Split> {
        if let Some(s) = self.by_dev.borrow().get(&d) {
            return Rc::clone(s);
        }
        let bs = &self.state.behaviors;
        let s = Rc::new(Split::new(
            bs.len(),
            |i| bs[i].priority,
            |i| self.at_once(i, d),
        ));
        self.by_dev.borrow_mut().insert(d, Rc::clone(&s));
        s
    }

    fn split_set(&self, set: &[DeviceId]) -> Rc<Split> {
        if let Some(s) = self.by_set.borrow().get(set) {
            return Rc::clone(s);
        }
        let bs = &self.state.behaviors;
        let s = Rc::new(Split::new(
            bs.len(),
            |i| bs[i].priority,
            |i| set.iter().any(|&d| self.at_once(i, d)),
        ));
        self.by_set.borrow_mut().insert(set.to_vec(), Rc::clone(&s));
        s
    }

    fn hold(&self, l: usize, keeps_out: Vec<Option<Bound>>) -> Rc<Vec<Bound>> {
        let b = &self.state.behaviors[l];
        if let Some((_, h)) = self
            .holds
            .borrow()
            .get(l)
            .and_then(|v| v.iter().find(|(m, _)| *m == keeps_out))
        {
            return Rc::clone(h);
        }
        let h = Rc::new(hold_runs(self.module, b, &keeps_out));
        if let Some(v) = self.holds.borrow_mut().get_mut(l) {
            v.push((keeps_out, Rc::clone(&h)));
        }
        h
    }

    /// The behaviors split by whether they are stalled on section `si` of `l`.
    fn split_sec(&self, l: usize, si: usize) -> Option<Rc<Split>> {
        let cell = self.sec_split.get(l)?.get(si)?;
        let s = self.state.behaviors.get(l)?.sections.get(si)?;
        Some(Rc::clone(cell.get_or_init(|| self.split_set(&s.resources))))
    }

    /// A behavior that can preempt `b` inside section `s` while H waits on it and so abort a
    /// non-atomic timed op of the section, which restarts (D-7, D-15): one above both H and the
    /// least priority the holder runs at there (rule H-restart); or one that preempts it there
    /// when it preserves a device with a restore step, which each resume repeats (H-restore).
    /// How often it does so is bounded only by its triggers, so such a section is unbounded.
    fn restarter(&self, l: usize, si: usize, hp: u32) -> Option<usize> {
        let sec = self.secs.get(l)?.get(si)?;
        if !sec.may_restart {
            return None;
        }
        let f = sec.floor.max(hp);
        // The highest-priority behavior not stalled on the section, the last among equals.
        self.split_sec(l, si)?
            .no
            .last()
            .filter(|&&(p, _)| p > f)
            .map(|&(_, i)| i)
    }

    /// What the behaviors above H and the holder's floor that are stalled on `s` add to it
    /// (rule H-restart): each can preempt the holder once while H waits, and the holder then
    /// repeats its restore step and starts an aborted op over (at most the op's ticks of lost
    /// progress, its start turn included); a turn lost to X alone is not the holder's.
    /// A behavior is stalled (H-middle) on a resource of the section when, preempting the holder
    /// there, it blocks on that resource in the same turn and stays blocked until the holder
    /// releases it, so it costs the holder one resume and not an unbounded number (H-restart).
    fn stall_cost(&self, l: usize, si: usize, hp: u32) -> Bound {
        let (Some(sec), Some(split)) = (
            self.secs.get(l).and_then(|v| v.get(si)),
            self.split_sec(l, si),
        ) else {
            return Bound::ZERO;
        };
        let f = sec.floor.max(hp);
        let n = (split.yes.len() - split.yes.partition_point(|&p| p <= f)) as u64;
        self.preempted_cost(sec, n)
    }

    /// For H of priority `hp` waiting on `d` held in section `si` of `l`: the middle behavior
    /// that can starve the holder (rule H-block, case none: a holder under `none`, or a
    /// ceiling below H, runs only if nothing between it and H is ready), and what the middle
    /// behaviors that cannot add. Those hold `d` wherever they take time (rule H-middle):
    /// each runs the one tick in which it blocks on `d`, and that tick preempts the holder,
    /// whose restore step and the progress of an aborted op are lost.
    fn middle_of(&self, l: usize, si: usize, d: DeviceId, hp: u32) -> (Option<usize>, Bound) {
        let Some(sec) = self.secs.get(l).and_then(|v| v.get(si)) else {
            return (None, Bound::ZERO);
        };
        if protocol(self.module, d) == Protocol::Inherit {
            return (None, Bound::ZERO);
        }
        let split = self.split_dev(d);
        let middle = split
            .no_below(hp)
            .filter(|&(p, _)| p > sec.floor)
            .map(|(_, i)| i);
        let n = split.yes_between(sec.floor, hp);
        let stalled = Clock::of(self.module)
            .bound(Some(n))
            .add(self.preempted_cost(sec, n));
        (middle, stalled)
    }

    /// The resumes a waited-on section `si` of `l` can cost its holder (rule H-resume): one
    /// when H (or a behavior it waits behind) first pauses the holder inside, and one more for
    /// each release inside of a section that keeps H out: the waiter is unblocked by it, runs,
    /// preempts the holder and blocks again on what the holder still holds (or has retaken).
    /// A nested section inside a loop of `si` is counted once per tick of `wcet(si)` (each
    /// iteration ends at its back-edge's tick, D-17).
    fn resumes(&self, l: usize, si: usize, keeps_out: &dyn Fn(&CriticalSection) -> bool) -> Bound {
        let (Some(b), Some(sec)) = (
            self.state.behaviors.get(l),
            self.secs.get(l).and_then(|v| v.get(si)),
        ) else {
            return Bound::ZERO;
        };
        if sec.resume == Bound::ZERO {
            return Bound::ZERO;
        }
        let Some(s) = b.sections.get(si) else {
            return Bound::ZERO;
        };
        let clock = Clock::of(self.module);
        let iterations = match s.wcet {
            Bound::Ms(ms) => clock.ticks_of_ms(ms),
            Bound::Unbounded => return Bound::Unbounded,
        };
        // The release unblocks a waiter only if another behavior has a `Lock` of one of the
        // released resources and of none that the holder still holds (D-4, D-13), and holds
        // none of those either when it reaches that `Lock` (it could not hold them then).
        let unblocks = |x: &&CriticalSection| {
            // The waiter runs at a tick boundary: the holder must reach a preemption point
            // before it releases the rest (else it releases everything in one turn).
            if !s.yields.iter().any(|&y| y > x.end) {
                return false;
            }
            // `held` at an `Unlock` is what stays held after it.
            let still = b.held.get(x.end).map_or(&[][..], |h| h.as_slice());
            x.resources.iter().any(|d| {
                self.lock_sets.get(d).is_some_and(|v| {
                    v.iter()
                        .any(|(w, set)| *w != l && !set.iter().any(|r| still.contains(r)))
                })
            })
        };
        let mut again: u64 = 0;
        for inner in nested(b, s).filter(|x| keeps_out(x)).filter(unblocks) {
            let in_loop = (inner.end + 1..s.end).any(|pc| {
                matches!(b.code.get(pc), Some(Instr::Yield { target })
                    if *target > s.start && *target <= inner.start)
            });
            again = again.saturating_add(if in_loop { iterations } else { 1 });
        }
        sec.resume.times(again.saturating_add(1))
    }

    /// What a section `si` of `l` that keeps H out adds beyond its wcet when the holder's run
    /// chains into it (rule H-hold): H, or a behavior stalled on it, can preempt the holder at
    /// its first preemption point inside and then wait, as for a section H waits on from the
    /// start (H-resume, H-middle, H-restart). Zero when the section has no preemption point.
    fn chain_extra(
        &self,
        l: usize,
        si: usize,
        hp: u32,
        reached: &[DeviceId],
        keeps_out: &dyn Fn(&CriticalSection) -> bool,
    ) -> Bound {
        let (Some(b), Some(sec)) = (
            self.state.behaviors.get(l),
            self.secs.get(l).and_then(|v| v.get(si)),
        ) else {
            return Bound::ZERO;
        };
        let Some(s) = b.sections.get(si) else {
            return Bound::ZERO;
        };
        if !sec.preemptible {
            return Bound::ZERO;
        }
        let stalled = s
            .resources
            .iter()
            .filter(|&d| reached.binary_search(d).is_ok())
            .map(|&d| self.middle_of(l, si, d, hp).1)
            .fold(Bound::ZERO, Bound::max);
        self.resumes(l, si, keeps_out)
            .add(stalled)
            .add(self.stall_cost(l, si, hp))
    }

    /// What `n` preemptions of the holder `b` inside `s` while H waits cost it (rules H-restart,
    /// H-middle): each repeats its restore step (D-9) and starts an aborted op over, losing at
    /// most the op's ticks of progress, its start turn included (D-7, D-15). Zero when `s` has no
    /// preemption point (it is never seen held).
    fn preempted_cost(&self, sec: &Sec, n: u64) -> Bound {
        if n == 0 || !sec.preemptible {
            return Bound::ZERO;
        }
        Clock::of(self.module).bound(Some(n.saturating_mul(sec.per_preempt)))
    }

    /// The resources H's waits can reach (rule H-reach), sorted: `inherit` resources locked by
    /// any behavior of priority >= H (strictly above before H starts), `none` resources H
    /// itself locks, closed under nesting in lower-priority behaviors.
    fn reach(&self, h: usize, before_start: bool) -> Vec<DeviceId> {
        let module = self.module;
        let hp = self.state.behaviors[h].priority;
        let mut r: Vec<DeviceId> = self
            .inherit_top
            .iter()
            .filter(|&(_, &top)| if before_start { top > hp } else { top >= hp })
            .map(|(&d, _)| d)
            .collect();
        if !before_start {
            r.extend(
                self.state.behaviors[h]
                    .devices_locked
                    .iter()
                    .copied()
                    .filter(|&d| protocol(module, d) == Protocol::None),
            );
        }
        // A lower section holding a ceiling at or above H keeps H out, and a non-`ceiling`
        // lock nested in it can block its holder (issue 11's classes 1 and 2).
        for (d, v) in &self.ceiling_seeds {
            let k = v.partition_point(|&(c, _)| c >= hp);
            if k.checked_sub(1)
                .and_then(|k| v.get(k))
                .is_some_and(|&(_, least)| least < hp)
            {
                r.push(*d);
            }
        }
        r.sort_unstable();
        r.dedup();
        let mut todo = r.clone();
        while let Some(t) = todo.pop() {
            for &(d, least) in self.waited.get(&t).map_or(&[][..], |v| v.as_slice()) {
                if least < hp && r.binary_search(&d).is_err() {
                    if let Err(at) = r.binary_search(&d) {
                        r.insert(at, d);
                    }
                    todo.push(d);
                }
            }
        }
        r
    }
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
impl Prep<'_> {
    /// B(H) for H = behavior `h`, whose waits reach `reached` (sorted).
    fn blocking_of(&self, h: usize, reached: &[DeviceId]) -> Blocking {
        let (module, state, ceil) = (self.module, self.state, self.ceil);
        let hp = state.behaviors[h].priority;
        let ceiling_at_or_above = |d: DeviceId| {
            protocol(module, d) == Protocol::Ceiling
                && ceil.get(d).copied().flatten().is_some_and(|c| c >= hp)
        };
        let keeps_out = |s: &CriticalSection| {
            s.resources
                .iter()
                .any(|&d| reached.binary_search(&d).is_ok() || ceiling_at_or_above(d))
        };
        // Per reached resource: the inversion with the least (holder floor, holder, section),
        // the one the E0301 of (H, resource) names; and the longest term charged to it (the
        // last among equals).
        let mut inv_of: Vec<Option<(u32, Inversion)>> = vec![None; reached.len()];
        let mut res_best: Vec<Option<Cand>> = vec![None; reached.len()];
        let mut best_first: Option<Cand> = None;
        let mut firsts: Vec<Option<Cand>> = Vec::new();
        let mut chains: Vec<Option<Cand>> = Vec::new();
        for (l, b) in state.behaviors.iter().enumerate() {
            if b.priority >= hp {
                continue;
            }
            let extras = b
                .sections
                .iter()
                .enumerate()
                .map(|(si, s)| {
                    keeps_out(s).then(|| self.chain_extra(l, si, hp, reached, &keeps_out))
                })
                .collect();
            let hold = self.hold(l, extras);
            let cont = hold.as_slice();
            let mut first: Option<Cand> = None;
            let mut consider = |t: Cand| {
                if first.as_ref().is_none_or(|f| t.duration > f.duration) {
                    first = Some(t);
                }
            };
            for &(pc, op) in self.atomics.get(l).map_or(&[][..], |v| v.as_slice()) {
                consider(Cand {
                    behavior: l,
                    what: What::Atomic { op, pc },
                    duration: cont.get(pc).copied().unwrap_or(Bound::ZERO),
                    span: b.spans.get(pc).copied().unwrap_or(b.span),
                });
            }
            let mut chain: Option<Cand> = None;
            for (si, s) in b.sections.iter().enumerate() {
                let Some(sec) = self.secs.get(l).and_then(|v| v.get(si)) else {
                    continue;
                };
                if sec.max_ceil.is_some_and(|c| c >= hp) {
                    consider(match self.restarter(l, si, hp) {
                        Some(m) => Cand {
                            behavior: l,
                            what: What::Preempted(si, m),
                            duration: Bound::Unbounded,
                            span: s.span,
                        },
                        None => Cand {
                            behavior: l,
                            what: What::Section(si),
                            duration: section_block(cont, s).add(self.stall_cost(l, si, hp)),
                            span: s.span,
                        },
                    });
                }
                for &d in &s.resources {
                    let Ok(ri) = reached.binary_search(&d) else {
                        continue;
                    };
                    // A holder under `none` (or a ceiling below H) runs only if nothing
                    // between it and H is ready: anything in between can starve it (rule
                    // H-block, case none). Middle behaviors that hold `d` wherever they take
                    // time cannot: each runs at most the one tick in which it blocks on `d`
                    // (rule H-middle).
                    let (middle, stalled) = self.middle_of(l, si, d, hp);
                    let preempter = middle.or_else(|| self.restarter(l, si, hp));
                    // A section with no preemption point is never seen held by a waiter: its
                    // holder keeps the robot from `Lock` to `Unlock` (that is `first`).
                    if !sec.preemptible {
                        continue;
                    }
                    if let Some(m) = middle {
                        // A middle behavior can starve the holder while H waits: an inversion
                        // (E0301, rule H-inversion), whatever else the bound picks.
                        let inv = Inversion {
                            holder: l,
                            section: si,
                            preempter: m,
                            resource: d,
                        };
                        let slot = &mut inv_of[ri];
                        let key = |(f, i): &(u32, Inversion)| (*f, i.holder, i.section);
                        if slot
                            .as_ref()
                            .is_none_or(|o| key(&(sec.floor, inv)) < key(o))
                        {
                            *slot = Some((sec.floor, inv));
                        }
                    }
                    let t = match preempter {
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
                                .add(self.resumes(l, si, &keeps_out))
                                .add(stalled)
                                .add(self.stall_cost(l, si, hp)),
                            span: s.span,
                        },
                    };
                    if chain.as_ref().is_none_or(|c| t.duration >= c.duration) {
                        chain = Some(t);
                    }
                    if res_best[ri]
                        .as_ref()
                        .is_none_or(|c| t.duration >= c.duration)
                    {
                        res_best[ri] = Some(t);
                    }
                }
            }
            if let Some(f) = first {
                if best_first.as_ref().is_none_or(|b| f.duration >= b.duration) {
                    best_first = Some(f);
                }
            }
            firsts.push(first);
            chains.push(chain);
        }
        // Per-behavior bound: max over L0 of own(L0) + the chains of the others, from one sum
        // (finite part and count of unbounded terms) instead of a sum per L0.
        let own_of = |i0: usize| -> Option<Cand> {
            match (firsts[i0], chains[i0]) {
                (Some(f), Some(c)) if c.duration > f.duration => Some(c),
                (Some(f), _) => Some(f),
                (None, c) => c,
            }
        };
        let parts = |b: Bound| match b {
            Bound::Ms(v) => (0u64, u128::from(v)),
            Bound::Unbounded => (1, 0),
        };
        let (unb, fin) = chains
            .iter()
            .map(|c| parts(c.map_or(Bound::ZERO, |t| t.duration)))
            .fold((0u64, 0u128), |(a, b), (c, d)| (a + c, b + d));
        let total_of = |unb: u64, fin: u128| {
            if unb > 0 {
                Bound::Unbounded
            } else {
                Bound::Ms(u64::try_from(fin).unwrap_or(u64::MAX))
            }
        };
        let mut best: (Bound, Option<usize>) = (total_of(unb, fin), None);
        for (i0, chain) in chains.iter().enumerate() {
            let Some(own) = own_of(i0) else { continue };
            let (cu, cf) = parts(chain.map_or(Bound::ZERO, |t| t.duration));
            let (ou, of) = parts(own.duration);
            let total = total_of(unb - cu + ou, fin - cf + of);
            if total > best.0 {
                best = (total, Some(i0));
            }
        }
        // Per-resource bound.
        let res_terms: Vec<Cand> = best_first
            .into_iter()
            .chain(res_best.iter().flatten().copied())
            .collect();
        let res_total = res_terms
            .iter()
            .map(|t| t.duration)
            .fold(Bound::ZERO, Bound::add);
        let (total, mut terms) = if res_total < best.0 {
            (res_total, res_terms)
        } else {
            let mut beh: Vec<Cand> = best.1.and_then(own_of).into_iter().collect();
            beh.extend(
                (0..chains.len())
                    .filter(|&i| Some(i) != best.1)
                    .filter_map(|i| chains[i]),
            );
            (best.0, beh)
        };
        terms.retain(|t| t.duration != Bound::ZERO);
        (
            total,
            terms.iter().map(|c| materialize(state, c)).collect(),
            inv_of.into_iter().flatten().map(|(_, i)| i).collect(),
        )
    }
}
