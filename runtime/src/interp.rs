//! The interpreter of the IR: one robot's program, one tick at a time, exactly rules D-1..D-21
//! of `docs/spec.md` (the emitted firmware implements the same rules and must produce
//! the same trace).
//!
//! Owns the per-robot program state: the current state, each behavior's status, pc, timers, op
//! in progress, saved device states and locals, the vars, the lock table, and the measurements
//! of readiness and blocking. Reads only `mindart_lang::ir::Module`; talks to the robot only
//! through [`RobotPort`]; must not know the AST, the checker, the analysis or the simulator.
//!
//! This file owns the storage layout (`Shape`, `Rt`, sized once in [`Interp::new`]), the
//! accessors and the model-checking key; `tick` holds one tick's scheduling (D-2..D-20),
//! `turn` the execution of a behavior's turn (D-9..D-17), `eval` the robot's environment for
//! the one expression evaluator, `storage` slots and stacks.
//!
//! `tick` does not allocate when the trace sink is disabled: all storage is sized in
//! [`Interp::new`], stacks are fixed runs of slots, argument lists reuse buffers.

use crate::port::{DeviceState, OpStatus, RobotPort};
use crate::trace::{BehaviorRef, Event, TraceSink};
use mindart_lang::ir::timing::{Clock, InstrTiming};
use mindart_lang::ir::{
    secs_to_ms, BehaviorIr, DeviceId, Instr, Module, Pc, Place, StateId, Trigger, Value,
};
use mindart_lang::syntax::ast::Protocol;
use mindart_lang::types::Type;
use std::sync::Arc;
use storage::zero_image;

mod eval;
mod storage;
mod tick;
mod turn;

/// Instructions one turn may execute without reaching a yield point (D-17's guard): the
/// timing model's budget, shared with the firmware emitter.
pub use mindart_lang::ir::timing::{turn_fuel, TURN_FUEL};

/// What was measured for one behavior (rule D-20). Times are in ms, counted in whole ticks.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct BehaviorStats {
    pub state: StateId,
    pub behavior: usize,
    /// Ticks it was wanting (ready, preempted or blocked) and did not run.
    pub waiting_ms: u64,
    /// Of those, ticks in which a lower base-priority behavior ran: blocking, priority inversion.
    pub blocked_ms: u64,
    /// The most blocking within one activation (ready to finish).
    pub max_blocking_ms: u64,
    /// The longest time from ready to start.
    pub max_ready_to_start_ms: u64,
    pub starts: u64,
    pub preemptions: u64,
    pub finishes: u64,
    /// Starts later than the behavior's `deadline`.
    pub deadline_misses: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Status {
    Idle,
    Ready,
    Started,
}

/// The run-time record of one behavior (of any state; only the current state's are live).
/// Small and `Copy`: every behavior's record sits in one `Vec`, the fields read every tick
/// (status, pc, blocking, priorities) first, so a tick over a state's behaviors touches a
/// few adjacent cache lines instead of a heap block per behavior.
#[derive(Clone, Copy, Debug)]
struct Rt {
    status: Status,
    /// Paused by D-7 and not run since.
    paused: bool,
    op_active: bool,
    blocked_on: Option<u32>,
    pc: Pc,
    /// Base priority (the IR's), copied here so the hot loops need not reach into the module.
    prio: u32,
    /// Effective priority (D-5); only meaningful while some lock is held.
    eff: u32,
    held_count: u32,
    /// Wake-up time of the `Wait`/`CommandFor` timed step at `pc`; while `op_active`, the due
    /// time of the op at `pc` (D-takes), from which a poll that finds it running aborts it.
    wake: Option<u32>,
    /// Wake-up time of the restore step (D-9).
    restore_wake: Option<u32>,
    ready_since: u32,
    last_start: Option<u32>,
    activation_blocking: u64,
    /// How many latched arguments of the `CommandFor` in progress are at
    /// `Interp::vals[BehShape::cmd_base ..]` (re-latched on resume).
    cmd_len: u32,
}

