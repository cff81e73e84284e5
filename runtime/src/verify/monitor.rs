//! The hazard monitors (rules V-5..V-8 of `docs/spec.md`): a [`TraceSink`] that watches the
//! real interpreter's events tick by tick and keeps, per behavior and device, what the
//! re-entrancy and race rules need to remember. Its state is part of the search state.
//!
//! Owns the dynamic definitions of re-entrancy, race, deadlock and deadline miss; knows the
//! interpreter only through its events and [`crate::interp::Interp::activation`].

use crate::interp::Interp;
use crate::trace::{Event, TraceSink};
use mindart_lang::ir::{DeviceId, Module};
use mindart_lang::syntax::ast::Protocol;

/// Per behavior of the interpreter's current state, its D-20 waiting time so far.
pub fn waiting(interp: &Interp, out: &mut Vec<u64>) {
    let state = interp.state();
    out.clear();
    out.extend(
        interp
            .stats()
            .iter()
            .filter(|x| x.state == state)
            .map(|x| x.waiting_ms),
    );
}

/// The tick's winner (index in `state`): wanting after the tick without having waited in
/// it (D-20), or the one that finished in it.
pub fn winner(
    interp: &Interp,
    state: usize,
    waiting_before: &[u64],
    finished: Option<usize>,
) -> Option<usize> {
    if interp.state() != state {
        return finished;
    }
    interp
        .stats()
        .iter()
        .filter(|x| x.state == state)
        .find_map(|x| {
            let a = interp.activation(x.behavior)?;
            let same = waiting_before.get(x.behavior) == Some(&x.waiting_ms);
            ((a.ready || a.started) && same).then_some(x.behavior)
        })
        .or(finished)
}

/// V-5a after a tick whose winner was `w`: every behavior blocked on a `none` resource whose
/// holder has a lower base priority than `w`, which has a lower one than the waiter and does
/// not lock that resource.
pub fn inversions(m: &Module, interp: &Interp, state: usize, w: usize, out: &mut Vec<Kind>) {
    if interp.state() != state {
        return;
    }
    let Some(st) = m.states.get(state) else {
        return;
    };
    let prio = |b: usize| st.behaviors.get(b).map_or(0, |x| x.priority);
    for h in 0..st.behaviors.len() {
        let Some(r) = interp.activation(h).and_then(|a| a.blocked_on) else {
            continue;
        };
        let none = m
            .resources
            .iter()
            .find(|x| x.device == r)
            .is_none_or(|x| x.protocol == Protocol::None);
        let Some((_, l)) = interp.lock_holder(r) else {
            continue;
        };
        // An M that locks R itself only runs until it blocks on R: that is not the
        // inversion H-inversion describes (M needs nothing of L's and runs freely).
        let m_needs_r = st
            .behaviors
            .get(w)
            .is_some_and(|x| x.devices_locked.contains(&r));
        if none && !m_needs_r && prio(l) < prio(w) && prio(w) < prio(h) {
            out.push(Kind::Inversion {
                behavior: h,
                device: r,
                by: w,
            });
        }
    }
}

/// What a violation is, with the behaviors (indices in the state) and device involved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Kind {
    /// V-6: started later than its deadline after becoming ready.
    DeadlineMiss { behavior: usize },
    /// V-7: D-13's deadlock, found when `behavior` blocked.
    Deadlock { behavior: usize },
    /// V-5: `behavior` used stateful `device` again after `by` used it in between.
    Reentrancy {
        behavior: usize,
        device: DeviceId,
        by: usize,
    },
    /// V-5a: `behavior` waited on `device` (protocol `none`) held by a lower behavior while
    /// `by`, between the two, ran.
    Inversion {
        behavior: usize,
        device: DeviceId,
        by: usize,
    },
    /// V-8: `by` used `device` while `behavior`'s use of it was in progress.
    Race {
        behavior: usize,
        device: DeviceId,
        by: usize,
    },
}

impl Kind {
    /// The `check` code of the same hazard.
    pub fn code(&self) -> &'static str {
        match self {
            Kind::Inversion { .. } => "E0301",
            Kind::DeadlineMiss { .. } => "E0302",
            Kind::Reentrancy { .. } => "E0303",
            Kind::Deadlock { .. } => "E0304",
            Kind::Race { .. } => "E0305",
        }
    }
    pub fn behavior(&self) -> usize {
        match *self {
            Kind::DeadlineMiss { behavior }
            | Kind::Deadlock { behavior }
            | Kind::Inversion { behavior, .. }
            | Kind::Reentrancy { behavior, .. }
            | Kind::Race { behavior, .. } => behavior,
        }
    }
}

/// A start seen this tick: `(behavior, ready-to-start ms, activation blocking before it)`.
pub type StartSeen = (usize, u64, u64);

const NONE: u8 = 0;
const USED: u8 = 1;
const CLOBBERED: u8 = 2;

/// Per (behavior, device) memory of the current state. Cleared when a behavior's activation
/// ends and on every state change.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Monitor {
    state: usize,
    n_dev: usize,
    /// `NONE`, `USED` (a use ended this activation) or `CLOBBERED` (and another behavior used
    /// the device since).
    reent: Vec<u8>,
    clobberer: Vec<u8>,
    /// A use (op call) of the device by the behavior started and has not ended.
    pending: Vec<bool>,
}

