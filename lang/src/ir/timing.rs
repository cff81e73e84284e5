//! The timing model (rule H-time of `docs/spec.md`): what each IR instruction does to its
//! behavior's turn, in whole ticks of the module's tick length. Owns the one classification
//! every reader of the IR shares: which instructions can end a turn, the most ticks each can
//! take, which are preemption points, which restart when preempted and what a resume costs,
//! plus the turn budget of D-17 ([`TURN_FUEL`]) and the module's tick ([`tick_ms`]).
//!
//! Lowering composes these per-instruction figures into critical-section and body durations
//! (`CriticalSection::wcet`, `BehaviorIr::wcet`); the analysis builds its non-preemptible runs
//! and blocking terms from them. Values (durations, repeat counts) are evaluated here with the
//! run-time semantics of D-arith and D-time (`i32` wrapping, `f32`, `secs_to_ms`), so the
//! figure is the one the interpreter will see; a value that depends on sensors, vars or locals
//! is unknown, and `random` gives an interval.
//!
//! [`Clock::instr`] is one exhaustive `match` over [`Instr`] with no catch-all arm: a new
//! instruction does not compile until it is classified here.

use super::{
    secs_to_ms, BehaviorIr, BinOp, Bound, DeviceIr, Expr, ExprKind, Field, Instr, Module, OpId,
    OpIr, ParamIr, UnOp, Value,
};
use crate::check::Builtin;
use crate::types::Type;

/// D-1's default tick length, ms: the module's tick when it declares no `tick` param.
pub const DEFAULT_TICK_MS: u32 = 100;

/// The reserved param name that sets a module's tick (a `duration`; rule H-time).
pub const TICK_PARAM: &str = "tick";

/// Instructions one turn may execute without reaching a yield point (D-17's guard), read by
/// the interpreter and the firmware emitter.
pub const TURN_FUEL: u32 = 10_000;

/// One behavior's turn budget (D-17): [`TURN_FUEL`], or one more than its code's length when
/// that is longer. Lowering's only backward edges are `Yield`s, so a turn of lowered code runs
/// each instruction at most once and always reaches its own yield point: a straight run of
/// any length (say 20,000 assignments inside a `lock`) takes the ticks this model gives it,
/// never an extra turn the analysis did not price. The guard still stops hand-built IR.
pub fn turn_fuel(b: &BehaviorIr) -> u32 {
    let len = u32::try_from(b.code.len()).unwrap_or(u32::MAX);
    TURN_FUEL.max(len.saturating_add(1))
}

/// The module's tick, ms, from its params: the value of a `duration` param named `tick`
/// (after `--set`), rounded by D-time and at least 1 ms; [`DEFAULT_TICK_MS`] when there is none.
pub fn tick_ms(params: &[ParamIr]) -> u32 {
    params
        .iter()
        .find(|p| p.name == TICK_PARAM && p.ty == Type::Duration)
        .map_or(DEFAULT_TICK_MS, |p| secs_to_ms(p.value.as_f32()).max(1))
}

/// What one instruction does to its behavior's turn when it runs unpreempted and, for a
/// `Lock`, unblocked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InstrTiming {
    /// Executing it can end the turn (a yield point that does not complete at once).
    pub ends_turn: bool,
    /// The most tick boundaries the behavior spends at it before execution goes on (0: it
    /// completes in the turn it starts in). A `Lock` counts 0: waiting for it is blocking,
    /// not its own time.
    pub ticks: Option<u64>,
    /// Another behavior can get the robot at it while this one is started (D-6: not inside
    /// an atomic op; a `Lock` when it blocks).
    pub preemption_point: bool,
    /// Preempted while at it, it starts over on resume (a non-atomic op, D-7 and D-15).
    pub restarts: bool,
    /// While it is in progress its behavior stays the winner across tick boundaries (an
    /// atomic op that takes time, D-6): the interpreter and the firmware's `ATOMIC` flag
    /// read this.
    pub keeps_winner: bool,
    /// It finishes the behavior (`End`, `Goto`).
    pub finishes: bool,
}

impl InstrTiming {
    /// An instruction that completes in the turn it starts in and is nothing else.
    pub const STEP: InstrTiming = InstrTiming {
        ends_turn: false,
        ticks: Some(0),
        preemption_point: false,
        restarts: false,
        keeps_winner: false,
        finishes: false,
    };
}

