//! The one evaluator of IR expressions (rules D-arith, D-builtin, D-random): what an
//! [`Expr`] means, given where its names' values come from.
//!
//! Owns the walk over [`ExprKind`]: evaluation order (left to right; `and`/`or`
//! short-circuit; `random` draws after both bounds), and the dispatch of each operator and
//! builtin to its primitive in [`crate::sem`] by the operands' representation (which
//! lowering made uniform, see [`Expr`]). Two environments use it: lowering's constant
//! folder (params only, [`fold`]) and the interpreter (sensors, vars, locals, stacks, the
//! robot's random stream), each monomorphized, so folding a constant and running it agree by
//! construction. The emitted firmware calls the same `sem` primitives from generated code.

use super::{
    BinOp, Conv, Expr, ExprKind, Field, LocalId, ParamId, Place, SensorId, UnOp, Value, VarId,
};
use crate::check::{Builtin, StackMethod};
use crate::sem;
use crate::types::Type;

/// Where an expression's names get their values.
pub trait Env {
    fn sensor(&self, s: SensorId) -> Value;
    fn param(&self, p: ParamId) -> Value;
    fn var(&self, v: VarId) -> Value;
    fn local(&self, l: LocalId) -> Value;
    /// `empty full len top` of the stack at `p`.
    fn stack(&self, m: StackMethod, p: Place) -> Value;
    /// A draw in `[0, 1)` from the robot's random stream (rule D-random).
    fn random_unit(&mut self) -> f32;
}

// Representation views. Lowering guarantees the shape; a hand-built module that breaks the
// invariant gets a neutral value, never a panic.
fn int(v: Value) -> i32 {
    match v {
        Value::Int(i) => i,
        _ => 0,
    }
}
fn num(v: Value) -> f32 {
    match v {
        Value::Num(x) => x,
        _ => 0.0,
    }
}
fn xy(v: Value) -> (f32, f32) {
    match v {
        Value::Pos(x, y) | Value::Pose(x, y, _) => (x, y),
        _ => (0.0, 0.0),
    }
}

/// The value of `e` in `env`.
pub fn eval<E: Env + ?Sized>(e: &Expr, env: &mut E) -> Value {
    match &e.kind {
        ExprKind::Const(v) => *v,
        ExprKind::Sensor(i) => env.sensor(*i),
        ExprKind::Param(i) => env.param(*i),
        ExprKind::Var(i) => env.var(*i),
        ExprKind::Local(i) => env.local(*i),
        ExprKind::Tuple(items) => match items.as_slice() {
            [x, y] => {
                let x = num(eval(x, env));
                Value::Pos(x, num(eval(y, env)))
            }
            [x, y, t] => {
                let x = num(eval(x, env));
                let y = num(eval(y, env));
                Value::Pose(x, y, num(eval(t, env)))
            }
            _ => Value::Unit,
        },
        ExprKind::Field(inner, f) => match (eval(inner, env), f) {
            (Value::Pos(x, _) | Value::Pose(x, _, _), Field::X) => Value::Num(x),
            (Value::Pos(_, y) | Value::Pose(_, y, _), Field::Y) => Value::Num(y),
            (Value::Pose(_, _, t), Field::Theta) => Value::Num(t),
            _ => Value::Num(0.0),
        },
        ExprKind::Convert(c, inner) => convert(*c, eval(inner, env)),
        ExprKind::Unary(UnOp::Not, x) => Value::Bool(!eval(x, env).as_bool()),
        ExprKind::Unary(UnOp::Neg, x) => match eval(x, env) {
            Value::Int(i) => Value::Int(sem::i_neg(i)),
            v => Value::Num(sem::f_neg(num(v))),
        },
        ExprKind::Binary(BinOp::And, a, b) => {
            Value::Bool(eval(a, env).as_bool() && eval(b, env).as_bool())
        }
        ExprKind::Binary(BinOp::Or, a, b) => {
            Value::Bool(eval(a, env).as_bool() || eval(b, env).as_bool())
        }
        ExprKind::Binary(op, a, b) => {
            let x = eval(a, env);
            let y = eval(b, env);
            binary(*op, x, y)
        }
        ExprKind::Builtin(f, args) => {
            let mut v = [Value::Unit; 3];
            for (slot, a) in v.iter_mut().zip(args) {
                *slot = eval(a, env);
            }
            let u = if *f == Builtin::Random {
                env.random_unit()
            } else {
                0.0
            };
            builtin(*f, v, u)
        }
        ExprKind::Stack(m, p) => env.stack(*m, *p),
    }
}

