//! Typing of expressions with physical units (rules T-2 to T-12): literals, names, fields,
//! operators, builtins, stack methods, and op/actuator calls (which are effects, allowed only
//! where the IR can hold them: as a statement or as the whole right-hand side of a
//! `let`/assignment, rule T-11). Records the type of every expression and the symbol of every
//! name. Knows the checker's tables, not statements or the IR.

use super::checker::{article, kind_word, Checker, Mode};
use super::{Builtin, StackMethod, Symbol};
use crate::codes::Code;
use crate::diag::{Applicability, Diagnostic};
use crate::syntax::ast::{self, BinOp, ExprKind, UnOp};
use crate::types::{self, Type};

/// Whether a value of type `found` may be used where `expected` is needed (rule T-3): equal
/// types, an int where a real is expected, a pose where a pos is expected (its position), and
/// `none` where any option is expected. `{error}` fits everything so one mistake is one error.
pub fn fits(found: &Type, expected: &Type) -> bool {
    match (found, expected) {
        (Type::Error, _) | (_, Type::Error) => true,
        (Type::Int, Type::Real) | (Type::Pose, Type::Pos) | (Type::NoneLit, Type::Option(_)) => {
            true
        }
        (a, b) => a == b,
    }
}

/// The common numeric type of two operands (int widens to real), if they have one.
fn join(a: &Type, b: &Type) -> Option<Type> {
    match (a, b) {
        (Type::Error, t) | (t, Type::Error) => Some(t.clone()),
        (Type::Int, Type::Real) | (Type::Real, Type::Int) => Some(Type::Real),
        (a, b) if a == b => Some(a.clone()),
        _ => None,
    }
}

fn is_number(t: &Type) -> bool {
    matches!(t, Type::Int | Type::Real)
}

/// The unit suffix a bare number would need to become a quantity of this type.
fn unit_for(t: &Type) -> Option<&'static str> {
    match t {
        Type::Length => Some("m"),
        Type::Duration => Some("s"),
        Type::Angle => Some("deg"),
        _ => None,
    }
}

fn a_ty(t: &Type) -> String {
    let s = t.to_string();
    format!("{} `{s}`", article(&s))
}

impl<'a, 't> Checker<'a, 't> {
    /// Type an expression in which no effect (op, actuator, `push`, `pop`) may appear.
    pub fn expr(&mut self, e: &'a ast::Expr) -> Type {
        self.expr_top(e, false)
    }

    /// Type an expression; `effect_ok` allows the expression itself (not its operands) to be an
    /// op/actuator call or `push`/`pop`.
    pub fn expr_top(&mut self, e: &'a ast::Expr, effect_ok: bool) -> Type {
        let t = self.expr_kind(e, effect_ok);
        self.out.types.insert(e.id, t.clone());
        t
    }