/// Where one behavior's storage is (the same for every robot running the module).
#[derive(Clone, Copy, Debug)]
struct BehShape {
    /// `(state, behavior)` of this record.
    state: u32,
    index: u32,
    /// This behavior's locals: `Interp::vals[locals_off + local_base ..][.. local_len]`, and
    /// their zero image at `Shape::zero[local_base ..][.. local_len]`.
    local_base: u32,
    local_len: u32,
    /// Index into `Shape::local_offs` of this behavior's first local.
    offs_base: u32,
    /// The latched `CommandFor` arguments: `Interp::vals[cmd_base ..]`.
    cmd_base: u32,
    /// Saved state per `preserves` entry, at `Interp::vals[saved_base ..]` as `Value::Num`.
    saved_base: u32,
    /// The timing of this behavior's instruction at `pc` is `Shape::timing[code_base + pc]`.
    code_base: u32,
}

/// The layout of a robot's storage for one module: what never changes while a program runs,
/// kept once and shared by every robot of a team (cloned [`Interp`]s share it), so that only
/// what a tick can change is per robot. With thousands of robots the per-robot records no
/// longer fit in cache; the shared layout does.
#[derive(Debug)]
struct Shape {
    /// Runs of `Interp::vals`: sensor snapshot `[..n_sens]`, vars `[vars_off..locals_off]`,
    /// locals `[locals_off..locals_end]`, then the latched arguments, the saved device
    /// states, and the argument scratch `[scratch_off..]`.
    n_sens: usize,
    vars_off: usize,
    locals_off: usize,
    locals_end: usize,
    scratch_off: usize,
    /// The slot of each var in the vars run.
    var_slot: Vec<u32>,
    /// Each local's offset in its behavior's locals.
    local_offs: Vec<u32>,
    /// The first flat behavior index of each state.
    state_base: Vec<u32>,
    beh: Vec<BehShape>,
    /// The zero image of every behavior's locals (D-stack: copied in when a behavior starts).
    zero: Vec<Value>,
    /// The timing model's classification of every instruction (`ir::timing::Clock::instr`),
    /// behavior after behavior: where a turn ends and whether an op keeps its behavior the
    /// winner or restarts is read here, never decided again.
    timing: Vec<InstrTiming>,
    /// Per op, D-takes' bound after its start (`ir::timing::Clock::op_due_ms`).
    op_due: Vec<u32>,
}

/// How a turn ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum TurnEnd {
    Yield,
    Finished,
}

/// One device's lock: its holder (a flat behavior index) and its protocol.
#[derive(Clone, Copy, Debug)]
struct Dev {
    holder: Option<u32>,
    protocol: Protocol,
}

/// One robot's program state over an IR module.
///
/// Layout: what a tick can change lives in four heap blocks (behavior records, measurements,
/// one run of values, the lock table); where things are is in the shared [`Shape`]. A team
/// of thousands of robots thus touches a few cache lines per robot per tick. Clone one
/// `Interp` to start another robot on the same module: the clone shares the shape.
#[derive(Clone)]
pub struct Interp<'m> {
    m: &'m Module,
    shape: Arc<Shape>,
    state: StateId,
    now: u32,
    /// Flat behavior range `[lo, hi)` of the current state.
    lo: usize,
    hi: usize,
    rt: Vec<Rt>,
    stats: Vec<BehaviorStats>,
    /// Every value of the robot, in the runs [`Shape`] gives: sensor snapshot, vars, locals,
    /// each behavior's latched `CommandFor` arguments, saved device states, argument scratch.
    vals: Vec<Value>,
    devs: Vec<Dev>,
    held_total: u32,
    /// The behavior that ran most recently and has not been paused since (D-6, D-7).
    current: Option<usize>,
    pending_goto: Option<StateId>,
    /// `now` of the current state's first tick (`after`, rule D-3); `None` until that tick.
    /// Kept once per robot rather than per behavior, to keep `Rt` within its cache budget.
    entered: Option<u32>,
    deadlocks: u64,
    /// Where this tick's turn ended with its behavior still started: `(flat behavior, pc of
    /// the instruction that ended it)`.
    stopped_at: Option<(u32, Pc)>,
}

