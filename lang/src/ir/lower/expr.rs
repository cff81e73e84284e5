//! Expressions: AST expressions to typed IR [`Expr`]s, every representation change an
//! explicit [`ExprKind::Convert`] (D-11), and the places (vars, locals) they read and write.

use super::*;

impl Cx<'_> {
    pub(super) fn place(&self, id: &ast::Ident) -> Option<Place> {
        match self.c.symbol(id)? {
            Symbol::Var(v) => Some(Place::Var(v)),
            Symbol::Local(l) => Some(Place::Local(l)),
            _ => None,
        }
    }

    /// An actuator command's arguments, each as its parameter's declared type (D-11).
    pub(super) fn actuator_args(&self, actuator: ActuatorId, args: &[ast::Expr]) -> Vec<Expr> {
        let params = self
            .actuators
            .get(actuator)
            .map(|a| a.params.as_slice())
            .unwrap_or(&[]);
        args.iter()
            .enumerate()
            .map(|(k, a)| self.expr_as(a, params.get(k).map(|p| &p.1)))
            .collect()
    }

    /// The declared type of a place (`locals`: the behavior being lowered).
    pub(super) fn place_type(&self, place: Place, locals: &[LocalIr]) -> Option<Type> {
        match place {
            Place::Local(l) => locals.get(l).map(|x| x.ty.clone()),
            Place::Var(x) => self.vars.get(x).map(|x| x.ty.clone()),
        }
    }

    pub(super) fn recv_place(&self, e: &ast::Expr) -> Option<Place> {
        match &e.kind {
            ast::ExprKind::Name(id) => self.place(id),
            ast::ExprKind::Paren(x) => self.recv_place(x),
            _ => None,
        }
    }

    /// The IR of an expression, with its representation type decided here (see [`Expr`]):
    /// operands of mixed int/real arithmetic and comparisons, and int arguments of numeric
    /// builtins whose type is real, are widened by an explicit [`Conv::Widen`].
    pub(super) fn expr(&self, e: &ast::Expr) -> Expr {
        use ast::ExprKind as K;
        let ty = self.ty(e);
        let kind = match &e.kind {
            K::Int(i) => ExprKind::Const(Value::Int(*i as i32)),
            K::Real(x) => ExprKind::Const(Value::Num(*x as f32)),
            K::Quantity { value, unit } => {
                ExprKind::Const(Value::Num((*value * unit.to_si()) as f32))
            }
            K::Bool(b) => ExprKind::Const(Value::Bool(*b)),
            K::None => ExprKind::Const(Value::None),
            // Invariant: the checker refuses an unknown color name, and lowering runs only
            // without errors.
            K::Color(c) => match crate::types::color_index(c) {
                Some(i) => ExprKind::Const(Value::Color(i)),
                None => unreachable!("the color `#{c}` of a checked program is unknown"),
            },
            K::Paren(x) => {
                let mut inner = self.expr(x);
                inner.ty = ty;
                return inner;
            }
            K::Tuple(es) => ExprKind::Tuple(es.iter().map(|x| self.expr(x)).collect()),
            K::Name(id) => match self.c.symbol(id) {
                Some(Symbol::Sensor(s)) => ExprKind::Sensor(s),
                Some(Symbol::PlatformParam(_) | Symbol::ProgramParam(_)) => match self.param_of(id)
                {
                    Some(p) => ExprKind::Param(p),
                    None => unreachable!("`{}` resolved to a param just above", id.name),
                },
                Some(Symbol::Var(v)) => ExprKind::Var(v),
                Some(Symbol::Local(l)) => ExprKind::Local(l),
                // Invariant: in a program that checked without errors (the only kind lowered)
                // a name used as a value is a sensor, a param, a var or a local (T-4, E0204,
                // E0208 otherwise).
                other => unreachable!(
                    "the value `{}` of a checked program resolves to {other:?}",
                    id.name
                ),
            },
            K::Field { base, field } => {
                let f = match field.name.as_str() {
                    "x" => Field::X,
                    "y" => Field::Y,
                    _ => Field::Theta,
                };
                ExprKind::Field(Box::new(self.expr(base)), f)
            }
            K::Unary { op, operand } => ExprKind::Unary(
                match op {
                    ast::UnOp::Not => UnOp::Not,
                    ast::UnOp::Neg => UnOp::Neg,
                },
                Box::new(self.expr(operand)),
            ),
            K::Binary { op, lhs, rhs } => {
                let op = binop(*op);
                let (a, b) = (self.expr(lhs), self.expr(rhs));
                let (a, b) = match op {
                    BinOp::And | BinOp::Or => (a, b),
                    // D-arith: an int compared with a real widens.
                    BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => {
                        let (at, bt) = (a.ty.clone(), b.ty.clone());
                        (fit_expr(a, &bt), fit_expr(b, &at))
                    }
                    // D-arith: arithmetic with a real result is f32; an int operand widens
                    // (to a plain real: `length * 2` scales by the number 2).
                    _ if is_f32(&ty) => (fit_expr(a, &Type::Real), fit_expr(b, &Type::Real)),
                    _ => (a, b),
                };
                ExprKind::Binary(op, Box::new(a), Box::new(b))
            }
            K::Call { callee, args } => match self.c.symbol(callee) {
                Some(Symbol::Builtin(b)) => {
                    let args = args.iter().map(|x| self.expr(x));
                    let args = match b {
                        Builtin::Distance | Builtin::Bearing => args.collect(),
                        // T-10: numeric builtins take and give one type; int widens to it.
                        _ => args.map(|a| fit_expr(a, &ty)).collect(),
                    };
                    ExprKind::Builtin(b, args)
                }
                _ => ExprKind::Const(Value::zero(&ty)),
            },
            K::Method { recv, method, .. } => {
                match (self.recv_place(recv), StackMethod::from_name(&method.name)) {
                    (Some(p), Some(m)) => ExprKind::Stack(m, p),
                    _ => ExprKind::Const(Value::zero(&ty)),
                }
            }
        };
        Expr { kind, ty }
    }

    /// The IR of `e` as a value of `want` (an argument, a stored value).
    pub(super) fn expr_as(&self, e: &ast::Expr, want: Option<&Type>) -> Expr {
        let ir = self.expr(e);
        match want {
            Some(t) => fit_expr(ir, t),
            None => ir,
        }
    }
}

