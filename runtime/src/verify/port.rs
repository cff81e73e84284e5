//! The nondeterministic port: a [`RobotPort`] whose every answer is a *choice point*. Within
//! one tick the search prescribes a prefix of choice indices; past the prefix the port takes
//! choice 0 and records each point's domain size, so the search can enumerate the tick's
//! whole choice tree (see `search.rs`). It also logs the values it gave, which `script.rs`
//! turns into a sensor script that the real scripted port replays.
//!
//! Owns the abstraction of unbounded data (rule V-3 of `docs/spec.md`): the representative
//! values of each sensor, op result and random draw.

use crate::port::{DeviceState, OpStatus, RobotPort};
use mindart_lang::ir::{ActuatorId, DeviceId, Module, OpId, SensorId, Value};
use mindart_lang::types::Type;
use std::rc::Rc;

/// The random draws the port offers (V-3): both ends of `[0, 1)` and the middle.
pub const RANDOM_DRAWS: [f32; 3] = [0.0, 0.5, 0.999_999_94];

/// The representative values of a sensor or op result of type `ty` (V-3): every value of
/// `bool` and of `option<bool>`; `none` and the zero value for other options; `0` and `1` for
/// numbers (`int`, `real`, quantities); the zero value for everything else.
pub fn representatives(ty: &Type) -> Vec<Value> {
    match ty {
        Type::Bool => vec![Value::Bool(false), Value::Bool(true)],
        Type::Int => vec![Value::Int(0), Value::Int(1)],
        Type::Real | Type::Length | Type::Duration | Type::Angle => {
            vec![Value::Num(0.0), Value::Num(1.0)]
        }
        Type::Option(inner) => {
            let mut v = vec![Value::None];
            match **inner {
                Type::Bool => v.extend([Value::Bool(false), Value::Bool(true)]),
                ref t => v.push(Value::zero(t)),
            }
            v
        }
        t => vec![Value::zero(t)],
    }
}

/// What the port answered at one choice point (for the exported script).
#[derive(Clone, Debug, PartialEq)]
pub enum Answer {
    Sensor(SensorId, Value),
    /// An op started (its duration is logged when it ends or is aborted).
    OpStart(OpId, u32),
    /// The op in progress ended after `duration` ms with `result`.
    OpDone(OpId, u32, Value),
    OpAbort(OpId),
    Random(f32),
}

/// One op in progress: `(op, started at, bound)`.
type Active = (OpId, u32, u32);

/// The nondeterministic port. Clone it with the interpreter: the op in progress is part of
/// the search state.
#[derive(Clone)]
pub struct NondetPort {
    /// Representatives per sensor; a sensor not in the current read set gets its first one.
    sensor_values: Rc<Vec<Vec<Value>>>,
    /// Per state, behavior and pc: whether each sensor can be read by a turn starting at
    /// that pc (`walk::turn_reads`); per state and behavior: by that behavior's trigger.
    turn_reads: Rc<Vec<Vec<Vec<Vec<bool>>>>>,
    trigger_reads: Rc<Vec<Vec<Vec<bool>>>>,
    /// Per state and behavior: its trigger's condition when it is a pure boolean
    /// combination of sensors.
    pure: Rc<Vec<Vec<Option<mindart_lang::ir::Expr>>>>,
    is_bool: Rc<Vec<bool>>,
    /// This tick's trigger-only bool sensors (V-3), and one valuation (bit k for
    /// `grouped[k]`) per distinct vector of the outcomes of the triggers that read them.
    grouped: Vec<usize>,
    classes: Vec<u32>,
    class: Option<u32>,
    /// This tick's read set (V-3): code reads (`code_now`: of a turn from each behavior's
    /// pc, from its start when not started), and triggers of behaviors not started.
    read: Vec<bool>,
    code_now: Vec<bool>,
    results: Rc<Vec<Vec<Value>>>,
    state: usize,
    active: Option<Active>,
    /// Prescribed choice indices for this tick and how many were used.
    choices: Vec<u8>,
    pos: usize,
    /// Domain size of each choice point this tick met.
    pub domains: Vec<u8>,
    /// Whether to log answers (only when exporting or replaying a path).
    pub log: Option<Vec<Answer>>,
}

