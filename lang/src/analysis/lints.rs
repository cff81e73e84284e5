//! Lints (warnings W0410-W0414, rules H-shadow and H-unused in `docs/spec.md`):
//! behaviors that can never win, and declarations nothing uses.
//!
//! Knows the IR only. Platform members (sensors, devices, platform params) are linted only
//! when the platform is written in the program's own file: a program that imports the
//! MinDART platform and ignores half of it is normal, not a mistake.

use crate::codes::Code;
use crate::diag::Diagnostic;
use crate::ir::{BehaviorIr, Expr, ExprKind, Instr, Module, ParamOrigin, Place, Trigger};

/// What the code of a module reads.
#[derive(Default)]
pub(crate) struct Reads {
    pub sensors: Vec<bool>,
    pub params: Vec<bool>,
    pub vars: Vec<bool>,
}

fn walk(e: &Expr, r: &mut Reads) {
    match &e.kind {
        ExprKind::Const(_) | ExprKind::Local(_) => {}
        ExprKind::Sensor(s) => set(&mut r.sensors, *s),
        ExprKind::Param(p) => set(&mut r.params, *p),
        ExprKind::Var(v) => set(&mut r.vars, *v),
        ExprKind::Tuple(es) | ExprKind::Builtin(_, es) => es.iter().for_each(|x| walk(x, r)),
        ExprKind::Field(x, _) | ExprKind::Unary(_, x) | ExprKind::Convert(_, x) => walk(x, r),
        ExprKind::Binary(_, a, b) => {
            walk(a, r);
            walk(b, r);
        }
        ExprKind::Stack(_, p) => place(p, r),
    }
}

fn set(v: &mut [bool], i: usize) {
    if let Some(x) = v.get_mut(i) {
        *x = true;
    }
}

fn place(p: &Place, r: &mut Reads) {
    if let Place::Var(v) = p {
        set(&mut r.vars, *v);
    }
}

/// Every expression a behavior evaluates (trigger first, then code).
pub(crate) fn behavior_exprs(b: &BehaviorIr) -> Vec<&Expr> {
    let mut out: Vec<&Expr> = Vec::new();
    match &b.trigger {
        Trigger::When(e) => out.push(e),
        Trigger::Every { period, when } => {
            out.push(period);
            out.extend(when.iter());
        }
        Trigger::After { .. } | Trigger::Always => {}
    }
    for ins in &b.code {
        match ins {
            Instr::Assign { value, .. } | Instr::Push { value, .. } => out.push(value),
            Instr::Command { args, .. } | Instr::Call { args, .. } => out.extend(args.iter()),
            Instr::CommandFor { args, duration, .. } => {
                out.extend(args.iter());
                out.push(duration);
            }
            Instr::Wait { duration } => out.push(duration),
            Instr::WaitUntil { cond } | Instr::Branch { cond, .. } => out.push(cond),
            Instr::BranchSome { value, .. } => out.push(value),
            Instr::Pop { .. }
            | Instr::Jump { .. }
            | Instr::Yield { .. }
            | Instr::Lock { .. }
            | Instr::Unlock { .. }
            | Instr::Goto { .. }
            | Instr::End => {}
        }
    }
    out
}

pub(crate) fn reads(module: &Module) -> Reads {
    let mut r = Reads {
        sensors: vec![false; module.platform.sensors.len()],
        params: vec![false; module.params.len()],
        vars: vec![false; module.vars.len()],
    };
    for p in &module.folded_params {
        set(&mut r.params, *p);
    }
    for st in &module.states {
        for b in &st.behaviors {
            for e in behavior_exprs(b) {
                walk(e, &mut r);
            }
            for ins in &b.code {
                if let Instr::Pop { stack, .. } = ins {
                    place(stack, &mut r);
                }
            }
        }
    }
    r
}

pub fn lints(module: &Module) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    shadowed(module, &mut out);
    unused(module, &mut out);
    out
}

