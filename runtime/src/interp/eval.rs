//! Expression evaluation for the interpreter (rules D-arith, D-builtin, D-random).
//!
//! Owns only the interpreter's environment for `mindart_lang::ir::eval`: where sensors
//! (the tick's snapshot), params (the module), vars, locals and stacks (the robot's storage)
//! and random draws (the port) come from, and argument lists evaluated into the value run.
//! What an expression *means* is not here: it is the one evaluator in `mindart_lang::ir::eval`
//! over the primitives in `mindart_lang::sem`, which lowering's constant folder and the
//! emitted firmware share. `eval` is generic over the port, so the evaluator is
//! monomorphized into the tick (no dynamic dispatch, no allocation).

use super::Interp;
use crate::port::RobotPort;
use mindart_lang::check::StackMethod;
use mindart_lang::ir::eval::{self, Env};
use mindart_lang::ir::{Expr, LocalId, ParamId, Place, SensorId, Value, VarId};

/// One behavior's view of the robot while it evaluates an expression.
struct RobotEnv<'a, 'm, P> {
    it: &'a Interp<'m>,
    bi: usize,
    port: &'a mut P,
}

impl<P: RobotPort> Env for RobotEnv<'_, '_, P> {
    fn sensor(&self, s: SensorId) -> Value {
        let it = self.it;
        it.vals[..it.shape.n_sens]
            .get(s)
            .copied()
            .unwrap_or(Value::Unit)
    }
    fn param(&self, p: ParamId) -> Value {
        self.it.m.params.get(p).map_or(Value::Unit, |p| p.value)
    }
    fn var(&self, v: VarId) -> Value {
        let (var, s) = self.it.slot(Place::Var(v), self.bi);
        self.it.read_slot(var, s)
    }
    fn local(&self, l: LocalId) -> Value {
        let (var, s) = self.it.slot(Place::Local(l), self.bi);
        self.it.read_slot(var, s)
    }
    fn stack(&self, m: StackMethod, p: Place) -> Value {
        self.it.stack_method(m, p, self.bi)
    }
    fn random_unit(&mut self) -> f32 {
        self.port.random_unit()
    }
}

impl Interp<'_> {
    /// The value of `e` for behavior `bi` (its locals are in scope).
    pub(super) fn eval(&self, e: &Expr, bi: usize, port: &mut impl RobotPort) -> Value {
        eval::eval(e, &mut RobotEnv { it: self, bi, port })
    }

    /// Evaluates `args` (already of their parameters' types: lowering converted them, D-11)
    /// into `vals[base..]`, returning how many were stored. The run at `base` holds the
    /// platform's largest arity, which the checker guarantees no call exceeds; extra
    /// arguments are still evaluated (for their random draws) but not stored.
    pub(super) fn eval_args(
        &mut self,
        args: &[Expr],
        base: usize,
        bi: usize,
        port: &mut impl RobotPort,
    ) -> usize {
        let room = self.room_at(base);
        let mut n = 0;
        for (k, a) in args.iter().enumerate() {
            let v = self.eval(a, bi, port);
            if k < room {
                self.vals[base + k] = v;
                n = k + 1;
            }
        }
        n
    }
}
