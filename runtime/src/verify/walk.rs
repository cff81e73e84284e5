//! Static walks over a behavior's IR for the model checker: which sensors it reads (the read
//! set of rule V-3, so the search branches only on sensors some expression of the state
//! reads).

use mindart_lang::ir::{BehaviorIr, Expr, ExprKind, Instr, Trigger};

fn sensors_of_expr(e: &Expr, set: &mut [bool]) {
    match &e.kind {
        ExprKind::Sensor(i) => {
            if let Some(x) = set.get_mut(*i) {
                *x = true;
            }
        }
        ExprKind::Const(_)
        | ExprKind::Param(_)
        | ExprKind::Var(_)
        | ExprKind::Local(_)
        | ExprKind::Stack(..) => {}
        ExprKind::Tuple(xs) | ExprKind::Builtin(_, xs) => {
            for x in xs {
                sensors_of_expr(x, set);
            }
        }
        ExprKind::Field(x, _) | ExprKind::Unary(_, x) => sensors_of_expr(x, set),
        ExprKind::Binary(_, a, b) => {
            sensors_of_expr(a, set);
            sensors_of_expr(b, set);
        }
    }
}

/// Marks in `set` every sensor `b`'s trigger reads.
pub fn sensors_of_trigger(b: &BehaviorIr, set: &mut [bool]) {
    match &b.trigger {
        Trigger::Always => {}
        Trigger::When(e) => sensors_of_expr(e, set),
        Trigger::Every { period, when } => {
            sensors_of_expr(period, set);
            if let Some(w) = when {
                sensors_of_expr(w, set);
            }
        }
    }
}

/// Marks in `set` every sensor `b`'s code reads.
pub fn sensors_of_code(b: &BehaviorIr, set: &mut [bool]) {
    for ins in &b.code {
        match ins {
            Instr::Assign { value: e, .. }
            | Instr::Push { value: e, .. }
            | Instr::Wait { duration: e }
            | Instr::WaitUntil { cond: e }
            | Instr::Branch { cond: e, .. }
            | Instr::BranchSome { value: e, .. } => sensors_of_expr(e, set),
            Instr::Command { args, .. } | Instr::Call { args, .. } => {
                for a in args {
                    sensors_of_expr(a, set);
                }
            }
            Instr::CommandFor { args, duration, .. } => {
                for a in args {
                    sensors_of_expr(a, set);
                }
                sensors_of_expr(duration, set);
            }
            Instr::Pop { .. }
            | Instr::Jump { .. }
            | Instr::Yield { .. }
            | Instr::Lock { .. }
            | Instr::Unlock { .. }
            | Instr::Goto { .. }
            | Instr::End => {}
        }
    }
}