impl<'m> Interp<'m> {
    /// Prepares every state's behaviors idle in the initial state (D-1); sizes all storage.
    pub fn new(module: &'m Module) -> Interp<'m> {
        let max_arity = module
            .platform
            .actuators
            .iter()
            .map(|a| a.params.len())
            .chain(module.platform.ops.iter().map(|o| o.params.len()))
            .max()
            .unwrap_or(0);
        let n_sens = module.platform.sensors.len();
        let mut vals: Vec<Value> = vec![Value::Unit; n_sens];
        // Params are not copied: they are the module's constants, read from it (shared by
        // every robot, so they stay in cache however large the team).
        let vars_off = vals.len();
        let mut var_slot = Vec::with_capacity(module.vars.len());
        for v in &module.vars {
            var_slot.push((vals.len() - vars_off) as u32);
            match &v.ty {
                Type::Stack(..) => zero_image(&v.ty, &mut vals),
                _ => vals.push(v.init),
            }
        }
        let mut rt = Vec::new();
        let mut beh_shape = Vec::new();
        let mut stats = Vec::new();
        let mut state_base = Vec::with_capacity(module.states.len());
        let mut local_offs = Vec::new();
        let mut zero = Vec::new();
        let mut n_saved = 0usize;
        let clock = Clock::of(module);
        let mut timing = Vec::new();
        for (s, st) in module.states.iter().enumerate() {
            state_base.push(rt.len() as u32);
            for (b, beh) in st.behaviors.iter().enumerate() {
                let local_base = zero.len();
                let offs_base = local_offs.len();
                for l in &beh.locals {
                    local_offs.push((zero.len() - local_base) as u32);
                    zero_image(&l.ty, &mut zero);
                }
                rt.push(Rt {
                    status: Status::Idle,
                    paused: false,
                    op_active: false,
                    blocked_on: None,
                    pc: 0,
                    prio: beh.priority,
                    eff: beh.priority,
                    held_count: 0,
                    wake: None,
                    restore_wake: None,
                    ready_since: 0,
                    last_start: None,
                    activation_blocking: 0,
                    cmd_len: 0,
                });
                beh_shape.push(BehShape {
                    state: s as u32,
                    index: b as u32,
                    local_base: local_base as u32,
                    local_len: (zero.len() - local_base) as u32,
                    offs_base: offs_base as u32,
                    cmd_base: 0,
                    saved_base: n_saved as u32,
                    code_base: timing.len() as u32,
                });
                timing.extend(clock.body(beh));
                n_saved += beh.preserves.len();
                stats.push(BehaviorStats {
                    state: s,
                    behavior: b,
                    ..BehaviorStats::default()
                });
            }
        }
        let locals_off = vals.len();
        vals.extend_from_slice(&zero);
        let locals_end = vals.len();
        let cmd_off = vals.len();
        vals.resize(cmd_off + rt.len() * max_arity, Value::Unit);
        let saved_off = vals.len();
        vals.resize(saved_off + n_saved, Value::Num(DeviceState::default().0));
        for (k, b) in beh_shape.iter_mut().enumerate() {
            b.cmd_base = (cmd_off + k * max_arity) as u32;
            b.saved_base += saved_off as u32;
        }
        let scratch_off = vals.len();
        vals.resize(scratch_off + max_arity, Value::Unit);
        let n_dev = module.platform.devices.len();
        let mut devs = vec![
            Dev {
                holder: None,
                protocol: Protocol::None,
            };
            n_dev
        ];
        for r in &module.resources {
            if let Some(d) = devs.get_mut(r.device) {
                d.protocol = r.protocol;
            }
        }
        let shape = Shape {
            n_sens,
            vars_off,
            locals_off,
            locals_end,
            scratch_off,
            var_slot,
            local_offs,
            state_base,
            beh: beh_shape,
            zero,
            timing,
            op_due: (0..module.platform.ops.len())
                .map(|o| clock.op_due_ms(o))
                .collect(),
        };
        let mut it = Interp {
            m: module,
            shape: Arc::new(shape),
            state: module.initial,
            now: 0,
            lo: 0,
            hi: 0,
            rt,
            stats,
            vals,
            devs,
            held_total: 0,
            current: None,
            pending_goto: None,
            entered: None,
            deadlocks: 0,
            stopped_at: None,
        };
        (it.lo, it.hi) = it.range_of(it.state);
        it
    }

    /// A hint that this program ticks soon: asks the caches for the records a tick reads
    /// (the sensor and var values, the current state's locals and behavior records, the lock
    /// table). A team calls it for robot `r + 1` while robot `r` runs;
    /// it changes nothing the program computes.
    pub(crate) fn prefetch(&self) {
        use crate::prefetch::prefetch_slice;
        // Sensors and vars, then the current state's locals (behaviors' locals are laid out
        // in behavior order, so the state's are one run).
        // The measurements are left out: a tick writes only those of waiting behaviors.
        let sh = &*self.shape;
        prefetch_slice(self.vals.get(..sh.locals_off).unwrap_or(&[]));
        let state_beh = sh.beh.get(self.lo..self.hi).unwrap_or(&[]);
        if let (Some(first), Some(last)) = (state_beh.first(), state_beh.last()) {
            let from = sh.locals_off + first.local_base as usize;
            let to = sh.locals_off + (last.local_base + last.local_len) as usize;
            prefetch_slice(self.vals.get(from..to).unwrap_or(&[]));
        }
        prefetch_slice(self.rt.get(self.lo..self.hi).unwrap_or(&[]));
        prefetch_slice(&self.devs);
    }

    /// The first half of [`Interp::prefetch`], one robot earlier: the program's own record,
    /// whose pointers `prefetch` follows.
    pub(crate) fn prefetch_self(&self) {
        crate::prefetch::prefetch_slice(std::slice::from_ref(self));
    }

    /// The current state.
    pub fn state(&self) -> StateId {
        self.state
    }

    /// Measurements per `(state, behavior)`, in state order then behavior index order.
    pub fn stats(&self) -> &[BehaviorStats] {
        &self.stats
    }

    /// The instruction at which this tick's turn ended with its behavior still started, as
    /// `(behavior, pc)`: `None` when no behavior ran, it finished, or it spent the tick in its
    /// restore step (D-9). The timing model says which instructions can be here
    /// (`InstrTiming::ends_turn`); `runtime/tests/timing_model.rs` holds the two to agreement.
    pub fn turn_stopped_at(&self) -> Option<(BehaviorRef, Pc)> {
        self.stopped_at.map(|(b, pc)| (self.bref(b as usize), pc))
    }

    /// How many times a blocking closed a cycle of behaviors waiting on each other (D-13).
    pub fn deadlocks(&self) -> u64 {
        self.deadlocks
    }

    /// The holder of each device's lock, as `(state, behavior)`.
    pub fn lock_holder(&self, device: DeviceId) -> Option<BehaviorRef> {
        self.holder(device).map(|bi| self.bref(bi))
    }

    /// A var's value (a stack var gives its length as an int).
    pub fn var(&self, var: usize) -> Option<Value> {
        if var >= self.m.vars.len() {
            return None;
        }
        let sh = &*self.shape;
        sh.var_slot
            .get(var)
            .and_then(|&s| self.vals.get(sh.vars_off + s as usize).copied())
    }

    fn holder(&self, device: DeviceId) -> Option<usize> {
        self.devs
            .get(device)
            .and_then(|d| d.holder)
            .map(|h| h as usize)
    }

    fn bref(&self, bi: usize) -> BehaviorRef {
        self.shape
            .beh
            .get(bi)
            .map_or((0, 0), |r| (r.state as usize, r.index as usize))
    }

    fn behavior(&self, bi: usize) -> &'m BehaviorIr {
        let m = self.m;
        let (s, b) = self.bref(bi);
        &m.states[s].behaviors[b]
    }

