//! Lowering: a [`CheckedProgram`] (AST + the checker's tables) to the one [`Module`] the
//! analysis, the interpreter and the emitter read. Also applies `--set name=value` overrides
//! (codes E0601-E0603).
//!
//! This file owns module building: the entry point, the lowering context `Cx`, states with
//! their behaviors, triggers, locals and per-state ceilings (H-ceiling), and the final
//! [`Module`]. The rest lives along its seams: `platform` (interface, params, `takes` and
//! `restore`, the tick H-tick), `overrides` (`--set`), `expr` (expressions and
//! conversions), `body` (flattening statements to resumable code, per-pc lock sets, critical
//! sections and worst-case durations composed from the timing model of `ir::timing`, rules
//! H-time and H-wcet).
//!
//! Must not know the analysis' hazards, the runtime or Rust code generation; it trusts the
//! checker (names resolve, types fit) but never panics when a table entry is missing: it
//! falls back to a neutral value.

use super::*;
use crate::check::{CheckedProgram, Symbol};
use crate::diag::Diagnostic;
use crate::source::SourceMap;
use crate::syntax::ast;

mod body;
mod expr;
mod overrides;
mod platform;

use body::Fn;
pub(crate) use expr::fit_expr;
use platform::bound_to_u32;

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
            Some(ast::TriggerKind::After(d)) => {
                self.note_folded(d);
                Trigger::After {
                    delay_ms: bound_to_u32(self.duration_ms(d)),
                }
            }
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