    fn expr_kind(&mut self, e: &'a ast::Expr, effect_ok: bool) -> Type {
        match &e.kind {
            ExprKind::Int(_) => Type::Int,
            ExprKind::Real(_) => Type::Real,
            ExprKind::Quantity { unit, .. } => crate::types::unit_type(*unit),
            ExprKind::Bool(_) => Type::Bool,
            ExprKind::None => Type::NoneLit,
            ExprKind::Color(c) => {
                if types::color_index(c).is_some() {
                    Type::Color
                } else {
                    let mut d = Diagnostic::error(
                        Code::E0204,
                        format!("unknown color `#{c}`"),
                        e.span,
                        "not a color of the palette",
                    );
                    d = match super::suggest::closest(c, types::COLORS.iter().copied()) {
                        Some(s) => d
                            .with_help(format!("did you mean `#{s}`?"))
                            .with_suggestion(
                                e.span,
                                format!("#{s}"),
                                Applicability::MaybeIncorrect,
                            ),
                        None => {
                            d.with_help(format!("the colors are #{}", types::COLORS.join(" #")))
                        }
                    };
                    self.emit(d);
                    Type::Error
                }
            }
            ExprKind::Tuple(items) => self.tuple(e, items),
            ExprKind::Paren(inner) => self.expr(inner),
            ExprKind::Name(id) => self.name(id, false),
            ExprKind::Field { base, field } => self.field(base, field),
            ExprKind::Unary { op, operand } => {
                let t = self.expr(operand);
                match (op, &t) {
                    (_, Type::Error) => Type::Error,
                    (UnOp::Not, Type::Bool) => Type::Bool,
                    (UnOp::Neg, t) if t.is_numeric() => t.clone(),
                    (UnOp::Not, t) => {
                        self.emit(
                            Diagnostic::error(
                                Code::E0206,
                                "mismatched types",
                                operand.span,
                                format!("expected `bool`, found `{t}`"),
                            )
                            .with_help("`not` applies to a bool; compare first, e.g. `x == 0`"),
                        );
                        Type::Error
                    }
                    (UnOp::Neg, t) => {
                        self.emit(
                            Diagnostic::error(
                                Code::E0206,
                                "mismatched types",
                                operand.span,
                                format!("cannot negate {}", a_ty(t)),
                            )
                            .with_help("`-` applies to int, real, length, duration and angle"),
                        );
                        Type::Error
                    }
                }
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let a = self.expr(lhs);
                let b = self.expr(rhs);
                self.binary(e, *op, lhs, rhs, a, b)
            }
            ExprKind::Call { callee, args } => self.call(e, callee, args, effect_ok),
            ExprKind::Method { recv, method, args } => {
                self.method(e, recv, method, args, effect_ok)
            }
        }
    }

    /// Check `found` against `expected`; report E0206/E0207 at `e` when it does not fit.
    pub fn expect(&mut self, found: &Type, expected: &Type, e: &ast::Expr) -> bool {
        if fits(found, expected) {
            return true;
        }
        let d = self.mismatch(found, expected, e);
        self.emit(d);
        false
    }

    pub fn mismatch(&self, found: &Type, expected: &Type, e: &ast::Expr) -> Diagnostic {
        let numeric = found.is_numeric() && expected.is_numeric();
        if numeric {
            let mut d = Diagnostic::error(
                Code::E0207,
                format!(
                    "mismatched units: expected {}, found {}",
                    a_ty(expected),
                    a_ty(found)
                ),
                e.span,
                format!("this is {}", a_ty(found)),
            );
            let lit = match &e.kind {
                ExprKind::Int(v) => Some(v.to_string()),
                ExprKind::Real(v) => Some(v.to_string()),
                _ => None,
            };
            d = match (lit, unit_for(expected), unit_for(found)) {
                // Which unit the programmer meant is a guess: offered, never applied.
                (Some(l), Some(u), _) => d
                    .with_help(format!("add a unit: `{l}{u}`"))
                    .with_suggestion(e.span, format!("{l}{u}"), Applicability::MaybeIncorrect),
                (None, Some(u), None) => d.with_help(format!(
                    "a number has no unit; scale a unit instead, e.g. `x * 1{u}`"
                )),
                (_, None, Some(u)) => {
                    d.with_help(format!("divide by a unit to get a number, e.g. `x / 1{u}`"))
                }
                _ if *found == Type::Real && *expected == Type::Int => {
                    d.with_help("MBL never narrows a real to an int; use an int expression")
                }
                _ => d.with_help(format!(
                    "{} and {} are different dimensions",
                    a_ty(found),
                    a_ty(expected)
                )),
            };
            return d;
        }
        let d = Diagnostic::error(
            Code::E0206,
            "mismatched types",
            e.span,
            format!("expected `{expected}`, found `{found}`"),
        );
        let help = match (found, expected) {
            (Type::Option(inner), t) if fits(inner, t) => {
                "this may be `none`: unwrap it with `if let x = ... { ... }`".to_string()
            }
            (Type::NoneLit, _) => "`none` fits only an `option<T>`".to_string(),
            (Type::Unit, _) => "this call returns no value".to_string(),
            (Type::Pos, Type::Pose) => {
                "a pos has no heading; write a pose `(x, y, theta)`".to_string()
            }
            (t, Type::Option(inner)) if fits(t, inner) => format!(
                "a `{t}` fits `option<{t}>` only as the same type; declare it `option<{t}>`"
            ),
            _ => format!("use an expression of type `{expected}`"),
        };
        d.with_help(help)
    }