    fn range_of(&self, state: StateId) -> (usize, usize) {
        let lo = self.shape.state_base.get(state).map_or(0, |&b| b as usize);
        let n = self.m.states.get(state).map_or(0, |s| s.behaviors.len());
        (lo, lo + n)
    }
    /// Appends a normalized key of everything a future tick can depend on to `out`: the
    /// current state, per behavior of it its status, pc, timers (relative to `now`), op and
    /// lock state, the `every` and `after` due times (capped at the period or delay when
    /// constant), every
    /// var and saved device state, the locals of each started behavior, the latched
    /// arguments of each `CommandFor` whose time has not run out, and the lock table. What is
    /// only measured is left out: the statistics, and each activation's ready time and
    /// blocking (read them with [`Interp::activation`]); so is what no future tick reads:
    /// the locals of a behavior not started (D-stack: a start copies in their zero image)
    /// and latched arguments no resume re-latches (D-9 reads them only at a `CommandFor`
    /// with its wake time set). Two interpreters with equal keys do the same on equal port
    /// answers. Times more than `horizon_ms` after `now` are all written alike (`horizon_ms` is
    /// the offset of the last tick explored: nothing past it is looked at), and so is every
    /// time since an `every` behavior's last start (or an `after` behavior's state entry)
    /// that cannot make it due by then.
    ///
    /// `live_var[v]` and `live_local(b, pc, l)` (behavior `b` of the current state at `pc`)
    /// say which vars and locals of started behaviors a future tick may still read before
    /// writing them (`verify::live`); the others are left out too.
    pub fn state_key(
        &self,
        horizon_ms: u32,
        live_var: &[bool],
        live_local: &dyn Fn(usize, Pc, usize) -> bool,
        out: &mut Vec<u8>,
    ) {
        let now = self.now;
        let rel = |t: Option<u32>| {
            t.map_or(u32::MAX, |t| {
                let d = t.saturating_sub(now);
                if d > horizon_ms {
                    u32::MAX - 1
                } else {
                    d
                }
            })
        };
        out.extend_from_slice(&(self.state as u32).to_le_bytes());
        out.extend_from_slice(&self.current.map_or(u32::MAX, |c| c as u32).to_le_bytes());
        for bi in self.lo..self.hi {
            let r = &self.rt[bi];
            out.push(r.status as u8 | (r.paused as u8) << 2 | (r.op_active as u8) << 3);
            out.extend_from_slice(&r.blocked_on.unwrap_or(u32::MAX).to_le_bytes());
            out.extend_from_slice(&(r.pc as u32).to_le_bytes());
            // An op's due time is left out: every port that keeps `takes` (the verify port
            // does, V-3) is done before it, so it never decides what happens.
            let wake = if r.op_active { None } else { r.wake };
            out.extend_from_slice(&rel(wake).to_le_bytes());
            out.extend_from_slice(&rel(r.restore_wake).to_le_bytes());
            if let Trigger::Every { period, .. } = &self.behavior(bi).trigger {
                // A constant period (after folding, D-arith) caps the time since the last start:
                // beyond it the behavior is due, however long ago it started.
                let cap = mindart_lang::ir::eval::fold(period, &self.m.params)
                    .map_or(u32::MAX, |v| secs_to_ms(v.as_f32()));
                // Not due before the horizon: every such time since is alike.
                let since = r.last_start.map_or(u32::MAX, |t| {
                    let s = now.saturating_sub(t).min(cap);
                    if cap != u32::MAX && cap - s > horizon_ms {
                        u32::MAX - 1
                    } else {
                        s
                    }
                });
                out.extend_from_slice(&since.to_le_bytes());
            }
            if let Trigger::After { delay_ms } = self.behavior(bi).trigger {
                // Started since entry: never due again. Otherwise the time since entry, capped
                // at the delay (due either way beyond it) and alike while not due by the horizon.
                let since = match (r.last_start, self.entered) {
                    (Some(_), _) => u32::MAX,
                    (None, None) => u32::MAX - 2,
                    (None, Some(t)) => {
                        let s = now.saturating_sub(t).min(delay_ms);
                        if delay_ms - s > horizon_ms {
                            u32::MAX - 1
                        } else {
                            s
                        }
                    }
                };
                out.extend_from_slice(&since.to_le_bytes());
            }
        }
        let sh = &*self.shape;
        let mut live: Vec<&[Value]> = Vec::new();
        for (v, &slot) in sh.var_slot.iter().enumerate() {
            if live_var.get(v).copied().unwrap_or(true) {
                let from = sh.vars_off + slot as usize;
                let to = sh
                    .var_slot
                    .get(v + 1)
                    .map_or(sh.locals_off, |&n| sh.vars_off + n as usize);
                live.push(self.vals.get(from..to).unwrap_or(&[]));
            }
        }
        for (bi, r) in self.rt.iter().enumerate() {
            if r.status != Status::Started {
                continue;
            }
            let b = &sh.beh[bi];
            let from = sh.locals_off + b.local_base as usize;
            let offs = sh
                .local_offs
                .get(b.offs_base as usize..)
                .unwrap_or(&[])
                .iter()
                .take(self.behavior(bi).locals.len());
            let n_loc = self.behavior(bi).locals.len();
            for (l, &o) in offs.enumerate() {
                if !live_local(bi.saturating_sub(self.lo), r.pc, l) {
                    continue;
                }
                let end = if l + 1 < n_loc {
                    sh.local_offs
                        .get(b.offs_base as usize + l + 1)
                        .map_or(b.local_len, |&n| n)
                } else {
                    b.local_len
                };
                let (x, y) = (from + o as usize, from + end as usize);
                live.push(self.vals.get(x..y).unwrap_or(&[]));
            }
            let relatches = r.wake.is_some()
                && matches!(
                    self.behavior(bi).code.get(r.pc),
                    Some(Instr::CommandFor { .. })
                );
            if relatches {
                out.extend_from_slice(&(bi as u32).to_le_bytes());
                out.extend_from_slice(&r.cmd_len.to_le_bytes());
                let cb = b.cmd_base as usize;
                live.push(self.vals.get(cb..cb + r.cmd_len as usize).unwrap_or(&[]));
            }
        }
        let saved_off = sh
            .beh
            .first()
            .map_or(sh.scratch_off, |b| b.saved_base as usize);
        live.push(self.vals.get(saved_off..sh.scratch_off).unwrap_or(&[]));
        for v in live.into_iter().flatten() {
            let (tag, a, b, c) = match *v {
                Value::Unit => (0u8, 0, 0, 0),
                Value::Bool(x) => (1, x as u32, 0, 0),
                Value::Int(i) => (2, i as u32, 0, 0),
                Value::Num(x) => (3, x.to_bits(), 0, 0),
                Value::Pos(x, y) => (4, x.to_bits(), y.to_bits(), 0),
                Value::Pose(x, y, t) => (5, x.to_bits(), y.to_bits(), t.to_bits()),
                Value::Color(c) => (6, c as u32, 0, 0),
                Value::None => (7, 0, 0, 0),
            };
            out.push(tag);
            for w in [a, b, c] {
                out.extend_from_slice(&w.to_le_bytes());
            }
        }
        for d in &self.devs {
            out.extend_from_slice(&d.holder.unwrap_or(u32::MAX).to_le_bytes());
        }
    }