impl Monitor {
    pub fn new(m: &Module) -> Monitor {
        let mut mon = Monitor {
            state: m.initial,
            n_dev: m.platform.devices.len(),
            reent: Vec::new(),
            clobberer: Vec::new(),
            pending: Vec::new(),
        };
        mon.reset(m, m.initial);
        mon
    }

    fn reset(&mut self, m: &Module, state: usize) {
        self.state = state;
        let n = m.states.get(state).map_or(0, |s| s.behaviors.len()) * self.n_dev;
        self.reent = vec![NONE; n];
        self.clobberer = vec![0; n];
        self.pending = vec![false; n];
    }

    pub fn state_key(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.reent);
        out.extend_from_slice(&self.clobberer);
        out.extend(self.pending.iter().map(|&p| p as u8));
    }

    fn clear_behavior(&mut self, b: usize) {
        let r = b * self.n_dev..(b + 1) * self.n_dev;
        for i in r {
            if let Some(x) = self.reent.get_mut(i) {
                *x = NONE;
            }
            if let Some(x) = self.pending.get_mut(i) {
                *x = false;
            }
        }
    }
}

/// The sink the search ticks the interpreter with: updates the monitor, collects violations
/// and starts, and forwards every event to `inner` (a `VecTrace` when a timeline is wanted).
pub struct MonitorSink<'a, T: TraceSink> {
    pub m: &'a Module,
    pub mon: &'a mut Monitor,
    pub inner: &'a mut T,
    /// Before the tick: per behavior of the state, `(ready_since, activation blocking)`.
    pub before: &'a [(u32, u64)],
    pub now: u32,
    pub found: Vec<Kind>,
    pub starts: Vec<StartSeen>,
    /// The behavior that finished (`End`/`Goto`) this tick.
    pub finished: Option<usize>,
}

impl<T: TraceSink> MonitorSink<'_, T> {
    fn on(&mut self, ev: &Event) {
        let m = self.m;
        let state = self.mon.state;
        let Some(st) = m.states.get(state) else {
            return;
        };
        let nd = self.mon.n_dev;
        match ev {
            Event::Start { b: (_, b) } => {
                let (since, blocking) = self.before.get(*b).copied().unwrap_or((self.now, 0));
                let wait = self.now.saturating_sub(since) as u64;
                self.starts.push((*b, wait, blocking));
                if let Some(d) = st.behaviors.get(*b).and_then(|x| x.deadline_ms) {
                    if wait > d as u64 {
                        self.found.push(Kind::DeadlineMiss { behavior: *b });
                    }
                }
            }
            Event::Deadlock { b: (_, b) } => self.found.push(Kind::Deadlock { behavior: *b }),
            Event::OpStart { b: (_, b), op } => {
                let Some(o) = m.platform.ops.get(*op) else {
                    return;
                };
                for &d in &o.devices {
                    for other in 0..st.behaviors.len() {
                        let i = other * nd + d;
                        if other == *b {
                            continue;
                        }
                        if self.mon.pending.get(i).copied().unwrap_or(false) {
                            self.found.push(Kind::Race {
                                behavior: other,
                                device: d,
                                by: *b,
                            });
                        }
                        let stateful = m.platform.devices.get(d).is_some_and(|x| x.stateful);
                        let preserved = st.behaviors[other].preserves.contains(&d);
                        if stateful && !preserved && self.mon.reent.get(i) == Some(&USED) {
                            self.mon.reent[i] = CLOBBERED;
                            self.mon.clobberer[i] = (*b).min(u8::MAX as usize) as u8;
                        }
                    }
                    let i = *b * nd + d;
                    if self.mon.reent.get(i) == Some(&CLOBBERED) {
                        self.found.push(Kind::Reentrancy {
                            behavior: *b,
                            device: d,
                            by: self.mon.clobberer[i] as usize,
                        });
                        self.mon.reent[i] = USED;
                    }
                    if let Some(p) = self.mon.pending.get_mut(i) {
                        *p = true;
                    }
                }
            }
            Event::OpEnd { b: (_, b), op } => {
                let Some(o) = m.platform.ops.get(*op) else {
                    return;
                };
                for &d in &o.devices {
                    let i = *b * nd + d;
                    if let Some(p) = self.mon.pending.get_mut(i) {
                        *p = false;
                    }
                    if let Some(r) = self.mon.reent.get_mut(i) {
                        if *r == NONE {
                            *r = USED;
                        }
                    }
                }
            }
            Event::Finish { b: (_, b) } => {
                self.finished = Some(*b);
                self.mon.clear_behavior(*b)
            }
            Event::Stop { b: (_, b) } => self.mon.clear_behavior(*b),
            Event::StateChange { to, .. } => self.mon.reset(m, *to),
            _ => {}
        }
    }
}

impl<T: TraceSink> TraceSink for MonitorSink<'_, T> {
    fn record(&mut self, t_ms: u32, event: Event) {
        self.on(&event);
        if self.inner.enabled() {
            self.inner.record(t_ms, event);
        }
    }
    fn enabled(&self) -> bool {
        true
    }
}