    /// A name read as a value (rule T-4); `stack_ok` when it is a stack method's receiver.
    pub fn name(&mut self, id: &'a ast::Ident, stack_ok: bool) -> Type {
        if let Some(li) = self.lookup_local(&id.name) {
            self.out.names.insert(id.span, Symbol::Local(li));
            return self
                .locals
                .get(li)
                .map(|l| l.ty.clone())
                .unwrap_or(Type::Error);
        }
        let Some(sym) = self.globals.get(id.name.as_str()).copied() else {
            if Builtin::from_name(&id.name).is_some() {
                self.emit(
                    Diagnostic::error(
                        Code::E0208,
                        format!("expected a value, found builtin function `{}`", id.name),
                        id.span,
                        "a builtin function",
                    )
                    .with_help(format!("call it: `{}(...)`", id.name)),
                );
                return Type::Error;
            }
            if let Some(&s) = self.states.get(id.name.as_str()) {
                let mut d = Diagnostic::error(
                    Code::E0208,
                    format!("expected a value, found state `{}`", id.name),
                    id.span,
                    "a state",
                )
                .with_help(format!("switch to it with `goto {}`", id.name));
                if let Some(at) = self.state_names.get(s) {
                    d = d.with_label(at.span, "the state is declared here");
                }
                self.emit(d);
                return Type::Error;
            }
            self.undefined(id, "value", &["sensor", "param", "var", "local"]);
            return Type::Error;
        };
        self.out.names.insert(id.span, sym);
        let ty = match sym {
            Symbol::Sensor(i) => self.sensors.get(i).cloned(),
            Symbol::PlatformParam(i) => self.platform_params.get(i).cloned(),
            Symbol::ProgramParam(i) => self.program_params.get(i).cloned(),
            Symbol::Var(i) => self.vars.get(i).cloned(),
            other => {
                let help = match other {
                    Symbol::Device(_) => {
                        "devices hold no value: lock them and use them through ops".to_string()
                    }
                    _ => format!("call it: `{}(...)`", id.name),
                };
                let d = self.wrong_kind(id, other, "a value").with_help(help);
                self.emit(d);
                return Type::Error;
            }
        }
        .unwrap_or(Type::Error);
        if let Mode::Const(rule) = self.mode {
            let bad = match sym {
                Symbol::Sensor(_) | Symbol::Var(_) => Some(format!(
                    "`{}` is {} {}, read at run time",
                    id.name,
                    article(kind_word(sym)),
                    kind_word(sym)
                )),
                Symbol::PlatformParam(i) if i >= rule.platform_params => Some(format!(
                    "param `{}` is not declared before this one",
                    id.name
                )),
                Symbol::ProgramParam(i) if i >= rule.program_params => Some(format!(
                    "param `{}` is not declared before this one",
                    id.name
                )),
                _ => None,
            };
            if let Some(label) = bad {
                self.const_error(id.span, rule.what, label);
            }
        }
        if let Type::Stack(..) = ty {
            if !stack_ok {
                let mut d = Diagnostic::error(
                    Code::E0215,
                    format!("the stack `{}` is not a value", id.name),
                    id.span,
                    "a stack used as a value",
                )
                .with_help(format!(
                    "use its methods: `{0}.top()`, `{0}.pop()`, `{0}.len()`, `{0}.empty()`",
                    id.name
                ));
                if let Some(at) = self.decl.get(&sym) {
                    d = d.with_label(*at, "declared as a stack here");
                }
                self.emit(d);
                return Type::Error;
            }
        }
        ty
    }

    pub fn const_error(&mut self, span: crate::source::Span, what: &str, label: String) {
        self.emit(
            Diagnostic::error(
                Code::E0211,
                format!("{what} must be a constant expression"),
                span,
                label,
            )
            .with_help(
                "use only literals and params here: the compiler evaluates it before the \
                 program runs",
            ),
        );
    }

