//! Expressions and values as Rust code: literals of every representation type, loads and
//! stores of the stored forms, places, operators and builtins as calls of the copied `sem`
//! functions (so firmware values equal the interpreter's), conversions, and the parenthesis
//! rules that keep the emitted crate free of `unused_parens`.

use super::*;

pub(super) fn f32_lit(x: f32) -> String {
    if x.is_nan() {
        // By its bits: a folded NaN (e.g. `inf - inf`) may carry a sign that `f32::NAN`
        // lacks, and `-x`, `abs` and the trace keep it (D-arith, bit for bit).
        format!("f32::from_bits({:#010x})", x.to_bits())
    } else if x.is_infinite() {
        if x > 0.0 {
            "f32::INFINITY".into()
        } else {
            "f32::NEG_INFINITY".into()
        }
    } else {
        let s = format!("{x:?}");
        let s = if s.contains('.') || s.contains('e') {
            s
        } else {
            format!("{s}.0")
        };
        if x.is_sign_negative() {
            format!("({s}f32)")
        } else {
            format!("{s}f32")
        }
    }
}

pub(super) fn is_f32(t: &Type) -> bool {
    matches!(t, Type::Real | Type::Length | Type::Duration | Type::Angle)
}

/// A literal of a value as the Rust value type of `ty`.
pub(super) fn value_lit(v: &Value, ty: &Type) -> String {
    match (v, ty) {
        (Value::None, _) => "None".into(),
        (_, Type::Option(inner)) => format!("Some({})", value_lit(v, inner)),
        (Value::Bool(b), _) => b.to_string(),
        (Value::Int(i), t) if is_f32(t) => f32_lit(*i as f32),
        (Value::Int(i), _) => format!("{i}i32"),
        (Value::Num(x), Type::Int) => format!("{}i32", *x as i32),
        (Value::Num(x), _) => f32_lit(*x),
        (Value::Pos(x, y), _) => format!("Pos {{ x: {}, y: {} }}", f32_lit(*x), f32_lit(*y)),
        (Value::Pose(x, y, t), _) => {
            format!(
                "Pose {{ x: {}, y: {}, theta: {} }}",
                f32_lit(*x),
                f32_lit(*y),
                f32_lit(*t)
            )
        }
        (Value::Color(c), _) => format!("{c}u8"),
        (Value::Unit, _) => "()".into(),
    }
}

/// A literal of a value in its *stored* form (an `Opt` for options).
pub(super) fn stored_lit(v: &Value, ty: &Type) -> String {
    match ty {
        Type::Option(inner) => match v {
            Value::None => "Opt::ZERO".into(),
            other => format!("Opt {{ some: true, value: {} }}", stored_lit(other, inner)),
        },
        Type::Stack(..) => "Stack::EMPTY".into(),
        _ => value_lit(v, ty),
    }
}

/// Stored form of value-typed code.
pub(super) fn store(code: String, ty: &Type) -> String {
    match ty {
        Type::Option(_) => format!("Opt::from({code})"),
        _ => code,
    }
}

/// Value form of stored code.
pub(super) fn load(code: String, ty: &Type) -> String {
    match ty {
        Type::Option(_) => format!("{code}.get()"),
        _ => code,
    }
}