    /// The current state's behavior `b` (index in its state) as the checker sees it.
    pub fn activation(&self, b: usize) -> Option<Activation> {
        let r = self.rt.get(self.lo + b).filter(|_| self.lo + b < self.hi)?;
        Some(Activation {
            ready: r.status == Status::Ready,
            started: r.status == Status::Started,
            paused: r.paused,
            blocked_on: r.blocked_on.map(|d| d as DeviceId),
            pc: r.pc,
            ready_since: r.ready_since,
            blocking_ms: r.activation_blocking,
        })
    }

    /// The behavior (index in the current state) that ran most recently and was not paused
    /// since, if it is still started.
    pub fn current(&self) -> Option<usize> {
        self.current
            .filter(|&c| c >= self.lo && c < self.hi)
            .map(|c| c - self.lo)
    }
}

/// One behavior's activation as the model checker reads it ([`Interp::activation`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Activation {
    pub ready: bool,
    pub started: bool,
    pub paused: bool,
    /// D-13: the resource it is blocked on.
    pub blocked_on: Option<DeviceId>,
    pub pc: Pc,
    /// `now` of the tick it became ready in (D-3).
    pub ready_since: u32,
    /// D-20: the blocking of this activation so far, ms.
    pub blocking_ms: u64,
}

fn trace_ev(trace: &mut impl TraceSink, t: u32, ev: impl FnOnce() -> Event) {
    if trace.enabled() {
        trace.record(t, ev());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tick reads the current state's behavior records one after another; each one that
    /// grows past 72 bytes costs a team of thousands another cache line per robot per tick
    /// (docs/benchmarks.md, team section).
    #[test]
    fn behavior_record_stays_small() {
        assert!(
            std::mem::size_of::<Rt>() <= 72,
            "{}",
            std::mem::size_of::<Rt>()
        );
    }

    /// Clones share the layout and own their state: a robot's tick never shows in another's.
    #[test]
    fn clones_share_the_shape_and_not_the_state() {
        let src = "import \"mindart\"\nprogram P on MinDART {\n    var n: int = 0\n    initial state S {\n        behavior B priority 1 always {\n            n = n + 1\n            wait 1s\n        }\n    }\n}\n";
        let c = mindart_lang::pipeline::compile_str("p.mbl", src, &[]);
        let Some(m) = c.module.as_ref().filter(|_| !c.has_errors()) else {
            panic!("the test program must check clean");
        };
        let a = Interp::new(m);
        let mut b = a.clone();
        assert!(Arc::ptr_eq(&a.shape, &b.shape));
        let Ok(mut port) =
            crate::scripted::ScriptedPort::new(m, &crate::scripted::Script::default())
        else {
            panic!("an empty script fits any module");
        };
        b.tick(&mut port, 0, 100, &mut crate::trace::NoTrace);
        assert_eq!(b.var(0), Some(Value::Int(1)));
        assert_eq!(a.var(0), Some(Value::Int(0)));
    }
}