    fn tuple(&mut self, e: &'a ast::Expr, items: &'a [ast::Expr]) -> Type {
        let tys: Vec<Type> = items.iter().map(|i| self.expr(i)).collect();
        let want: &[Type] = match items.len() {
            2 => &[Type::Length, Type::Length],
            3 => &[Type::Length, Type::Length, Type::Angle],
            n => {
                self.emit(
                    Diagnostic::error(
                        Code::E0206,
                        format!("a tuple of {n} elements has no type"),
                        e.span,
                        "expected `(x, y)` or `(x, y, theta)`",
                    )
                    .with_help("a pos is `(x, y)` (lengths), a pose is `(x, y, theta)`"),
                );
                return Type::Error;
            }
        };
        let mut ok = true;
        for ((item, t), w) in items.iter().zip(&tys).zip(want) {
            ok &= self.expect(t, w, item);
        }
        match (ok, items.len()) {
            (false, _) => Type::Error,
            (true, 2) => Type::Pos,
            _ => Type::Pose,
        }
    }

    fn field(&mut self, base: &'a ast::Expr, field: &'a ast::Ident) -> Type {
        let bt = self.expr(base);
        let t = match (field.name.as_str(), &bt) {
            (_, Type::Error) => return Type::Error,
            ("x" | "y", Type::Pos | Type::Pose) => Type::Length,
            ("theta", Type::Pose) => Type::Angle,
            _ => {
                let help = match &bt {
                    Type::Option(_) => {
                        "this may be `none`: unwrap it first with `if let p = ... { p.x }`"
                            .to_string()
                    }
                    Type::Pos if field.name == "theta" => {
                        "a pos has no heading; only a pose has `.theta`".to_string()
                    }
                    Type::Pos => "a pos has the fields `.x` and `.y`".to_string(),
                    Type::Pose => "a pose has the fields `.x`, `.y` and `.theta`".to_string(),
                    _ => "only pos and pose values have fields".to_string(),
                };
                self.emit(
                    Diagnostic::error(
                        Code::E0214,
                        format!("no field `{}` on type `{bt}`", field.name),
                        field.span,
                        "unknown field",
                    )
                    .with_label(base.span, format!("this is {}", a_ty(&bt)))
                    .with_help(help),
                );
                return Type::Error;
            }
        };
        t
    }

