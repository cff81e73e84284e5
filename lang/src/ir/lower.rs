//! Lowering: a [`CheckedProgram`] (AST + the checker's tables) to the one [`Module`] the
//! analysis, the interpreter and the emitter read. Also applies `--set name=value` overrides
//! (codes E0601-E0603).
//!
//! Owns: flattening statements to resumable code, the per-pc lock sets, critical sections,
//! worst-case durations (composed per statement from the timing model of `ir::timing`, rules
//! H-time and H-wcet), the module's tick (H-tick) and the per-state ceilings (H-ceiling). Must not know the analysis' hazards, the runtime or Rust
//! code generation; it trusts the checker (names resolve, types fit) but never panics when a
//! table entry is missing: it falls back to a neutral value.

use super::*;
use crate::check::{CheckedProgram, Symbol};
use crate::diag::Diagnostic;
use crate::source::SourceMap;
use crate::syntax::ast;

/// Lower a checked program. `overrides`: `name=value` from `--set`, checked against the
/// param's type (literal constants only). Errors E0601 (unknown param), E0602 (wrong type),
/// E0603 (not `name=value` with a literal value), spanned in a synthetic file
/// `<command line>` added to `sources`.
pub fn lower(
    checked: &CheckedProgram,
    sources: &mut SourceMap,
    overrides: &[String],
) -> Result<Module, Vec<Diagnostic>> {
    let mut cx = Cx::new(checked);
    cx.platform();
    cx.params();
    if !overrides.is_empty() {
        cx.apply_overrides(sources, overrides)?;
    }
    cx.finish_platform();
    cx.tick();
    cx.program();
    Ok(cx.module())
}

/// A value interval `[lo, hi]` for folding `takes`, `restore` and `deadline` into ms.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Iv {
    lo: f64,
    hi: f64,
}

impl Iv {
    fn pt(x: f64) -> Iv {
        Iv { lo: x, hi: x }
    }
    fn mul(self, o: Iv) -> Iv {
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

/// The worst case of a statement: the longest run that falls through to the next statement,
/// and the longest that leaves by `goto` (`None`: no such path).
#[derive(Clone, Copy, Debug)]
struct W {
    fall: Option<Bound>,
    exit: Option<Bound>,
}

impl W {
    const ZERO: W = W {
        fall: Some(Bound::ZERO),
        exit: None,
    };
    fn cost(b: Bound) -> W {
        W {
            fall: Some(b),
            exit: None,
        }
    }
    fn then(self, o: W) -> W {
        let fall = match (self.fall, o.fall) {
            (Some(a), Some(b)) => Some(a.add(b)),
            _ => None,
        };
        let via = match (self.fall, o.exit) {
            (Some(a), Some(b)) => Some(a.add(b)),
            _ => None,
        };
        W {
            fall,
            exit: omax(self.exit, via),
        }
    }
    fn or(self, o: W) -> W {
        W {
            fall: omax(self.fall, o.fall),
            exit: omax(self.exit, o.exit),
        }
    }
    /// Either way out; `Unbounded` when there is none (the code never ends).
    fn total(self) -> Bound {
        omax(self.fall, self.exit).unwrap_or(Bound::Unbounded)
    }
}

fn omax(a: Option<Bound>, b: Option<Bound>) -> Option<Bound> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, None) => a,
        (None, b) => b,
    }
}

struct Cx<'a> {
    c: &'a CheckedProgram,
    sensors: Vec<SensorIr>,
    actuators: Vec<ActuatorIr>,
    devices: Vec<DeviceIr>,
    device_decls: Vec<&'a ast::DeviceDecl>,
    ops: Vec<OpIr>,
    op_decls: Vec<&'a ast::OpDecl>,
    params: Vec<ParamIr>,
    param_decls: Vec<&'a ast::ParamDecl>,
    n_platform_params: usize,
    vars: Vec<VarIr>,
    resources: Vec<ResourceIr>,
    states: Vec<StateIr>,
    initial: StateId,
    folded: Vec<ParamId>,
    /// `--set tick=V` when the module declares no `tick` param (rule H-time).
    tick_set: Option<Value>,
    tick_ms: u32,
}