impl Gen<'_> {
    pub(super) fn place_code(&self, p: Place, s: usize, b: usize) -> String {
        match p {
            Place::Var(v) => format!("self.vars.{}", self.vars[v]),
            Place::Local(l) => {
                let bn = &self.behaviors[s][b];
                format!(
                    "self.{}.{}",
                    bn.locals_field.as_deref().unwrap_or("_"),
                    bn.locals[l]
                )
            }
        }
    }

    pub(super) fn place_ty(&self, p: Place, s: usize, b: usize) -> &Type {
        match p {
            Place::Var(v) => &self.m.vars[v].ty,
            Place::Local(l) => &self.m.states[s].behaviors[b].locals[l].ty,
        }
    }

    /// Rust code for `e`, of the Rust value type of `e.ty` (the representation lowering
    /// decided; conversions are the IR's `Convert` nodes). Every operator and builtin is a
    /// call of the `sem` module, the file the interpreter's evaluator calls too; arguments of
    /// generated calls carry no enclosing parentheses (F-1: `unused_parens`). `(s, b)` is the
    /// behavior whose locals are in scope. Rust evaluates call arguments left to right, as
    /// the interpreter does, so `random` draws after both of its bounds.
    pub(super) fn expr(&self, e: &Expr, s: usize, b: usize) -> String {
        match &e.kind {
            ExprKind::Const(v) => value_lit(v, &e.ty),
            ExprKind::Sensor(i) => load(
                format!("self.sensors.{}", self.hal.sensors[*i]),
                &self.m.platform.sensors[*i].ty,
            ),
            ExprKind::Param(i) => load(
                format!("self.params.{}", self.params[*i]),
                &self.m.params[*i].ty,
            ),
            ExprKind::Var(i) => load(format!("self.vars.{}", self.vars[*i]), &self.m.vars[*i].ty),
            ExprKind::Local(i) => {
                let p = Place::Local(*i);
                load(self.place_code(p, s, b), self.place_ty(p, s, b))
            }
            ExprKind::Tuple(items) => {
                let c: Vec<String> = items
                    .iter()
                    .map(|x| bare(&self.expr(x, s, b)).to_string())
                    .collect();
                match c.as_slice() {
                    [x, y] => format!("Pos {{ x: {x}, y: {y} }}"),
                    [x, y, t] => format!("Pose {{ x: {x}, y: {y}, theta: {t} }}"),
                    _ => "()".into(),
                }
            }
            ExprKind::Field(inner, f) => {
                let f = match f {
                    Field::X => "x",
                    Field::Y => "y",
                    Field::Theta => "theta",
                };
                format!("{}.{f}", self.expr(inner, s, b))
            }
            ExprKind::Convert(c, x) => {
                let code = self.expr(x, s, b);
                match c {
                    Conv::Widen => call("sem::widen", &[code]),
                    Conv::PosOf => call("pos_of", &[code]),
                    Conv::Some => call("Some", &[code]),
                }
            }
            ExprKind::Unary(UnOp::Not, x) => format!("!{}", operand(self.expr(x, s, b))),
            ExprKind::Unary(UnOp::Neg, x) => {
                let f = if x.ty == Type::Int {
                    "sem::i_neg"
                } else {
                    "sem::f_neg"
                };
                call(f, &[self.expr(x, s, b)])
            }
            ExprKind::Binary(op, l, r) => self.binary(*op, l, r, s, b),
            ExprKind::Builtin(f, args) => self.builtin(*f, args, &e.ty, s, b),
            ExprKind::Stack(m, p) => {
                let code = self.place_code(*p, s, b);
                let elem = match self.place_ty(*p, s, b) {
                    Type::Stack(t, _) => (**t).clone(),
                    _ => Type::Error,
                };
                match m {
                    StackMethod::Empty => format!("{code}.empty()"),
                    StackMethod::Full => format!("{code}.full()"),
                    StackMethod::Len => format!("{code}.len()"),
                    StackMethod::Top => load(format!("{code}.top()"), &elem),
                    // push and pop are instructions; as expressions they are not produced.
                    StackMethod::Push | StackMethod::Pop => load(format!("{code}.top()"), &elem),
                }
            }
        }
    }

    pub(super) fn binary(&self, op: BinOp, l: &Expr, r: &Expr, s: usize, b: usize) -> String {
        let lc = self.expr(l, s, b);
        let rc = self.expr(r, s, b);
        let name = match op {
            BinOp::Or => return format!("({lc} || {rc})"),
            BinOp::And => return format!("({lc} && {rc})"),
            BinOp::Eq => "eq",
            BinOp::Ne => "ne",
            BinOp::Lt => "lt",
            BinOp::Le => "le",
            BinOp::Gt => "gt",
            BinOp::Ge => "ge",
            BinOp::Add => "add",
            BinOp::Sub => "sub",
            BinOp::Mul => "mul",
            BinOp::Div => "div",
        };
        // Lowering gave both operands one representation: dispatch on the left one's.
        match &l.ty {
            Type::Int => call(&format!("sem::i_{name}"), &[lc, rc]),
            t if is_f32(t) => call(&format!("sem::f_{name}"), &[lc, rc]),
            // bool, color, pos, pose: structural equality (the derived `PartialEq`).
            _ => {
                let sym = if op == BinOp::Ne { "!=" } else { "==" };
                format!("({lc} {sym} {rc})")
            }
        }
    }

    pub(super) fn builtin(
        &self,
        f: Builtin,
        args: &[Expr],
        ty: &Type,
        s: usize,
        b: usize,
    ) -> String {
        let mut a: Vec<String> = args.iter().map(|x| self.expr(x, s, b)).collect();
        a.resize(3, "0".into());
        let p = if *ty == Type::Int { "i" } else { "f" };
        match f {
            Builtin::Distance => call("distance", &a[..2]),
            Builtin::Bearing => call("bearing", &a[..2]),
            Builtin::Abs => call(&format!("sem::{p}_abs"), &a[..1]),
            Builtin::Min => call(&format!("sem::{p}_min"), &a[..2]),
            Builtin::Max => call(&format!("sem::{p}_max"), &a[..2]),
            Builtin::Clamp => call(&format!("sem::{p}_clamp"), &a[..3]),
            Builtin::Random => {
                a[2] = "hal.random_unit()".into();
                call(&format!("sem::{p}_random"), &a[..3])
            }
        }
    }
}