    fn binary(
        &mut self,
        e: &ast::Expr,
        op: BinOp,
        lhs: &ast::Expr,
        rhs: &ast::Expr,
        a: Type,
        b: Type,
    ) -> Type {
        if a == Type::Error || b == Type::Error {
            return match op {
                BinOp::Or | BinOp::And | BinOp::Eq | BinOp::Ne => Type::Bool,
                BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => Type::Bool,
                _ => Type::Error,
            };
        }
        let sym = op.as_str();
        // E0207 with both operands labelled.
        let units = |this: &Self, msg: String, help: String| {
            let _ = this;
            Diagnostic::error(
                Code::E0207,
                msg,
                e.span,
                format!("`{sym}` of {} and {}", a_ty(&a), a_ty(&b)),
            )
            .with_label(lhs.span, format!("this is {}", a_ty(&a)))
            .with_label(rhs.span, format!("this is {}", a_ty(&b)))
            .with_help(help)
        };
        let types = |help: &str| {
            Diagnostic::error(
                Code::E0206,
                format!("`{sym}` cannot be applied to `{a}` and `{b}`"),
                e.span,
                "mismatched types",
            )
            .with_label(lhs.span, format!("this is {}", a_ty(&a)))
            .with_label(rhs.span, format!("this is {}", a_ty(&b)))
            .with_help(help.to_string())
        };
        match op {
            BinOp::Or | BinOp::And => {
                if a == Type::Bool && b == Type::Bool {
                    return Type::Bool;
                }
                let d = types("`and` and `or` combine bools");
                self.emit(d);
                Type::Bool
            }
            BinOp::Eq | BinOp::Ne => {
                let same = join(&a, &b).is_some_and(|t| {
                    t.is_numeric() || matches!(t, Type::Bool | Type::Color | Type::Pos | Type::Pose)
                });
                if !same {
                    let d = if a.is_numeric() && b.is_numeric() {
                        units(
                            self,
                            "mismatched units in a comparison".into(),
                            "compare quantities of one dimension".into(),
                        )
                    } else {
                        types("`==` and `!=` compare two values of one type: numbers, quantities, bool, color, pos or pose")
                    };
                    self.emit(d);
                }
                Type::Bool
            }
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => {
                match join(&a, &b) {
                    Some(t) if t.is_numeric() => {}
                    _ if a.is_numeric() && b.is_numeric() => {
                        let help = match (unit_for(&a), unit_for(&b)) {
                            (Some(_), None)
                                if matches!(rhs.kind, ExprKind::Int(_) | ExprKind::Real(_)) =>
                            {
                                format!(
                                    "add a unit to the number: `{}{}`",
                                    self_snip(rhs),
                                    unit_for(&a).unwrap_or("")
                                )
                            }
                            (None, Some(u))
                                if matches!(lhs.kind, ExprKind::Int(_) | ExprKind::Real(_)) =>
                            {
                                format!("add a unit to the number: `{}{u}`", self_snip(lhs))
                            }
                            _ => "compare quantities of one dimension".to_string(),
                        };
                        let d = units(self, "mismatched units in a comparison".into(), help);
                        self.emit(d);
                    }
                    _ => {
                        let d = types("`<` `<=` `>` `>=` order numbers and quantities");
                        self.emit(d);
                    }
                }
                Type::Bool
            }
            BinOp::Add | BinOp::Sub => {
                if let Some(t) = join(&a, &b) {
                    if t.is_numeric() {
                        return t;
                    }
                }
                if a.is_numeric() && b.is_numeric() {
                    let verb = if op == BinOp::Add { "add" } else { "subtract" };
                    let help = match (unit_for(&a), unit_for(&b)) {
                        (Some(u), None) | (None, Some(u)) => format!(
                            "a bare number has no unit: write the number with a unit, e.g. `1{u}`"
                        ),
                        _ => "only quantities of one dimension add: length to length, duration to duration, angle to angle".to_string(),
                    };
                    let d = units(
                        self,
                        format!(
                            "mismatched units: cannot {verb} {} and {}",
                            a_ty(&a),
                            a_ty(&b)
                        ),
                        help,
                    );
                    self.emit(d);
                } else {
                    let d = types("`+` and `-` apply to numbers and quantities; positions have no arithmetic, use their `.x` and `.y`");
                    self.emit(d);
                }
                Type::Error
            }
            BinOp::Mul => {
                if !(a.is_numeric() && b.is_numeric()) {
                    let d = types("`*` applies to numbers and quantities");
                    self.emit(d);
                    return Type::Error;
                }
                match (is_number(&a), is_number(&b)) {
                    (true, true) => join(&a, &b).unwrap_or(Type::Real),
                    (false, true) => a,
                    (true, false) => b,
                    (false, false) => {
                        let d = units(
                            self,
                            format!(
                                "mismatched units: {} times {} has no type in MBL",
                                a_ty(&a),
                                a_ty(&b)
                            ),
                            "scale a quantity by a number (int or real) instead".into(),
                        );
                        self.emit(d);
                        Type::Error
                    }
                }
            }
            BinOp::Div => {
                if !(a.is_numeric() && b.is_numeric()) {
                    let d = types("`/` applies to numbers and quantities");
                    self.emit(d);
                    return Type::Error;
                }
                match (is_number(&a), is_number(&b)) {
                    (true, true) => join(&a, &b).unwrap_or(Type::Real),
                    (false, true) => a,
                    _ if a == b => Type::Real,
                    (true, false) => {
                        let d = units(
                            self,
                            format!("mismatched units: a number divided by {} has no type in MBL", a_ty(&b)),
                            format!("divide a quantity by a quantity of the same dimension to get a real, e.g. `x / 1{}`", unit_for(&b).unwrap_or("")),
                        );
                        self.emit(d);
                        Type::Error
                    }
                    (false, false) => {
                        let speed = a == Type::Length && b == Type::Duration;
                        let help = if speed {
                            "speeds are not a type in MBL: command the tracks with `drive(left, right)` power and a duration".to_string()
                        } else {
                            "dividing two quantities of one dimension gives a real; these differ"
                                .to_string()
                        };
                        let d = units(
                            self,
                            format!(
                                "mismatched units: {} divided by {} has no type in MBL",
                                a_ty(&a),
                                a_ty(&b)
                            ),
                            help,
                        );
                        self.emit(d);
                        Type::Error
                    }
                }
            }
        }
    }