/// What the timing model reads of a module: its tick, params, ops and devices.
#[derive(Clone, Copy, Debug)]
pub struct Clock<'a> {
    pub tick_ms: u32,
    pub params: &'a [ParamIr],
    pub ops: &'a [OpIr],
    pub devices: &'a [DeviceIr],
}

impl<'a> Clock<'a> {
    pub fn of(m: &'a Module) -> Clock<'a> {
        Clock {
            tick_ms: m.tick_ms.max(1),
            params: &m.params,
            ops: &m.platform.ops,
            devices: &m.platform.devices,
        }
    }

    /// Tick boundaries a timed step of `ms` spans (D-10: begun at `now`, it completes in the
    /// first turn at or after `now + ms`).
    pub fn ticks_of_ms(&self, ms: u64) -> u64 {
        ms.div_ceil(u64::from(self.tick_ms.max(1)))
    }

    /// `ticks` as a duration in ms (`None`: unbounded).
    pub fn bound(&self, ticks: Option<u64>) -> Bound {
        match ticks {
            Some(t) => Bound::Ms(t.saturating_mul(u64::from(self.tick_ms))),
            None => Bound::Unbounded,
        }
    }

    /// The op's turn behavior: started, it ends the turn iff it `takes` time (D-15), and is
    /// then polled once per turn until done by its bound.
    fn op_ticks(o: Option<&OpIr>, tick_ms: u32) -> u64 {
        match o {
            Some(o) if o.takes_ms > 0 => u64::from(o.takes_ms)
                .div_ceil(u64::from(tick_ms.max(1)))
                .max(1),
            _ => 0,
        }
    }

    /// D-15's enforced bound (rule D-takes): how long after its start an op may run, ms, the
    /// `ticks` of its `Call` in this model times the tick. A poll that finds the op still
    /// running at or past `start + op_due_ms` aborts it; an op that keeps its `takes`
    /// contract is done by then, so the bound only ever cuts a driver that breaks it.
    pub fn op_due_ms(&self, op: OpId) -> u32 {
        let ticks = Self::op_ticks(self.ops.get(op), self.tick_ms);
        u32::try_from(ticks.saturating_mul(u64::from(self.tick_ms.max(1)))).unwrap_or(u32::MAX)
    }

    /// The timing of one instruction (rule H-time).
    pub fn instr(&self, ins: &Instr) -> InstrTiming {
        let timed = |d: &Expr| {
            let ticks = self.duration_ms(d).map(|ms| self.ticks_of_ms(ms));
            let ends = ticks != Some(0);
            InstrTiming {
                ends_turn: ends,
                ticks,
                preemption_point: ends,
                restarts: false,
                keeps_winner: false,
                finishes: false,
            }
        };
        match ins {
            Instr::Assign { .. }
            | Instr::Command { .. }
            | Instr::Push { .. }
            | Instr::Pop { .. }
            | Instr::Jump { .. }
            | Instr::Branch { .. }
            | Instr::BranchSome { .. }
            | Instr::Unlock { .. } => InstrTiming::STEP,
            Instr::CommandFor { duration, .. } | Instr::Wait { duration } => timed(duration),
            Instr::WaitUntil { .. } => InstrTiming {
                ends_turn: true,
                ticks: None,
                preemption_point: true,
                restarts: false,
                keeps_winner: false,
                finishes: false,
            },
            Instr::Call { op, .. } => {
                let o = self.ops.get(*op);
                let ticks = Self::op_ticks(o, self.tick_ms);
                let atomic = o.is_some_and(|o| o.atomic);
                InstrTiming {
                    ends_turn: ticks > 0,
                    ticks: Some(ticks),
                    preemption_point: ticks > 0 && !atomic,
                    restarts: ticks > 0 && !atomic,
                    keeps_winner: ticks > 0 && atomic,
                    finishes: false,
                }
            }
            Instr::Yield { .. } => InstrTiming {
                ends_turn: true,
                ticks: Some(1),
                preemption_point: true,
                restarts: false,
                keeps_winner: false,
                finishes: false,
            },
            Instr::Lock { .. } => InstrTiming {
                ends_turn: true,
                ticks: Some(0),
                preemption_point: true,
                restarts: false,
                keeps_winner: false,
                finishes: false,
            },
            Instr::Goto { .. } | Instr::End => InstrTiming {
                ends_turn: true,
                ticks: Some(0),
                preemption_point: false,
                restarts: false,
                keeps_winner: false,
                finishes: true,
            },
        }
    }

    /// Whether `ins` is a call of an atomic op that takes time (it keeps its behavior the
    /// winner across tick boundaries, D-6).
    pub fn is_atomic_run(&self, ins: &Instr) -> bool {
        self.instr(ins).keeps_winner
    }

    /// The timing of every instruction of `b`, by pc: the table the interpreter keeps per
    /// behavior and the emitter generates each `pc` arm from.
    pub fn body(&self, b: &BehaviorIr) -> Vec<InstrTiming> {
        b.code.iter().map(|i| self.instr(i)).collect()
    }

    /// Tick boundaries a resume of `b` costs before it executes its pc: its restore step
    /// (D-9), the sum of its preserved devices' `restore_ms`.
    pub fn resume_ticks(&self, b: &BehaviorIr) -> u64 {
        let ms = b
            .preserves
            .iter()
            .map(|&d| self.devices.get(d).map_or(0, |x| u64::from(x.restore_ms)))
            .fold(0u64, u64::saturating_add);
        self.ticks_of_ms(ms)
    }

    /// The most ms a duration expression can evaluate to (D-time), `None` when unknown.
    pub fn duration_ms(&self, e: &Expr) -> Option<u64> {
        match self.eval(e) {
            Abs::Exact(v) => Some(u64::from(secs_to_ms(v.as_f32()))),
            Abs::Range { hi, .. } if hi.is_finite() => {
                // f32 rounding in `lo + (hi - lo) * u` can land a hair above `hi`.
                let up = hi + hi.abs() * 1e-6 + 1e-9;
                Some(u64::from(secs_to_ms(up as f32)))
            }
            _ => None,
        }
    }

    /// The most iterations `repeat e` can run: the counter is `e` as an `i32` (D-arith,
    /// wrapping), and the loop runs while it is positive. `None` when unknown.
    pub fn repeat_count(&self, e: &Expr) -> Option<u64> {
        match self.eval(e) {
            Abs::Exact(v) => Some(u64::try_from(v.as_i32()).unwrap_or(0)),
            Abs::Range { hi, .. } if hi.is_finite() => {
                let hi = hi.floor().clamp(0.0, f64::from(i32::MAX));
                Some(hi as u64)
            }
            _ => None,
        }
    }

    /// Abstract evaluation of a parameter-only expression with the run-time semantics.
    fn eval(&self, e: &Expr) -> Abs {
        // A constant is evaluated by the one evaluator (`ir::eval`, D-arith), exactly as the
        // interpreter and the firmware will; only the rest is abstracted here.
        if let Some(v) = super::eval::fold(e, self.params) {
            return Abs::Exact(v);
        }
        let int = e.ty == Type::Int;
        match &e.kind {
            ExprKind::Const(v) => Abs::Exact(*v),
            ExprKind::Convert(_, x) => match self.eval(x) {
                Abs::Range { lo, hi } => Abs::range(lo, hi, int),
                _ => Abs::Unknown,
            },
            ExprKind::Param(p) => self
                .params
                .get(*p)
                .map_or(Abs::Unknown, |p| Abs::Exact(p.value)),
            ExprKind::Sensor(_) | ExprKind::Var(_) | ExprKind::Local(_) | ExprKind::Stack(..) => {
                Abs::Unknown
            }
            ExprKind::Tuple(items) => {
                let vs: Option<Vec<f32>> = items
                    .iter()
                    .map(|x| match self.eval(x) {
                        Abs::Exact(v) => Some(v.as_f32()),
                        _ => None,
                    })
                    .collect();
                match vs.as_deref() {
                    Some([x, y]) => Abs::Exact(Value::Pos(*x, *y)),
                    Some([x, y, t]) => Abs::Exact(Value::Pose(*x, *y, *t)),
                    _ => Abs::Unknown,
                }
            }
            ExprKind::Field(inner, f) => match self.eval(inner) {
                Abs::Exact(v) => Abs::Exact(match (v, f) {
                    (Value::Pos(x, _) | Value::Pose(x, _, _), Field::X) => Value::Num(x),
                    (Value::Pos(_, y) | Value::Pose(_, y, _), Field::Y) => Value::Num(y),
                    (Value::Pose(_, _, t), Field::Theta) => Value::Num(t),
                    _ => Value::Num(0.0),
                }),
                _ => Abs::Unknown,
            },
            ExprKind::Unary(UnOp::Neg, x) => match self.eval(x) {
                Abs::Exact(Value::Int(i)) => Abs::Exact(Value::Int(i.wrapping_neg())),
                Abs::Exact(v) => Abs::Exact(Value::Num(-v.as_f32())),
                Abs::Range { lo, hi } => Abs::range(-hi, -lo, int),
                Abs::Unknown => Abs::Unknown,
            },
            ExprKind::Unary(UnOp::Not, _) => Abs::Unknown,
            ExprKind::Binary(op, a, b) => {
                let (a, b) = (self.eval(a), self.eval(b));
                match op {
                    BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div => {}
                    _ => return Abs::Unknown,
                }
                let (Some((al, ah)), Some((bl, bh))) = (a.bounds(), b.bounds()) else {
                    return Abs::Unknown;
                };
                match op {
                    BinOp::Add => Abs::range(al + bl, ah + bh, int),
                    BinOp::Sub => Abs::range(al - bh, ah - bl, int),
                    BinOp::Mul => mul(al, ah, bl, bh, int),
                    // Integer division truncates; a divisor interval with 0 in it is unknown.
                    BinOp::Div if !int && (bl > 0.0 || bh < 0.0) => {
                        mul(al, ah, 1.0 / bh, 1.0 / bl, false)
                    }
                    _ => Abs::Unknown,
                }
            }
            ExprKind::Builtin(f, args) => {
                let vs: Vec<Abs> = args.iter().map(|x| self.eval(x)).collect();
                let bs: Option<Vec<(f64, f64)>> = vs.iter().map(|v| v.bounds()).collect();
                match (f, bs.as_deref()) {
                    (Builtin::Random, Some([(lo, _), (_, hi)])) => {
                        Abs::range(*lo, hi.max(*lo), int)
                    }
                    (Builtin::Min, Some([(al, ah), (bl, bh)])) => {
                        Abs::range(al.min(*bl), ah.min(*bh), int)
                    }
                    (Builtin::Max, Some([(al, ah), (bl, bh)])) => {
                        Abs::range(al.max(*bl), ah.max(*bh), int)
                    }
                    (Builtin::Clamp, Some([(xl, xh), (ll, _), (_, hh)])) => {
                        Abs::range(xl.max(*ll).min(*hh), xh.min(*hh).max(*ll), int)
                    }
                    (Builtin::Abs, Some([(l, h)])) => {
                        let hi = l.abs().max(h.abs());
                        let lo = if *l <= 0.0 && *h >= 0.0 {
                            0.0
                        } else {
                            l.abs().min(h.abs())
                        };
                        Abs::range(lo, hi, int)
                    }
                    _ => Abs::Unknown,
                }
            }
        }
    }
}

/// An abstract value: exact (computed as the runtime does), an interval of reals, or unknown.
#[derive(Clone, Copy, Debug)]
enum Abs {
    Exact(Value),
    Range { lo: f64, hi: f64 },
    Unknown,
}

impl Abs {
    /// An interval; for an `int`, one that leaves the `i32` range wraps at run time, so it
    /// becomes the whole `i32` range (sound, D-arith).
    fn range(lo: f64, hi: f64, int: bool) -> Abs {
        if lo.is_nan() || hi.is_nan() {
            return Abs::Unknown;
        }
        let (min, max) = (f64::from(i32::MIN), f64::from(i32::MAX));
        if int && (lo < min || hi > max) {
            Abs::Range { lo: min, hi: max }
        } else {
            Abs::Range { lo, hi }
        }
    }
    fn bounds(self) -> Option<(f64, f64)> {
        match self {
            Abs::Exact(Value::Int(i)) => Some((f64::from(i), f64::from(i))),
            Abs::Exact(Value::Num(x)) => Some((f64::from(x), f64::from(x))),
            Abs::Exact(_) | Abs::Unknown => None,
            Abs::Range { lo, hi } => Some((lo, hi)),
        }
    }
}

fn mul(al: f64, ah: f64, bl: f64, bh: f64, int: bool) -> Abs {
    let c = [al * bl, al * bh, ah * bl, ah * bh];
    Abs::range(
        c.iter().copied().fold(f64::INFINITY, f64::min),
        c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        int,
    )
}