/// Code of representation `from` as one of `to`, by the conversion table lowering uses
/// (`ir::eval::conversions`): for values that come from the `Hal` (op results) or a stack.
pub(super) fn conv_code(code: String, from: &Type, to: &Type) -> String {
    let mut code = code;
    for c in crate::ir::eval::conversions(from, to) {
        code = match c {
            Conv::Widen => call("sem::widen", &[code]),
            Conv::PosOf => call("pos_of", &[code]),
            Conv::Some => call("Some", &[code]),
        };
    }
    code
}

/// `f(a, b, ...)` with each argument stripped of enclosing parentheses.
pub(super) fn call(f: &str, args: &[String]) -> String {
    let a: Vec<&str> = args.iter().map(|x| bare(x)).collect();
    format!("{f}({})", a.join(", "))
}

/// `code` as the operand of a prefix operator: parenthesized only when it has a space outside
/// brackets (so `!x.full()` and `!sem::f_lt(a, b)` stay bare; rustc warns about needless
/// parentheses, F-1).
pub(super) fn operand(code: String) -> String {
    let mut depth = 0i32;
    let spaced = code.chars().any(|c| {
        match c {
            '(' | '[' | '{' => depth += 1,
            ')' | ']' | '}' => depth -= 1,
            _ => {}
        }
        c == ' ' && depth == 0
    });
    if spaced {
        format!("({code})")
    } else {
        code
    }
}

pub(super) fn paren(code: String) -> String {
    if bare(&code).len() != code.len() {
        code
    } else {
        format!("({code})")
    }
}

/// `code` without parentheses that enclose all of it (for statement positions, where rustc
/// would warn about them).
pub(super) fn bare(code: &str) -> &str {
    let mut c = code;
    while c.starts_with('(') && c.ends_with(')') {
        let mut depth = 0i32;
        let mut closes_at_end = true;
        for (i, ch) in c.char_indices() {
            match ch {
                '(' => depth += 1,
                ')' => {
                    depth -= 1;
                    if depth == 0 && i != c.len() - 1 {
                        closes_at_end = false;
                        break;
                    }
                }
                _ => {}
            }
        }
        if !closes_at_end {
            break;
        }
        c = &c[1..c.len() - 1];
    }
    c
}

pub(super) fn zero_stored(ty: &Type) -> String {
    match ty {
        Type::Option(_) => "Opt::ZERO".into(),
        Type::Stack(..) => "Stack::EMPTY".into(),
        Type::Bool => "false".into(),
        Type::Int => "0".into(),
        Type::Color => "0".into(),
        Type::Pos => "Pos::ZERO".into(),
        Type::Pose => "Pose::ZERO".into(),
        t if is_f32(t) => "0.0".into(),
        _ => "()".into(),
    }
}

/// `n` with `_` between groups of three digits (`10_000`), as the emitted code writes it.
pub(super) fn grouped(n: u32) -> String {
    let d = n.to_string();
    let mut out = String::new();
    for (i, c) in d.chars().enumerate() {
        if i > 0 && (d.len() - i).is_multiple_of(3) {
            out.push('_');
        }
        out.push(c);
    }
    out
}