    fn call(
        &mut self,
        e: &'a ast::Expr,
        callee: &'a ast::Ident,
        args: &'a [ast::Expr],
        effect_ok: bool,
    ) -> Type {
        match self.globals.get(callee.name.as_str()).copied() {
            Some(sym @ Symbol::Actuator(i)) => {
                self.out.names.insert(callee.span, sym);
                self.effect(e, callee, "actuator", effect_ok);
                let want = self.actuators.get(i).cloned().unwrap_or_default();
                self.args(e, callee, sym, args, &want);
                Type::Unit
            }
            Some(sym @ Symbol::Op(i)) => {
                self.out.names.insert(callee.span, sym);
                self.effect(e, callee, "op", effect_ok);
                let sig = self.ops.get(i).cloned();
                let want = sig.as_ref().map(|s| s.params.clone()).unwrap_or_default();
                self.args(e, callee, sym, args, &want);
                sig.and_then(|s| s.ret).unwrap_or(Type::Unit)
            }
            Some(other) => {
                let d = self
                    .wrong_kind(callee, other, "a function")
                    .with_help("only actuators, ops and builtins can be called");
                self.emit(d);
                for a in args {
                    self.expr(a);
                }
                Type::Error
            }
            None => match Builtin::from_name(&callee.name) {
                Some(b) => {
                    self.out.names.insert(callee.span, Symbol::Builtin(b));
                    self.builtin(e, callee, b, args)
                }
                None => {
                    for a in args {
                        self.expr(a);
                    }
                    self.undefined(callee, "function", &["actuator", "op", "builtin function"]);
                    Type::Error
                }
            },
        }
    }

    /// E0210 / E0211 for an effect where none may be.
    fn effect(&mut self, e: &ast::Expr, callee: &ast::Ident, kind: &str, effect_ok: bool) {
        if let Mode::Const(rule) = self.mode {
            self.const_error(
                e.span,
                rule.what,
                format!("calls {kind} `{}` at run time", callee.name),
            );
            return;
        }
        if effect_ok {
            return;
        }
        let help = if kind == "actuator" {
            format!(
                "command the actuator on its own line: `{}(...)`",
                callee.name
            )
        } else {
            format!(
                "call it on its own line and keep the result: `let r = {}(...)`, then use `r`",
                callee.name
            )
        };
        self.emit(
            Diagnostic::error(
                Code::E0210,
                format!("{kind} `{}` is called inside an expression", callee.name),
                e.span,
                format!(
                    "{} {kind} call takes time and acts on the robot",
                    article(kind)
                ),
            )
            .with_help(help),
        );
    }

    /// Arity (E0209) and argument types of a call.
    fn args(
        &mut self,
        e: &ast::Expr,
        callee: &ast::Ident,
        sym: Symbol,
        args: &'a [ast::Expr],
        want: &[Type],
    ) {
        if args.len() != want.len() {
            let mut d = Diagnostic::error(
                Code::E0209,
                format!(
                    "{} `{}` takes {} argument{}, but {} {} given",
                    kind_word(sym),
                    callee.name,
                    want.len(),
                    if want.len() == 1 { "" } else { "s" },
                    args.len(),
                    if args.len() == 1 { "was" } else { "were" }
                ),
                e.span,
                format!(
                    "expected {} argument{}",
                    want.len(),
                    if want.len() == 1 { "" } else { "s" }
                ),
            );
            if let Some(at) = self.decl.get(&sym) {
                d = d.with_label(*at, "declared here");
            }
            let sig: Vec<String> = want.iter().map(|t| t.to_string()).collect();
            self.emit(d.with_help(format!("call it as `{}({})`", callee.name, sig.join(", "))));
        }
        for (i, a) in args.iter().enumerate() {
            let t = self.expr(a);
            if let Some(w) = want.get(i) {
                self.expect(&t, w, a);
            }
        }
    }