/// W0410 (rule H-shadow): L can never win when the state has a higher-priority behavior X that
/// is `always` ready and never blocks (it takes no lock): X wants to run in every tick (when it
/// finishes, no one else runs in that tick and it is ready again in the next, rule D-8), and L
/// can rise above X only by holding a lock it could never get to take.
fn shadowed(module: &Module, out: &mut Vec<Diagnostic>) {
    for st in &module.states {
        let tops: Vec<&BehaviorIr> = st
            .behaviors
            .iter()
            .filter(|x| matches!(x.trigger, Trigger::Always) && x.devices_locked.is_empty())
            .collect();
        for l in &st.behaviors {
            let Some(x) = tops
                .iter()
                .filter(|x| x.priority > l.priority)
                .max_by_key(|x| x.priority)
            else {
                continue;
            };
            out.push(
                Diagnostic::warning(
                    Code::W0410,
                    format!("behavior {} can never win in state {}", l.name, st.name),
                    l.name_span,
                    format!("{} (priority {}) never runs", l.name, l.priority),
                )
                .with_label(
                    x.name_span,
                    format!(
                        "{} (priority {}) is always ready and never blocks",
                        x.name, x.priority
                    ),
                )
                .with_help(format!(
                    "give {} a trigger other than `always`, or give {} a higher priority",
                    x.name, l.name
                )),
            );
        }
    }
}

/// W0411-W0414 (rule H-unused).
fn unused(module: &Module, out: &mut Vec<Diagnostic>) {
    let r = reads(module);
    let home = module.span.file;
    let platform_here = module.platform.sensors.iter().any(|s| s.span.file == home)
        || module.platform.devices.iter().any(|d| d.span.file == home)
        || module.platform.ops.iter().any(|o| o.span.file == home);
    if platform_here {
        for (i, s) in module.platform.sensors.iter().enumerate() {
            if !r.sensors.get(i).copied().unwrap_or(true) {
                out.push(
                    Diagnostic::warning(
                        Code::W0411,
                        format!("sensor `{}` is never read", s.name),
                        s.span,
                        "declared here",
                    )
                    .with_help("use it in a trigger or a condition, or remove it"),
                );
            }
        }
    }
    for (i, p) in module.params.iter().enumerate() {
        let mine = p.origin == ParamOrigin::Program || (platform_here && p.span.file == home);
        if mine && !r.params.get(i).copied().unwrap_or(true) {
            out.push(
                Diagnostic::warning(
                    Code::W0412,
                    format!("param `{}` is never used", p.name),
                    p.span,
                    "declared here",
                )
                .with_help("use it, or remove it (and any `--set` of it)"),
            );
        }
    }
    for (i, v) in module.vars.iter().enumerate() {
        if !r.vars.get(i).copied().unwrap_or(true) {
            out.push(
                Diagnostic::warning(
                    Code::W0413,
                    format!("var `{}` is never read", v.name),
                    v.span,
                    "declared here",
                )
                .with_help("read it in a condition or an argument, or remove it"),
            );
        }
    }
    let touched = |d: usize| {
        module.states.iter().any(|st| {
            st.behaviors
                .iter()
                .any(|b| b.devices_used.contains(&d) || b.devices_locked.contains(&d))
        })
    };
    for res in &module.resources {
        let Some(span) = res.span else { continue };
        if !touched(res.device) {
            let name = module
                .platform
                .devices
                .get(res.device)
                .map_or("?", |d| d.name.as_str());
            out.push(
                Diagnostic::warning(
                    Code::W0414,
                    format!("resource `{name}` is never used or locked by any behavior"),
                    span,
                    "declared here",
                )
                .with_help("remove the `resource` declaration, or use the device through an op"),
            );
        }
    }
    if platform_here {
        for (d, dev) in module.platform.devices.iter().enumerate() {
            let declared = module
                .resources
                .iter()
                .any(|r| r.device == d && r.span.is_some());
            if !declared && !touched(d) {
                out.push(
                    Diagnostic::warning(
                        Code::W0414,
                        format!("device `{}` is never used", dev.name),
                        dev.span,
                        "declared here",
                    )
                    .with_help("use it through an op, or remove it"),
                );
            }
        }
    }
}