/// A conversion on a value (the meaning of [`ExprKind::Convert`]).
pub fn convert(c: Conv, v: Value) -> Value {
    match (c, v) {
        (Conv::Widen, Value::Int(i)) => Value::Num(sem::widen(i)),
        (Conv::PosOf, Value::Pose(x, y, _)) => Value::Pos(x, y),
        // An option is `none` or its value: `Some` changes nothing at run time.
        _ => v,
    }
}

/// The conversions, outermost last, that make a value of representation `from` one of `to`
/// (rule T-3: int to real, pose to pos, a value to an option); empty when none is needed.
/// Lowering applies them to expressions; the interpreter to op results and popped values
/// stored in a place (the firmware's typed stores do the same), so both follow one table.
pub fn conversions(from: &Type, to: &Type) -> &'static [Conv] {
    let f32_ty = |t: &Type| *t == Type::Real || t.is_quantity();
    match (from, to) {
        (Type::Int, t) if f32_ty(t) => &[Conv::Widen],
        (Type::Pose, Type::Pos) => &[Conv::PosOf],
        (Type::Option(_) | Type::NoneLit, _) => &[],
        (Type::Error | Type::Unit, _) => &[],
        (f, Type::Option(inner)) => match conversions(f, inner) {
            [] if f == &**inner => &[Conv::Some],
            [Conv::Widen] => &[Conv::Widen, Conv::Some],
            [Conv::PosOf] => &[Conv::PosOf, Conv::Some],
            _ => &[],
        },
        _ => &[],
    }
}

/// A binary operator other than `and`/`or` on two evaluated operands of one representation.
pub fn binary(op: BinOp, x: Value, y: Value) -> Value {
    match (x, y) {
        (Value::Int(a), Value::Int(b)) => match op {
            BinOp::Add => Value::Int(sem::i_add(a, b)),
            BinOp::Sub => Value::Int(sem::i_sub(a, b)),
            BinOp::Mul => Value::Int(sem::i_mul(a, b)),
            BinOp::Div => Value::Int(sem::i_div(a, b)),
            BinOp::Eq => Value::Bool(sem::i_eq(a, b)),
            BinOp::Ne => Value::Bool(sem::i_ne(a, b)),
            BinOp::Lt => Value::Bool(sem::i_lt(a, b)),
            BinOp::Le => Value::Bool(sem::i_le(a, b)),
            BinOp::Gt => Value::Bool(sem::i_gt(a, b)),
            BinOp::Ge => Value::Bool(sem::i_ge(a, b)),
            BinOp::And | BinOp::Or => Value::Bool(false),
        },
        (Value::Num(a), Value::Num(b)) => match op {
            BinOp::Add => Value::Num(sem::f_add(a, b)),
            BinOp::Sub => Value::Num(sem::f_sub(a, b)),
            BinOp::Mul => Value::Num(sem::f_mul(a, b)),
            BinOp::Div => Value::Num(sem::f_div(a, b)),
            BinOp::Eq => Value::Bool(sem::f_eq(a, b)),
            BinOp::Ne => Value::Bool(sem::f_ne(a, b)),
            BinOp::Lt => Value::Bool(sem::f_lt(a, b)),
            BinOp::Le => Value::Bool(sem::f_le(a, b)),
            BinOp::Gt => Value::Bool(sem::f_gt(a, b)),
            BinOp::Ge => Value::Bool(sem::f_ge(a, b)),
            BinOp::And | BinOp::Or => Value::Bool(false),
        },
        // bool, color, pos, pose: structural equality (f32 equality per component).
        _ => match op {
            BinOp::Eq => Value::Bool(x == y),
            BinOp::Ne => Value::Bool(x != y),
            _ => Value::Unit,
        },
    }
}