    fn builtin(
        &mut self,
        e: &'a ast::Expr,
        callee: &ast::Ident,
        b: Builtin,
        args: &'a [ast::Expr],
    ) -> Type {
        let tys: Vec<Type> = args.iter().map(|a| self.expr(a)).collect();
        let (arity, sig) = match b {
            Builtin::Distance => (2, "distance(a: pos | pose, b: pos | pose) -> length"),
            Builtin::Bearing => (2, "bearing(from: pose, to: pos) -> angle"),
            Builtin::Abs => (1, "abs(x) -> the type of x"),
            Builtin::Min | Builtin::Max => {
                (2, "min(a, b) / max(a, b): a and b of one numeric type")
            }
            Builtin::Random => (2, "random(lo, hi): lo and hi of one numeric type"),
            Builtin::Clamp => (3, "clamp(x, lo, hi): all of one numeric type"),
        };
        if args.len() != arity {
            self.emit(
                Diagnostic::error(
                    Code::E0209,
                    format!(
                        "`{}` takes {arity} argument{}, but {} {} given",
                        callee.name,
                        if arity == 1 { "" } else { "s" },
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                    e.span,
                    format!(
                        "expected {arity} argument{}",
                        if arity == 1 { "" } else { "s" }
                    ),
                )
                .with_help(format!("`{sig}`")),
            );
            return Type::Error;
        }
        if let (Builtin::Random, Mode::Const(rule)) = (b, self.mode) {
            self.const_error(
                e.span,
                rule.what,
                "draws a random number at run time".into(),
            );
        }
        let place = |t: &Type| matches!(t, Type::Pos | Type::Pose | Type::Error);
        match b {
            Builtin::Distance | Builtin::Bearing => {
                for (i, (a, t)) in args.iter().zip(&tys).enumerate() {
                    let ok = if b == Builtin::Bearing && i == 0 {
                        matches!(t, Type::Pose | Type::Error)
                    } else {
                        place(t)
                    };
                    if !ok {
                        let want = if b == Builtin::Bearing && i == 0 {
                            "pose"
                        } else {
                            "pos` or `pose"
                        };
                        let help = if b == Builtin::Bearing && i == 0 && *t == Type::Pos {
                            "a bearing is relative to a heading: pass a pose".to_string()
                        } else if matches!(t, Type::Option(_)) {
                            "this may be `none`: unwrap it with `if let`".to_string()
                        } else {
                            format!("`{sig}`")
                        };
                        self.emit(
                            Diagnostic::error(
                                Code::E0206,
                                "mismatched types",
                                a.span,
                                format!("expected `{want}`, found `{t}`"),
                            )
                            .with_help(help),
                        );
                    }
                }
                if b == Builtin::Distance {
                    Type::Length
                } else {
                    Type::Angle
                }
            }
            _ => {
                let mut acc = Type::Error;
                for (a, t) in args.iter().zip(&tys) {
                    if !t.is_numeric() && *t != Type::Error {
                        self.emit(
                            Diagnostic::error(
                                Code::E0206,
                                "mismatched types",
                                a.span,
                                format!("expected a number or a quantity, found `{t}`"),
                            )
                            .with_help(format!("`{sig}`")),
                        );
                        return Type::Error;
                    }
                }
                for (a, t) in args.iter().zip(&tys) {
                    match join(&acc, t) {
                        Some(j) => acc = j,
                        None => {
                            let d = self.mismatch(t, &acc, a).with_help(format!(
                                "the arguments of `{}` must have one type: `{sig}`",
                                callee.name
                            ));
                            self.emit(d);
                            return Type::Error;
                        }
                    }
                }
                acc
            }
        }
    }

    fn method(
        &mut self,
        e: &'a ast::Expr,
        recv: &'a ast::Expr,
        method: &'a ast::Ident,
        args: &'a [ast::Expr],
        effect_ok: bool,
    ) -> Type {
        let rt = match &recv.kind {
            ExprKind::Name(id) => {
                let t = self.name(id, true);
                self.out.types.insert(recv.id, t.clone());
                t
            }
            _ => self.expr(recv),
        };
        let (elem, _) = match &rt {
            Type::Error => {
                for a in args {
                    self.expr(a);
                }
                return Type::Error;
            }
            Type::Stack(el, n) => ((**el).clone(), *n),
            other => {
                self.emit(
                    Diagnostic::error(
                        Code::E0214,
                        format!("no method `{}` on type `{other}`", method.name),
                        method.span,
                        "unknown method",
                    )
                    .with_label(recv.span, format!("this is {}", a_ty(other)))
                    .with_help(
                        "only stacks have methods: empty() full() len() top() push(x) pop()",
                    ),
                );
                for a in args {
                    self.expr(a);
                }
                return Type::Error;
            }
        };
        let Some(m) = StackMethod::from_name(&method.name) else {
            let names = ["empty", "full", "len", "top", "push", "pop"];
            let help = match super::suggest::closest(&method.name, names) {
                Some(s) => format!("did you mean `{s}`?"),
                None => "a stack has the methods empty() full() len() top() push(x) pop()".into(),
            };
            self.emit(
                Diagnostic::error(
                    Code::E0214,
                    format!("no method `{}` on type `{rt}`", method.name),
                    method.span,
                    "unknown method",
                )
                .with_help(help),
            );
            for a in args {
                self.expr(a);
            }
            return Type::Error;
        };
        self.out.names.insert(method.span, Symbol::StackMethod(m));
        let want: Vec<Type> = if m == StackMethod::Push {
            vec![elem.clone()]
        } else {
            vec![]
        };
        if matches!(m, StackMethod::Push | StackMethod::Pop) {
            let is_const = matches!(self.mode, Mode::Const(_));
            if !effect_ok && !is_const {
                self.emit(
                    Diagnostic::error(
                        Code::E0210,
                        format!("`{}` changes the stack inside an expression", method.name),
                        e.span,
                        "a stack update",
                    )
                    .with_help(if m == StackMethod::Pop {
                        "pop on its own line, or as the whole right-hand side: `let p = s.pop()`"
                    } else {
                        "push on its own line: `s.push(x)`"
                    }),
                );
            }
        }
        if args.len() != want.len() {
            self.emit(
                Diagnostic::error(
                    Code::E0209,
                    format!(
                        "`{}` takes {} argument{}, but {} {} given",
                        method.name,
                        want.len(),
                        if want.len() == 1 { "" } else { "s" },
                        args.len(),
                        if args.len() == 1 { "was" } else { "were" }
                    ),
                    e.span,
                    format!(
                        "expected {} argument{}",
                        want.len(),
                        if want.len() == 1 { "" } else { "s" }
                    ),
                )
                .with_help(if m == StackMethod::Push {
                    "`s.push(x)` takes the element to push".to_string()
                } else {
                    format!("`s.{}()` takes no arguments", method.name)
                }),
            );
        }
        for (i, a) in args.iter().enumerate() {
            let t = self.expr(a);
            if let Some(w) = want.get(i) {
                self.expect(&t, w, a);
            }
        }
        match m {
            StackMethod::Empty | StackMethod::Full => Type::Bool,
            StackMethod::Len => Type::Int,
            StackMethod::Top | StackMethod::Pop => elem,
            StackMethod::Push => Type::Unit,
        }
    }
}

/// The literal text of a number expression, for help messages.
fn self_snip(e: &ast::Expr) -> String {
    match &e.kind {
        ExprKind::Int(v) => v.to_string(),
        ExprKind::Real(v) => v.to_string(),
        _ => "x".to_string(),
    }
}