impl NondetPort {
    pub fn new(m: &Module) -> NondetPort {
        let p = &m.platform;
        let n = p.sensors.len();
        let turn_reads = m
            .states
            .iter()
            .map(|st| {
                st.behaviors
                    .iter()
                    .map(|b| crate::verify::walk::turn_reads(m, b, n))
                    .collect()
            })
            .collect();
        let trigger_reads = m
            .states
            .iter()
            .map(|st| {
                st.behaviors
                    .iter()
                    .map(|b| {
                        let mut set = vec![false; n];
                        crate::verify::walk::sensors_of_trigger(b, &mut set);
                        set
                    })
                    .collect()
            })
            .collect();
        let pure = m
            .states
            .iter()
            .map(|st| {
                st.behaviors
                    .iter()
                    .map(|b| crate::verify::walk::pure_trigger(b).cloned())
                    .collect()
            })
            .collect();
        NondetPort {
            sensor_values: Rc::new(p.sensors.iter().map(|s| representatives(&s.ty)).collect()),
            turn_reads: Rc::new(turn_reads),
            trigger_reads: Rc::new(trigger_reads),
            pure: Rc::new(pure),
            is_bool: Rc::new(p.sensors.iter().map(|s| s.ty == Type::Bool).collect()),
            grouped: Vec::new(),
            classes: Vec::new(),
            class: None,
            read: vec![false; n],
            code_now: vec![false; n],
            results: Rc::new(
                p.ops
                    .iter()
                    .map(|o| o.ret.as_ref().map_or(vec![Value::Unit], representatives))
                    .collect(),
            ),
            state: m.initial,
            active: None,
            choices: Vec::new(),
            pos: 0,
            domains: Vec::new(),
            log: None,
        }
    }

    /// Prepares a tick of `interp` that follows the choice indices `choices`.
    pub fn begin_tick(&mut self, interp: &crate::interp::Interp, choices: &[u8]) {
        let state = interp.state();
        self.state = state;
        let n = self.sensor_values.len();
        self.code_now.clear();
        self.code_now.resize(n, false);
        if let Some(tr) = self.turn_reads.get(state) {
            for (b, per_pc) in tr.iter().enumerate() {
                let pc = interp
                    .activation(b)
                    .filter(|a| a.started)
                    .map_or(0, |a| a.pc);
                if let Some(set) = per_pc.get(pc).or(per_pc.last()) {
                    for (x, &r) in self.code_now.iter_mut().zip(set) {
                        *x |= r;
                    }
                }
            }
        }
        self.read.clear();
        self.read.extend_from_slice(&self.code_now);
        if let Some(ts) = self.trigger_reads.get(state) {
            for (b, t) in ts.iter().enumerate() {
                if interp.activation(b).is_some_and(|a| a.started) {
                    continue;
                }
                for (r, &x) in self.read.iter_mut().zip(t) {
                    *r |= x;
                }
            }
        }
        self.group_trigger_sensors(interp);
        self.choices.clear();
        self.choices.extend_from_slice(choices);
        self.pos = 0;
        self.domains.clear();
    }