impl<'a> Cx<'a> {
    fn new(c: &'a CheckedProgram) -> Self {
        Cx {
            c,
            sensors: Vec::new(),
            actuators: Vec::new(),
            devices: Vec::new(),
            device_decls: Vec::new(),
            ops: Vec::new(),
            op_decls: Vec::new(),
            params: Vec::new(),
            param_decls: Vec::new(),
            n_platform_params: 0,
            vars: Vec::new(),
            resources: Vec::new(),
            states: Vec::new(),
            initial: 0,
            folded: Vec::new(),
            tick_set: None,
            tick_ms: timing::DEFAULT_TICK_MS,
        }
    }

    fn ty(&self, e: &ast::Expr) -> Type {
        self.c.type_of(e).clone()
    }

    fn resolve_type(&self, t: &ast::TypeExpr) -> Type {
        match &t.kind {
            ast::TypeExprKind::Named(id) => Type::from_name(&id.name).unwrap_or(Type::Error),
            ast::TypeExprKind::Option(inner) => Type::Option(Box::new(self.resolve_type(inner))),
            ast::TypeExprKind::Stack { elem, capacity, .. } => {
                Type::Stack(Box::new(self.resolve_type(elem)), *capacity)
            }
        }
    }

    fn formals(&self, ps: &[ast::FormalParam]) -> Vec<(String, Type)> {
        ps.iter()
            .map(|p| (p.name.name.clone(), self.resolve_type(&p.ty)))
            .collect()
    }