/// A builtin on its evaluated arguments; `u` is the draw for `random` (ignored otherwise).
pub fn builtin(f: Builtin, [a, b, c]: [Value; 3], u: f32) -> Value {
    match (f, a) {
        (Builtin::Distance, _) => {
            let ((ax, ay), (bx, by)) = (xy(a), xy(b));
            Value::Num(sem::distance(ax, ay, bx, by))
        }
        (Builtin::Bearing, _) => {
            let (x, y, t) = match a {
                Value::Pose(x, y, t) => (x, y, t),
                _ => (0.0, 0.0, 0.0),
            };
            let (tx, ty) = xy(b);
            Value::Num(sem::bearing(x, y, t, tx, ty))
        }
        (Builtin::Abs, Value::Int(i)) => Value::Int(sem::i_abs(i)),
        (Builtin::Abs, v) => Value::Num(sem::f_abs(num(v))),
        (Builtin::Min, Value::Int(i)) => Value::Int(sem::i_min(i, int(b))),
        (Builtin::Min, v) => Value::Num(sem::f_min(num(v), num(b))),
        (Builtin::Max, Value::Int(i)) => Value::Int(sem::i_max(i, int(b))),
        (Builtin::Max, v) => Value::Num(sem::f_max(num(v), num(b))),
        (Builtin::Clamp, Value::Int(i)) => Value::Int(sem::i_clamp(i, int(b), int(c))),
        (Builtin::Clamp, v) => Value::Num(sem::f_clamp(num(v), num(b), num(c))),
        (Builtin::Random, Value::Int(i)) => Value::Int(sem::i_random(i, int(b), u)),
        (Builtin::Random, v) => Value::Num(sem::f_random(num(v), num(b), u)),
    }
}

/// The environment of constant folding: params have their values; anything else is not a
/// constant, and evaluating it marks the result as not folded.
pub struct ParamEnv<'a> {
    pub params: &'a [super::ParamIr],
    /// Set when the expression read something other than a param (or drew a random number).
    pub not_constant: bool,
}

impl Env for ParamEnv<'_> {
    fn sensor(&self, _: SensorId) -> Value {
        Value::Unit
    }
    fn param(&self, p: ParamId) -> Value {
        self.params.get(p).map_or(Value::Unit, |p| p.value)
    }
    fn var(&self, _: VarId) -> Value {
        Value::Unit
    }
    fn local(&self, _: LocalId) -> Value {
        Value::Unit
    }
    fn stack(&self, _: StackMethod, _: Place) -> Value {
        Value::Unit
    }
    fn random_unit(&mut self) -> f32 {
        self.not_constant = true;
        0.0
    }
}

/// Constant folding: the value of `e` with the given param values, or `None` when `e`
/// reads a sensor, var, local or stack, or draws a random number.
pub fn fold(e: &Expr, params: &[super::ParamIr]) -> Option<Value> {
    if !is_constant(e) {
        return None;
    }
    let mut env = ParamEnv {
        params,
        not_constant: false,
    };
    let v = eval(e, &mut env);
    (!env.not_constant).then_some(v)
}

/// Whether `e` reads only constants and params (and draws nothing).
pub fn is_constant(e: &Expr) -> bool {
    match &e.kind {
        ExprKind::Const(_) | ExprKind::Param(_) => true,
        ExprKind::Sensor(_) | ExprKind::Var(_) | ExprKind::Local(_) | ExprKind::Stack(..) => false,
        ExprKind::Builtin(Builtin::Random, _) => false,
        ExprKind::Tuple(es) | ExprKind::Builtin(_, es) => es.iter().all(is_constant),
        ExprKind::Field(x, _) | ExprKind::Unary(_, x) | ExprKind::Convert(_, x) => is_constant(x),
        ExprKind::Binary(_, a, b) => is_constant(a) && is_constant(b),
    }
}