    /// V-3: the bool sensors this tick reads only in pure boolean triggers of behaviors not
    /// started are branched on by class: one valuation per distinct vector of those
    /// triggers' outcomes (nothing else of the tick reads them, so valuations of one class
    /// give the same tick).
    fn group_trigger_sensors(&mut self, interp: &crate::interp::Interp) {
        self.grouped.clear();
        self.classes.clear();
        self.class = None;
        let state = self.state;
        let (Some(pure), Some(treads)) = (self.pure.get(state), self.trigger_reads.get(state))
        else {
            return;
        };
        let n = self.read.len();
        let live: Vec<usize> = (0..pure.len())
            .filter(|&b| !interp.activation(b).is_some_and(|a| a.started))
            .collect();
        // Sensors that must be branched on one by one: read by code, by an impure trigger,
        // or not bool; and, to a fixpoint, every sensor of a pure trigger reading one.
        let mut single: Vec<bool> = self.code_now.clone();
        for (s, x) in single.iter_mut().enumerate() {
            *x |= !self.is_bool.get(s).copied().unwrap_or(false);
        }
        for &b in &live {
            if pure[b].is_none() {
                for (x, &r) in single.iter_mut().zip(&treads[b]) {
                    *x |= r;
                }
            }
        }
        loop {
            let mut changed = false;
            for &b in &live {
                let t = &treads[b];
                if pure[b].is_some() && t.iter().zip(&single).any(|(&r, &x)| r && x) {
                    for (x, &r) in single.iter_mut().zip(t) {
                        if r && !*x {
                            *x = true;
                            changed = true;
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
        self.grouped
            .extend((0..n).filter(|&s| self.read[s] && !single[s]));
        if self.grouped.len() < 2 || self.grouped.len() > 16 {
            self.grouped.clear();
            return;
        }
        let conds: Vec<&mindart_lang::ir::Expr> =
            live.iter().filter_map(|&b| pure[b].as_ref()).collect();
        let mut seen: Vec<Vec<bool>> = Vec::new();
        for v in 0u32..(1 << self.grouped.len()) {
            let g = &self.grouped;
            let val = |s: usize| {
                g.iter()
                    .position(|&x| x == s)
                    .is_some_and(|k| v >> k & 1 == 1)
            };
            let out: Vec<bool> = conds
                .iter()
                .map(|e| crate::verify::walk::eval_pure(e, &val))
                .collect();
            if !seen.contains(&out) {
                seen.push(out);
                self.classes.push(v);
            }
        }
    }

    /// The choices this tick actually took (prefix plus zeros), one per choice point.
    pub fn taken(&self) -> Vec<u8> {
        (0..self.domains.len())
            .map(|i| self.choices.get(i).copied().unwrap_or(0))
            .collect()
    }

    fn choose(&mut self, n: usize) -> usize {
        let n = n.clamp(1, u8::MAX as usize);
        let c = self.choices.get(self.pos).copied().unwrap_or(0) as usize;
        self.pos += 1;
        self.domains.push(n as u8);
        c.min(n - 1)
    }

    fn note(&mut self, a: Answer) {
        if let Some(l) = self.log.as_mut() {
            l.push(a);
        }
    }

    /// Appends the port's part of the search state: the op in progress, relative to `now`
    /// (only whether its bound is reached matters, so a bound past the last tick explored,
    /// `horizon_ms` after `now`, is written alike).
    pub fn state_key(&self, now: u32, horizon_ms: u32, out: &mut Vec<u8>) {
        match self.active {
            None => out.push(0),
            Some((op, start, bound)) => {
                out.push(1);
                out.extend_from_slice(&(op as u32).to_le_bytes());
                let elapsed = now.saturating_sub(start);
                let e = if bound.saturating_sub(elapsed) > horizon_ms {
                    u32::MAX
                } else {
                    elapsed
                };
                out.extend_from_slice(&e.to_le_bytes());
            }
        }
    }
}

impl RobotPort for NondetPort {
    fn read_sensor(&mut self, sensor: SensorId) -> Value {
        if let Some(k) = self.grouped.iter().position(|&s| s == sensor) {
            let class = match self.class {
                Some(c) => c,
                None => {
                    let i = self.choose(self.classes.len());
                    let c = self.classes.get(i).copied().unwrap_or(0);
                    self.class = Some(c);
                    c
                }
            };
            let v = Value::Bool(class >> k & 1 == 1);
            self.note(Answer::Sensor(sensor, v));
            return v;
        }
        let read = self.read.get(sensor).copied().unwrap_or(false);
        let n = self.sensor_values.get(sensor).map_or(0, Vec::len);
        let k = if read && n > 1 { self.choose(n) } else { 0 };
        let v = self
            .sensor_values
            .get(sensor)
            .and_then(|vs| vs.get(k))
            .copied()
            .unwrap_or(Value::Unit);
        if read {
            self.note(Answer::Sensor(sensor, v));
        }
        v
    }

    fn command(&mut self, _actuator: ActuatorId, _args: &[Value]) {}

    fn op_start(&mut self, op: OpId, _args: &[Value], now_ms: u32, bound_ms: u32) {
        self.active = Some((op, now_ms, bound_ms));
        self.note(Answer::OpStart(op, now_ms));
    }

    fn op_poll(&mut self, op: OpId, now_ms: u32) -> OpStatus {
        let (start, bound) = match self.active {
            Some((a, s, b)) if a == op => (s, b),
            _ => (now_ms, 0),
        };
        let elapsed = now_ms.saturating_sub(start);
        // Done at any poll up to the bound, and at the latest at the bound (V-3).
        if elapsed < bound && self.choose(2) == 0 {
            return OpStatus::Running;
        }
        self.active = None;
        let n = self.results.get(op).map_or(0, Vec::len);
        let k = if n > 1 { self.choose(n) } else { 0 };
        let v = self
            .results
            .get(op)
            .and_then(|r| r.get(k))
            .copied()
            .unwrap_or(Value::Unit);
        self.note(Answer::OpDone(op, elapsed, v));
        OpStatus::Done(v)
    }

    fn op_abort(&mut self, op: OpId) {
        if matches!(self.active, Some((a, _, _)) if a == op) {
            self.active = None;
        }
        self.note(Answer::OpAbort(op));
    }

    fn save_device(&mut self, _device: DeviceId) -> DeviceState {
        DeviceState::default()
    }

    fn restore_device(&mut self, _device: DeviceId, _state: DeviceState) {}

    fn random_unit(&mut self) -> f32 {
        let k = self.choose(RANDOM_DRAWS.len());
        let u = RANDOM_DRAWS[k.min(RANDOM_DRAWS.len() - 1)];
        self.note(Answer::Random(u));
        u
    }
}