pub(super) fn is_f32(t: &Type) -> bool {
    *t == Type::Real || t.is_quantity()
}

/// `e` as a value of type `to`: the conversions of [`super::eval::conversions`] made explicit
/// as [`ExprKind::Convert`] nodes (a constant is converted on the spot, by the same
/// evaluator). Unchanged when the types agree or no conversion applies.
pub(crate) fn fit_expr(e: Expr, to: &Type) -> Expr {
    let mut e = e;
    for &c in super::eval::conversions(&e.ty, to) {
        let ty = match (c, to) {
            (Conv::Widen, Type::Option(inner)) => (**inner).clone(),
            (Conv::Widen, t) => t.clone(),
            (Conv::PosOf, _) => Type::Pos,
            (Conv::Some, t) => t.clone(),
        };
        e = match e.kind {
            ExprKind::Const(v) => Expr::constant(super::eval::convert(c, v), ty),
            kind => Expr {
                kind: ExprKind::Convert(c, Box::new(Expr { kind, ty: e.ty })),
                ty,
            },
        };
    }
    if matches!((&e.ty, to), (Type::NoneLit, Type::Option(_))) {
        e.ty = to.clone();
    }
    e
}

pub(super) fn binop(op: ast::BinOp) -> BinOp {
    match op {
        ast::BinOp::Or => BinOp::Or,
        ast::BinOp::And => BinOp::And,
        ast::BinOp::Eq => BinOp::Eq,
        ast::BinOp::Ne => BinOp::Ne,
        ast::BinOp::Lt => BinOp::Lt,
        ast::BinOp::Le => BinOp::Le,
        ast::BinOp::Gt => BinOp::Gt,
        ast::BinOp::Ge => BinOp::Ge,
        ast::BinOp::Add => BinOp::Add,
        ast::BinOp::Sub => BinOp::Sub,
        ast::BinOp::Mul => BinOp::Mul,
        ast::BinOp::Div => BinOp::Div,
    }
}
