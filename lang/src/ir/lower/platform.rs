//! The platform interface and params as lowering sees them: sensors, actuators, devices and
//! ops by index, param defaults folded to values, op `takes` and device `restore` folded to
//! ms once the params are final, the module's tick (rule H-tick) and the interval evaluation
//! that folds them (only param-dependent expressions have one).

use super::*;

/// A value interval `[lo, hi]` for folding `takes`, `restore` and `deadline` into ms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Iv {
    lo: f64,
    hi: f64,
}

impl Iv {
    pub(super) fn pt(x: f64) -> Iv {
        Iv { lo: x, hi: x }
    }
    pub(super) fn mul(self, o: Iv) -> Iv {
        let c = [
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ];
        Iv {
            lo: c.iter().copied().fold(f64::INFINITY, f64::min),
            hi: c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

impl<'a> Cx<'a> {
    pub(super) fn platform(&mut self) {
        let p = &self.c.platform;
        for m in &p.members {
            match m {
                ast::PlatformMember::Sensor(s) => self.sensors.push(SensorIr {
                    name: s.name.name.clone(),
                    ty: self.resolve_type(&s.ty),
                    span: s.span,
                }),
                ast::PlatformMember::Actuator(a) => self.actuators.push(ActuatorIr {
                    name: a.name.name.clone(),
                    params: self.formals(&a.params),
                    span: a.span,
                }),
                ast::PlatformMember::Device(d) => {
                    self.devices.push(DeviceIr {
                        name: d.name.name.clone(),
                        stateful: d.stateful,
                        restore_ms: 0,
                        span: d.span,
                    });
                    self.device_decls.push(d);
                }
                ast::PlatformMember::Param(d) => self.param_decls.push(d),
                ast::PlatformMember::Op(o) => {
                    let mut devices = Vec::new();
                    let mut actuators = Vec::new();
                    for u in &o.uses {
                        match self.c.symbol(u) {
                            Some(Symbol::Device(i)) => devices.push(i),
                            Some(Symbol::Actuator(i)) => actuators.push(i),
                            _ => {}
                        }
                    }
                    devices.sort_unstable();
                    devices.dedup();
                    actuators.sort_unstable();
                    actuators.dedup();
                    self.ops.push(OpIr {
                        name: o.name.name.clone(),
                        params: self.formals(&o.params),
                        ret: o.ret.as_ref().map(|t| self.resolve_type(t)),
                        devices,
                        actuators,
                        takes_ms: 0,
                        atomic: o.atomic,
                        span: o.span,
                    });
                    self.op_decls.push(o);
                }
            }
        }
        self.n_platform_params = self.param_decls.len();
        if let Some(prog) = &self.c.program {
            for m in &prog.members {
                if let ast::ProgramMember::Param(d) = m {
                    self.param_decls.push(d);
                }
            }
        }
    }

    /// Param defaults, in order (a default may use earlier params).
    pub(super) fn params(&mut self) {
        for (i, d) in self.param_decls.clone().into_iter().enumerate() {
            let ty = self.resolve_type(&d.ty);
            self.note_folded(&d.default);
            let value = self.const_value(&d.default, &ty);
            self.params.push(ParamIr {
                name: d.name.name.clone(),
                ty,
                value,
                origin: if i < self.n_platform_params {
                    ParamOrigin::Platform
                } else {
                    ParamOrigin::Program
                },
                span: d.span,
            });
        }
    }

    /// `takes` and `restore`, once the param values are final.
    pub(super) fn finish_platform(&mut self) {
        for (i, o) in self.op_decls.clone().into_iter().enumerate() {
            if let Some(t) = &o.takes {
                self.note_folded(t);
                let ms = self.duration_ms(t);
                self.ops[i].takes_ms = bound_to_u32(ms);
            }
        }
        for (i, d) in self.device_decls.clone().into_iter().enumerate() {
            if let Some(r) = &d.restore {
                self.note_folded(r);
                let ms = self.duration_ms(r);
                self.devices[i].restore_ms = bound_to_u32(ms);
            }
        }
    }

    /// The module's tick (rule H-time): `--set tick=V`, else a `duration` param named `tick`
    /// (which counts as used: it is folded into every duration), else 100 ms.
    pub(super) fn tick(&mut self) {
        if let Some(p) = self
            .params
            .iter()
            .position(|p| p.name == timing::TICK_PARAM && p.ty == Type::Duration)
        {
            if !self.folded.contains(&p) {
                self.folded.push(p);
            }
        }
        self.tick_ms = match self.tick_set {
            Some(v) => secs_to_ms(v.as_f32()).max(1),
            None => timing::tick_ms(&self.params),
        };
    }

    pub(super) fn clock(&self) -> timing::Clock<'_> {
        timing::Clock {
            tick_ms: self.tick_ms,
            params: &self.params,
            ops: &self.ops,
            devices: &self.devices,
        }
    }

    pub(super) fn note_folded(&mut self, e: &ast::Expr) {
        let mut ids = Vec::new();
        self.params_in(e, &mut ids);
        for p in ids {
            if !self.folded.contains(&p) {
                self.folded.push(p);
            }
        }
    }

    pub(super) fn params_in(&self, e: &ast::Expr, out: &mut Vec<ParamId>) {
        use ast::ExprKind as K;
        match &e.kind {
            K::Name(id) => {
                if let Some(p) = self.param_of(id) {
                    out.push(p);
                }
            }
            K::Tuple(es) => es.iter().for_each(|x| self.params_in(x, out)),
            K::Call { args, .. } => args.iter().for_each(|x| self.params_in(x, out)),
            K::Method { recv, args, .. } => {
                self.params_in(recv, out);
                args.iter().for_each(|x| self.params_in(x, out));
            }
            K::Paren(x) | K::Field { base: x, .. } | K::Unary { operand: x, .. } => {
                self.params_in(x, out)
            }
            K::Binary { lhs, rhs, .. } => {
                self.params_in(lhs, out);
                self.params_in(rhs, out);
            }
            _ => {}
        }
    }

    pub(super) fn param_of(&self, id: &ast::Ident) -> Option<ParamId> {
        match self.c.symbol(id)? {
            Symbol::PlatformParam(i) => Some(i),
            Symbol::ProgramParam(j) => Some(self.n_platform_params + j),
            _ => None,
        }
    }

    // ----- constant and interval evaluation -------------------------------------------------

    /// The value of a constant expression (param values known) as type `ty`: the expression
    /// lowered like any other, then evaluated by the one evaluator (`ir::eval`), so a folded
    /// param or var initializer means what the same expression means at run time.
    pub(super) fn const_value(&self, e: &ast::Expr, ty: &Type) -> Value {
        let ir = fit_expr(self.expr(e), ty);
        super::eval::fold(&ir, &self.params).unwrap_or_else(|| Value::zero(ty))
    }

    /// Interval of a numeric expression in SI units; `None` when it depends on sensors, vars or
    /// locals.
    pub(super) fn interval(&self, e: &ast::Expr) -> Option<Iv> {
        use ast::ExprKind as K;
        match &e.kind {
            K::Int(i) => Some(Iv::pt(*i as f64)),
            K::Real(x) => Some(Iv::pt(*x)),
            K::Quantity { value, unit } => Some(Iv::pt(*value * unit.to_si())),
            K::Paren(x) => self.interval(x),
            K::Name(id) => {
                let p = self.param_of(id)?;
                Some(Iv::pt(f64::from(self.params.get(p)?.value.as_f32())))
            }
            K::Unary {
                op: ast::UnOp::Neg,
                operand,
            } => {
                let v = self.interval(operand)?;
                Some(Iv {
                    lo: -v.hi,
                    hi: -v.lo,
                })
            }
            K::Binary { op, lhs, rhs } => {
                let (a, b) = (self.interval(lhs)?, self.interval(rhs)?);
                match op {
                    ast::BinOp::Add => Some(Iv {
                        lo: a.lo + b.lo,
                        hi: a.hi + b.hi,
                    }),
                    ast::BinOp::Sub => Some(Iv {
                        lo: a.lo - b.hi,
                        hi: a.hi - b.lo,
                    }),
                    ast::BinOp::Mul => Some(a.mul(b)),
                    ast::BinOp::Div if b.lo > 0.0 || b.hi < 0.0 => Some(a.mul(Iv {
                        lo: 1.0 / b.hi,
                        hi: 1.0 / b.lo,
                    })),
                    _ => None,
                }
            }
            K::Call { callee, args } => {
                let vs: Vec<Iv> = args
                    .iter()
                    .map(|x| self.interval(x))
                    .collect::<Option<_>>()?;
                match (self.c.symbol(callee)?, vs.as_slice()) {
                    (Symbol::Builtin(Builtin::Random), [lo, hi]) => Some(Iv {
                        lo: lo.lo,
                        hi: hi.hi,
                    }),
                    (Symbol::Builtin(Builtin::Min), [a, b]) => Some(Iv {
                        lo: a.lo.min(b.lo),
                        hi: a.hi.min(b.hi),
                    }),
                    (Symbol::Builtin(Builtin::Max), [a, b]) => Some(Iv {
                        lo: a.lo.max(b.lo),
                        hi: a.hi.max(b.hi),
                    }),
                    (Symbol::Builtin(Builtin::Abs), [a]) => {
                        let hi = a.lo.abs().max(a.hi.abs());
                        let lo = if a.lo <= 0.0 && a.hi >= 0.0 {
                            0.0
                        } else {
                            a.lo.abs().min(a.hi.abs())
                        };
                        Some(Iv { lo, hi })
                    }
                    (Symbol::Builtin(Builtin::Clamp), [x, lo, hi]) => Some(Iv {
                        lo: x.lo.max(lo.lo).min(hi.hi),
                        hi: x.hi.min(hi.hi).max(lo.lo),
                    }),
                    _ => None,
                }
            }
            _ => None,
        }
    }

    /// Worst-case duration of a duration expression, in ms (`ir::secs_to_ms` of the upper end).
    pub(super) fn duration_ms(&self, e: &ast::Expr) -> Bound {
        match self.interval(e) {
            Some(iv) if iv.hi.is_finite() => Bound::Ms(u64::from(secs_to_ms(iv.hi as f32))),
            _ => Bound::Unbounded,
        }
    }
}

pub(super) fn bound_to_u32(b: Bound) -> u32 {
    match b {
        Bound::Ms(ms) => ms.min(u64::from(u32::MAX)) as u32,
        Bound::Unbounded => u32::MAX,
    }
}