    fn platform(&mut self) {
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
    fn params(&mut self) {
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
    fn finish_platform(&mut self) {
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
    fn tick(&mut self) {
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

    fn clock(&self) -> timing::Clock<'_> {
        timing::Clock {
            tick_ms: self.tick_ms,
            params: &self.params,
            ops: &self.ops,
            devices: &self.devices,
        }
    }

    fn note_folded(&mut self, e: &ast::Expr) {
        let mut ids = Vec::new();
        self.params_in(e, &mut ids);
        for p in ids {
            if !self.folded.contains(&p) {
                self.folded.push(p);
            }
        }
    }

    fn params_in(&self, e: &ast::Expr, out: &mut Vec<ParamId>) {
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

    fn param_of(&self, id: &ast::Ident) -> Option<ParamId> {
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
    fn const_value(&self, e: &ast::Expr, ty: &Type) -> Value {
        let ir = fit_expr(self.expr(e), ty);
        super::eval::fold(&ir, &self.params).unwrap_or_else(|| Value::zero(ty))
    }

    /// Interval of a numeric expression in SI units; `None` when it depends on sensors, vars or
    /// locals.
    fn interval(&self, e: &ast::Expr) -> Option<Iv> {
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
    fn duration_ms(&self, e: &ast::Expr) -> Bound {
        match self.interval(e) {
            Some(iv) if iv.hi.is_finite() => Bound::Ms(u64::from(secs_to_ms(iv.hi as f32))),
            _ => Bound::Unbounded,
        }
    }

    // ----- `--set` -------------------------------------------------------------------------

    fn apply_overrides(
        &mut self,
        sources: &mut SourceMap,
        overrides: &[String],
    ) -> Result<(), Vec<Diagnostic>> {
        let text = overrides.join(" ");
        let file = sources.add("<command line>", text.clone());
        let mut errs = Vec::new();
        let mut at = 0usize;
        for o in overrides {
            let whole = Span::new(file, at, at + o.len());
            let start = at;
            at += o.len() + 1;
            let Some((name, value)) = o.split_once('=') else {
                errs.push(
                    Diagnostic::error(
                        "E0603",
                        format!("`--set {o}` is not `name=value`"),
                        whole,
                        "expected `name=value`",
                    )
                    .with_help("write e.g. `--set localize_time=18s`"),
                );
                continue;
            };
            let name_t = name.trim();
            let nstart = start + (name.len() - name.trim_start().len());
            let name_span = Span::new(file, nstart, nstart + name_t.len());
            let vstart = start + name.len() + 1;
            let value_span = Span::new(file, vstart, vstart + value.len());
            let pid = self.params.iter().position(|p| p.name == name_t);
            if pid.is_none() && name_t != timing::TICK_PARAM {
                let mut d = Diagnostic::error(
                    "E0601",
                    format!("`--set`: no param named `{name_t}`"),
                    name_span,
                    "unknown param",
                );
                if let Some(s) = crate::check::suggest::closest(
                    name_t,
                    self.params.iter().map(|p| p.name.as_str()),
                ) {
                    d = d.with_help(format!("did you mean `{s}`?"));
                } else {
                    let all: Vec<&str> = self.params.iter().map(|p| p.name.as_str()).collect();
                    d = d.with_help(format!("the params are: {}", all.join(", ")));
                }
                errs.push(d);
                continue;
            }
            // `tick` is reserved (rule H-time): a duration even when no param declares it.
            let ty = pid.map_or(Type::Duration, |p| self.params[p].ty.clone());
            let padded = format!("{}{value}", " ".repeat(vstart));
            let mut next_id = 0u32;
            let parsed = crate::syntax::parser::parse_expr(&padded, file, &mut next_id)
                .map_err(|ds| {
                    ds.first()
                        .map_or_else(|| "it does not parse".to_string(), |d| d.message.clone())
                })
                .and_then(|e| literal(&e));
            match parsed {
                Err(why) => errs.push(
                    Diagnostic::error(
                        "E0603",
                        format!("`--set {name_t}`: the value is not a literal constant ({why})"),
                        value_span,
                        format!("expected {} {ty} literal", article(&ty)),
                    )
                    .with_help(format!("write a literal, e.g. `{name_t}={}`", example(&ty))),
                ),
                Ok((v, found)) => match (fit(v, &found, &ty), pid) {
                    (Some(v), Some(pid)) => self.params[pid].value = v,
                    (Some(v), None) => self.tick_set = Some(v),
                    (None, _) => {
                        let mut d = Diagnostic::error(
                            "E0602",
                            format!("`--set {name_t}`: expected {ty}, found {found}"),
                            value_span,
                            format!("this is {} {found}", article(&found)),
                        );
                        if let Some(pid) = pid {
                            d = d.with_label(
                                self.params[pid].span,
                                format!("`{name_t}` is declared {ty} here"),
                            );
                        }
                        errs.push(d.with_help(format!("write e.g. `{name_t}={}`", example(&ty))));
                    }
                },
            }
        }
        if errs.is_empty() {
            Ok(())
        } else {
            Err(errs)
        }
    }

    // ----- program -------------------------------------------------------------------------

    fn program(&mut self) {
        let Some(prog) = &self.c.program else {
            self.resources = (0..self.devices.len())
                .map(|d| ResourceIr {
                    device: d,
                    protocol: ast::Protocol::None,
                    span: None,
                })
                .collect();
            return;
        };
        self.resources = (0..self.devices.len())
            .map(|d| ResourceIr {
                device: d,
                protocol: ast::Protocol::None,
                span: None,
            })
            .collect();
        let mut state_decls = Vec::new();
        for m in &prog.members {
            match m {
                ast::ProgramMember::Var(v) => {
                    let ty = self.resolve_type(&v.ty);
                    let init = match &v.init {
                        Some(e) => {
                            self.note_folded(e);
                            self.const_value(e, &ty)
                        }
                        None => Value::zero(&ty),
                    };
                    self.vars.push(VarIr {
                        name: v.name.name.clone(),
                        ty,
                        init,
                        span: v.span,
                    });
                }
                ast::ProgramMember::Resource(r) => {
                    if let Some(Symbol::Device(d)) = self.c.symbol(&r.device) {
                        if let Some(slot) = self.resources.get_mut(d) {
                            slot.protocol = r.protocol;
                            slot.span = Some(r.span);
                        }
                    }
                }
                ast::ProgramMember::State(s) => state_decls.push(s),
                ast::ProgramMember::Param(_) => {}
            }
        }
        for (sid, s) in state_decls.iter().enumerate() {
            if s.initial {
                self.initial = sid;
            }
            let mut behaviors = Vec::new();
            for (bid, b) in s.behaviors.iter().enumerate() {
                behaviors.push(self.behavior(sid, bid, b));
            }
            let mut st = StateIr {
                name: s.name.name.clone(),
                initial: s.initial,
                behaviors,
                ceilings: Vec::new(),
                span: s.span,
            };
            st.ceilings = vec![None; self.devices.len()];
            for b in &st.behaviors {
                for &d in &b.devices_locked {
                    if let Some(c) = st.ceilings.get_mut(d) {
                        *c = Some(c.map_or(b.priority, |p: u32| p.max(b.priority)));
                    }
                }
            }
            self.states.push(st);
        }
    }

    fn behavior(&mut self, sid: usize, bid: usize, b: &'a ast::Behavior) -> BehaviorIr {
        let locals: Vec<LocalIr> = self
            .c
            .behaviors
            .get(&(sid, bid))
            .map(|cb| {
                cb.locals
                    .iter()
                    .map(|l| LocalIr {
                        name: l.name.clone(),
                        ty: l.ty.clone(),
                    })
                    .collect()
            })
            .unwrap_or_default();
        let trigger = match b.trigger.as_ref().map(|t| &t.kind) {
            Some(ast::TriggerKind::When(e)) => Trigger::When(self.expr(e)),
            Some(ast::TriggerKind::Every { period, when }) => Trigger::Every {
                period: self.expr(period),
                when: when.as_ref().map(|w| self.expr(w)),
            },
            Some(ast::TriggerKind::Always) | None => Trigger::Always,
        };
        let deadline_ms = b.deadline.as_ref().map(|d| {
            self.note_folded(d);
            bound_to_u32(self.duration_ms(d))
        });
        let preserves: Vec<DeviceId> = b
            .preserves
            .iter()
            .filter_map(|p| match self.c.symbol(p) {
                Some(Symbol::Device(d)) => Some(d),
                _ => None,
            })
            .collect();
        let mut f = Fn {
            cx: self,
            locals,
            code: Vec::new(),
            spans: Vec::new(),
            held: Vec::new(),
            cur_held: Vec::new(),
            sections: Vec::new(),
            repeats: 0,
        };
        let w = f.block(&b.body);
        f.emit(
            Instr::End,
            Span::new(
                b.body.span.file,
                b.body.span.end as usize,
                b.body.span.end as usize,
            ),
        );
        let Fn {
            locals,
            code,
            spans,
            held,
            mut sections,
            ..
        } = f;
        sections.sort_by_key(|s| s.start);
        let mut devices_used = Vec::new();
        let mut actuators_used = Vec::new();
        for ins in &code {
            match ins {
                Instr::Call { op, .. } => {
                    if let Some(o) = self.ops.get(*op) {
                        devices_used.extend(o.devices.iter().copied());
                        actuators_used.extend(o.actuators.iter().copied());
                    }
                }
                Instr::Command { actuator, .. } | Instr::CommandFor { actuator, .. } => {
                    actuators_used.push(*actuator)
                }
                _ => {}
            }
        }
        devices_used.sort_unstable();
        devices_used.dedup();
        actuators_used.sort_unstable();
        actuators_used.dedup();
        let mut devices_locked: Vec<DeviceId> = sections
            .iter()
            .flat_map(|s| s.resources.iter().copied())
            .collect();
        devices_locked.sort_unstable();
        devices_locked.dedup();
        BehaviorIr {
            name: b.name.name.clone(),
            priority: b.priority,
            trigger,
            deadline_ms,
            preserves,
            locals,
            code,
            spans,
            held,
            sections,
            devices_used,
            devices_locked,
            actuators_used,
            wcet: w.total(),
            span: b.span,
            name_span: b.name.span,
            priority_span: b.priority_span,
            deadline_span: b.deadline.as_ref().map(|d| d.span),
        }
    }

    // ----- expressions ---------------------------------------------------------------------

    fn place(&self, id: &ast::Ident) -> Option<Place> {
        match self.c.symbol(id)? {
            Symbol::Var(v) => Some(Place::Var(v)),
            Symbol::Local(l) => Some(Place::Local(l)),
            _ => None,
        }
    }

    /// An actuator command's arguments, each as its parameter's declared type (D-11).
    fn actuator_args(&self, actuator: ActuatorId, args: &[ast::Expr]) -> Vec<Expr> {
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
    fn place_type(&self, place: Place, locals: &[LocalIr]) -> Option<Type> {
        match place {
            Place::Local(l) => locals.get(l).map(|x| x.ty.clone()),
            Place::Var(x) => self.vars.get(x).map(|x| x.ty.clone()),
        }
    }

    fn recv_place(&self, e: &ast::Expr) -> Option<Place> {
        match &e.kind {
            ast::ExprKind::Name(id) => self.place(id),
            ast::ExprKind::Paren(x) => self.recv_place(x),
            _ => None,
        }
    }

    /// The IR of an expression, with its representation type decided here (see [`Expr`]):
    /// operands of mixed int/real arithmetic and comparisons, and int arguments of numeric
    /// builtins whose type is real, are widened by an explicit [`Conv::Widen`].
    fn expr(&self, e: &ast::Expr) -> Expr {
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
            K::Color(c) => ExprKind::Const(Value::Color(crate::types::color_index(c).unwrap_or(0))),
            K::Paren(x) => {
                let mut inner = self.expr(x);
                inner.ty = ty;
                return inner;
            }
            K::Tuple(es) => ExprKind::Tuple(es.iter().map(|x| self.expr(x)).collect()),
            K::Name(id) => match self.c.symbol(id) {
                Some(Symbol::Sensor(s)) => ExprKind::Sensor(s),
                Some(Symbol::PlatformParam(_) | Symbol::ProgramParam(_)) => {
                    ExprKind::Param(self.param_of(id).unwrap_or(0))
                }
                Some(Symbol::Var(v)) => ExprKind::Var(v),
                Some(Symbol::Local(l)) => ExprKind::Local(l),
                _ => ExprKind::Const(Value::zero(&ty)),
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
    fn expr_as(&self, e: &ast::Expr, want: Option<&Type>) -> Expr {
        let ir = self.expr(e);
        match want {
            Some(t) => fit_expr(ir, t),
            None => ir,
        }
    }
}

fn is_f32(t: &Type) -> bool {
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

/// Lowering of one behavior's body.
struct Fn<'c, 'a> {
    cx: &'c mut Cx<'a>,
    locals: Vec<LocalIr>,
    code: Vec<Instr>,
    spans: Vec<Span>,
    held: Vec<Vec<DeviceId>>,
    cur_held: Vec<DeviceId>,
    sections: Vec<CriticalSection>,
    repeats: usize,
}

impl Fn<'_, '_> {
    fn emit(&mut self, i: Instr, span: Span) -> Pc {
        self.code.push(i);
        self.spans.push(span);
        self.held.push(self.cur_held.clone());
        self.code.len() - 1
    }
    fn pc(&self) -> Pc {
        self.code.len()
    }
    /// The worst case of the instruction at `pc` (rule H-time), as a cost.
    fn cost(&self, pc: Pc) -> W {
        W::cost(self.ticks(pc))
    }
    fn ticks(&self, pc: Pc) -> Bound {
        let clock = self.cx.clock();
        match self.code.get(pc) {
            Some(i) => clock.bound(clock.instr(i).ticks),
            None => Bound::ZERO,
        }
    }
    fn patch(&mut self, at: Pc, to: Pc) {
        match self.code.get_mut(at) {
            Some(Instr::Jump { target }) => *target = to,
            Some(Instr::Branch { els, .. }) => *els = to,
            Some(Instr::BranchSome { none, .. }) => *none = to,
            _ => {}
        }
    }

    fn block(&mut self, b: &ast::Block) -> W {
        let mut w = W::ZERO;
        for s in &b.stmts {
            w = w.then(self.stmt(s));
        }
        w
    }

    fn op_call(
        &mut self,
        callee: &ast::Ident,
        args: &[ast::Expr],
        dest: Option<Place>,
        span: Span,
    ) -> Option<W> {
        let cx = &*self.cx;
        match cx.c.symbol(callee)? {
            Symbol::Op(op) => {
                let params = cx.ops.get(op).map(|o| o.params.as_slice()).unwrap_or(&[]);
                let args = args
                    .iter()
                    .enumerate()
                    .map(|(k, a)| cx.expr_as(a, params.get(k).map(|p| &p.1)))
                    .collect();
                let pc = self.emit(Instr::Call { op, args, dest }, span);
                Some(self.cost(pc))
            }
            Symbol::Actuator(actuator) if dest.is_none() => {
                let args = cx.actuator_args(actuator, args);
                self.emit(Instr::Command { actuator, args }, span);
                Some(W::ZERO)
            }
            _ => None,
        }
    }

    /// `place = value`, where value may be an op call or a `pop`.
    fn assign(&mut self, place: Option<Place>, value: &ast::Expr, span: Span) -> W {
        let Some(place) = place else { return W::ZERO };
        match &value.kind {
            ast::ExprKind::Call { callee, args } => {
                if let Some(w) = self.op_call(callee, args, Some(place), value.span) {
                    return w;
                }
            }
            ast::ExprKind::Method { recv, method, .. } if method.name == "pop" => {
                if let Some(stack) = self.cx.recv_place(recv) {
                    self.emit(
                        Instr::Pop {
                            stack,
                            dest: Some(place),
                        },
                        span,
                    );
                    return W::ZERO;
                }
            }
            _ => {}
        }
        // D-11: the value takes the place's declared representation (an int stored in a real
        // place widens, a pose stored in a pos keeps its position).
        let pty = match place {
            Place::Local(l) => self.locals.get(l).map(|x| x.ty.clone()),
            Place::Var(x) => self.cx.vars.get(x).map(|x| x.ty.clone()),
        };
        let v = self.cx.expr_as(value, pty.as_ref());
        self.emit(Instr::Assign { place, value: v }, span);
        W::ZERO
    }

    fn stmt(&mut self, s: &ast::Stmt) -> W {
        use ast::StmtKind as S;
        let span = s.span;
        match &s.kind {
            S::Let { name, value, .. } => {
                let place = self.cx.place(name);
                self.assign(place, value, span)
            }
            S::Assign { target, value } => {
                let place = self.cx.place(target);
                self.assign(place, value, span)
            }
            S::Expr(e) => match &e.kind {
                ast::ExprKind::Call { callee, args } => {
                    self.op_call(callee, args, None, e.span).unwrap_or(W::ZERO)
                }
                ast::ExprKind::Method { recv, method, args } => {
                    let Some(stack) = self.cx.recv_place(recv) else {
                        return W::ZERO;
                    };
                    match method.name.as_str() {
                        "push" => {
                            if let Some(a) = args.first() {
                                let elem = match self.cx.place_type(stack, &self.locals) {
                                    Some(Type::Stack(t, _)) => Some(*t),
                                    _ => None,
                                };
                                let value = self.cx.expr_as(a, elem.as_ref());
                                self.emit(Instr::Push { stack, value }, span);
                            }
                        }
                        "pop" => {
                            self.emit(Instr::Pop { stack, dest: None }, span);
                        }
                        _ => {}
                    }
                    W::ZERO
                }
                _ => W::ZERO,
            },
            S::For { call, duration } => {
                let at = self.pc();
                if let ast::ExprKind::Call { callee, args } = &call.kind {
                    if let Some(Symbol::Actuator(actuator)) = self.cx.c.symbol(callee) {
                        let args = self.cx.actuator_args(actuator, args);
                        let duration = self.cx.expr(duration);
                        self.emit(
                            Instr::CommandFor {
                                actuator,
                                args,
                                duration,
                            },
                            span,
                        );
                    }
                }
                if at < self.pc() {
                    self.cost(at)
                } else {
                    W::ZERO
                }
            }
            S::Wait(e) => {
                let duration = self.cx.expr(e);
                let pc = self.emit(Instr::Wait { duration }, span);
                self.cost(pc)
            }
            S::WaitUntil(e) => {
                let cond = self.cx.expr(e);
                let pc = self.emit(Instr::WaitUntil { cond }, span);
                self.cost(pc)
            }
            S::If { cond, then, els } => {
                let cond = self.cx.expr(cond);
                let at = self.pc();
                self.emit(
                    Instr::Branch {
                        cond,
                        then: at + 1,
                        els: at + 1,
                    },
                    span,
                );
                self.arms(at, then, els.as_deref(), span)
            }
            S::IfLet {
                name,
                value,
                then,
                els,
            } => {
                let value = self.cx.expr(value);
                let bind = match self.cx.c.symbol(name) {
                    Some(Symbol::Local(l)) => l,
                    _ => 0,
                };
                let at = self.pc();
                self.emit(
                    Instr::BranchSome {
                        value,
                        bind,
                        some: at + 1,
                        none: at + 1,
                    },
                    span,
                );
                self.arms(at, then, els.as_deref(), span)
            }
            S::Loop(b) => {
                let start = self.pc();
                let w = self.block(b);
                self.emit(Instr::Yield { target: start }, span);
                // Only a `goto` leaves a loop, after any number of iterations.
                W {
                    fall: None,
                    exit: w.exit.map(|_| Bound::Unbounded),
                }
            }
            S::Repeat { count, body } => {
                let counter = self.locals.len();
                self.repeats += 1;
                self.locals.push(LocalIr {
                    name: format!("repeat#{}", self.repeats),
                    ty: Type::Int,
                });
                let c = Place::Local(counter);
                let cval = self.cx.expr(count);
                // The counter is the count as the runtime computes it (D-arith, rule H-time).
                let n = self.cx.clock().repeat_count(&cval);
                self.emit(
                    Instr::Assign {
                        place: c,
                        value: cval,
                    },
                    span,
                );
                let local = |k| Expr {
                    kind: k,
                    ty: Type::Int,
                };
                let test = self.emit(
                    Instr::Branch {
                        cond: Expr {
                            kind: ExprKind::Binary(
                                BinOp::Gt,
                                Box::new(local(ExprKind::Local(counter))),
                                Box::new(Expr::constant(Value::Int(0), Type::Int)),
                            ),
                            ty: Type::Bool,
                        },
                        then: 0,
                        els: 0,
                    },
                    span,
                );
                if let Some(Instr::Branch { then, .. }) = self.code.get_mut(test) {
                    *then = test + 1;
                }
                let w = self.block(body);
                self.emit(
                    Instr::Assign {
                        place: c,
                        value: local(ExprKind::Binary(
                            BinOp::Sub,
                            Box::new(local(ExprKind::Local(counter))),
                            Box::new(Expr::constant(Value::Int(1), Type::Int)),
                        )),
                    },
                    span,
                );
                let back = self.emit(Instr::Yield { target: test }, span);
                let end = self.pc();
                self.patch(test, end);
                // Each iteration is the body and its back-edge, which ends the turn (D-17);
                // a `goto` leaves in the last one, after the body's exit path.
                let step = self.ticks(back);
                match n {
                    Some(k) => {
                        let per = w.fall.map(|f| f.add(step));
                        let before_last = per.unwrap_or(Bound::ZERO).times(k.saturating_sub(1));
                        W {
                            fall: per.map(|p| p.times(k)),
                            exit: w.exit.filter(|_| k > 0).map(|e| before_last.add(e)),
                        }
                    }
                    None => W::cost(Bound::Unbounded),
                }
            }
            S::Lock { resources, body } => {
                let mut ids: Vec<DeviceId> = resources
                    .iter()
                    .filter_map(|r| match self.cx.c.symbol(r) {
                        Some(Symbol::Device(d)) => Some(d),
                        _ => None,
                    })
                    .collect();
                let rspan = match (resources.first(), resources.last()) {
                    (Some(a), Some(b)) => a.span.to(b.span),
                    _ => span,
                };
                let outer = self.cur_held.clone();
                let start = self.emit(
                    Instr::Lock {
                        resources: ids.clone(),
                    },
                    span,
                );
                let before = self.cur_held.clone();
                for &d in &ids {
                    if !self.cur_held.contains(&d) {
                        self.cur_held.push(d);
                    }
                }
                self.cur_held.sort_unstable();
                let w = self.block(body);
                self.cur_held = before;
                let end = self.emit(
                    Instr::Unlock {
                        resources: ids.clone(),
                    },
                    span,
                );
                let clock = self.cx.clock();
                let yields = (start + 1..end)
                    .filter(|&pc| {
                        self.code
                            .get(pc)
                            .is_some_and(|i| clock.instr(i).preemption_point)
                    })
                    .collect();
                // Sorted, duplicates kept: `lock camera, camera` is E0306.
                let mut resources_list = std::mem::take(&mut ids);
                resources_list.sort_unstable();
                self.sections.push(CriticalSection {
                    resources: resources_list,
                    outer,
                    start,
                    end,
                    wcet: w.total(),
                    yields,
                    span: rspan,
                });
                w
            }
            S::Goto(id) => {
                let state = match self.cx.c.symbol(id) {
                    Some(Symbol::State(s)) => s,
                    _ => 0,
                };
                self.emit(Instr::Goto { state }, span);
                W {
                    fall: None,
                    exit: Some(Bound::ZERO),
                }
            }
        }
    }

    /// The arms of an `if` whose branch instruction is at `at`.
    fn arms(&mut self, at: Pc, then: &ast::Block, els: Option<&ast::Else>, span: Span) -> W {
        let wt = self.block(then);
        match els {
            None => {
                let end = self.pc();
                self.patch(at, end);
                wt.or(W::ZERO)
            }
            Some(e) => {
                let jump = self.emit(Instr::Jump { target: 0 }, span);
                let else_start = self.pc();
                self.patch(at, else_start);
                let we = match e {
                    ast::Else::Block(b) => self.block(b),
                    ast::Else::If(s) => self.stmt(s),
                };
                let end = self.pc();
                self.patch(jump, end);
                wt.or(we)
            }
        }
    }
}

impl Cx<'_> {
    fn module(self) -> Module {
        let name = self.c.program.as_ref().map_or_else(
            || self.c.platform.name.name.clone(),
            |p| p.name.name.clone(),
        );
        let span = self
            .c
            .program
            .as_ref()
            .map_or(self.c.platform.span, |p| p.span);
        let mut folded = self.folded;
        folded.sort_unstable();
        Module {
            name,
            platform: PlatformIr {
                name: self.c.platform.name.name.clone(),
                sensors: self.sensors,
                actuators: self.actuators,
                devices: self.devices,
                ops: self.ops,
            },
            params: self.params,
            vars: self.vars,
            resources: self.resources,
            states: self.states,
            initial: self.initial,
            span,
            folded_params: folded,
            tick_ms: self.tick_ms,
        }
    }
}

fn bound_to_u32(b: Bound) -> u32 {
    match b {
        Bound::Ms(ms) => ms.min(u64::from(u32::MAX)) as u32,
        Bound::Unbounded => u32::MAX,
    }
}

fn binop(op: ast::BinOp) -> BinOp {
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

fn article(t: &Type) -> &'static str {
    let s = t.to_string();
    if s.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

fn example(t: &Type) -> &'static str {
    match t {
        Type::Bool => "true",
        Type::Int => "3",
        Type::Real => "0.5",
        Type::Length => "1.5m",
        Type::Duration => "18s",
        Type::Angle => "90deg",
        Type::Pos => "(1m, 2m)",
        Type::Pose => "(1m, 2m, 90deg)",
        Type::Color => "#red",
        _ => "none",
    }
}

/// A literal from the command line (parsed by `syntax::parser::parse_expr`): its value in SI
/// units and its type. Anything but a literal (a name, an operator other than a leading `-`, a
/// call) is refused.
fn literal(e: &ast::Expr) -> Result<(Value, Type), String> {
    use ast::ExprKind as K;
    Ok(match &e.kind {
        K::Int(i) => match i32::try_from(*i) {
            Ok(i) => (Value::Int(i), Type::Int),
            Err(_) => return Err(format!("{i} does not fit an int")),
        },
        K::Real(x) => (Value::Num(*x as f32), Type::Real),
        K::Quantity { value, unit } => {
            let ty = match unit {
                ast::Unit::M | ast::Unit::Cm | ast::Unit::Mm => Type::Length,
                ast::Unit::S | ast::Unit::Ms => Type::Duration,
                ast::Unit::Deg | ast::Unit::Rad => Type::Angle,
            };
            (Value::Num((*value * unit.to_si()) as f32), ty)
        }
        K::Bool(b) => (Value::Bool(*b), Type::Bool),
        K::None => (Value::None, Type::NoneLit),
        K::Color(c) => match crate::types::color_index(c) {
            Some(i) => (Value::Color(i), Type::Color),
            None => return Err(format!("`#{c}` is not a color")),
        },
        K::Paren(x) => literal(x)?,
        K::Unary {
            op: ast::UnOp::Neg,
            operand,
        } => match literal(operand)? {
            (Value::Int(i), t) => (Value::Int(i.wrapping_neg()), t),
            (Value::Num(x), t) => (Value::Num(-x), t),
            _ => return Err("only a number can be negated".into()),
        },
        K::Tuple(es) => {
            let parts: Vec<(Value, Type)> = es.iter().map(literal).collect::<Result<_, _>>()?;
            let len = |i: usize| parts.get(i).is_some_and(|(_, t)| *t == Type::Length);
            match parts.len() {
                2 if len(0) && len(1) => (
                    Value::Pos(parts[0].0.as_f32(), parts[1].0.as_f32()),
                    Type::Pos,
                ),
                3 if len(0) && len(1) && parts[2].1 == Type::Angle => (
                    Value::Pose(
                        parts[0].0.as_f32(),
                        parts[1].0.as_f32(),
                        parts[2].0.as_f32(),
                    ),
                    Type::Pose,
                ),
                _ => {
                    return Err(
                        "a position is `(x, y)` or `(x, y, theta)` with lengths and an angle"
                            .into(),
                    )
                }
            }
        }
        _ => return Err("it is an expression, not a literal".into()),
    })
}

/// The literal as a value of the param's type, if it fits (an int fits a real).
fn fit(v: Value, found: &Type, want: &Type) -> Option<Value> {
    match (found, want) {
        (a, b) if a == b => Some(v),
        (Type::Int, Type::Real) => Some(Value::Num(v.as_f32())),
        (Type::NoneLit, Type::Option(_)) => Some(Value::None),
        (f, Type::Option(inner)) => fit(v, f, inner),
        _ => None,
    }
}
