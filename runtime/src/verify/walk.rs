//! Static walks over a behavior's IR for the model checker: which sensors it reads (the read
//! set of rule V-3, so the search branches only on sensors some expression of the state
//! reads).

use mindart_lang::ir::{secs_to_ms, BehaviorIr, Expr, ExprKind, Instr, Module, Trigger};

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
        ExprKind::Field(x, _) | ExprKind::Unary(_, x) | ExprKind::Convert(_, x) => {
            sensors_of_expr(x, set)
        }
        ExprKind::Binary(_, a, b) => {
            sensors_of_expr(a, set);
            sensors_of_expr(b, set);
        }
    }
}

/// Marks in `set` every sensor `b`'s trigger reads.
pub fn sensors_of_trigger(b: &BehaviorIr, set: &mut [bool]) {
    match &b.trigger {
        Trigger::Always | Trigger::After { .. } => {}
        Trigger::When(e) => sensors_of_expr(e, set),
        Trigger::Every { period, when } => {
            sensors_of_expr(period, set);
            if let Some(w) = when {
                sensors_of_expr(w, set);
            }
        }
    }
}

/// Marks in `set` every sensor instruction `ins` reads.
fn sensors_of_instr(ins: &Instr, set: &mut [bool]) {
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

/// The instructions a turn can go to after `code[pc]` within the same tick: none after a
/// `Yield` (D-17: the turn ends, it resumes at the target next tick), a `Goto` or `End`;
/// every other instruction may continue (a timed step or op may be done, a lock free).
fn turn_successors(ins: &Instr, pc: usize, out: &mut Vec<usize>) {
    match ins {
        Instr::Jump { target } => out.push(*target),
        Instr::Branch { then, els, .. } => out.extend([*then, *els]),
        Instr::BranchSome { some, none, .. } => out.extend([*some, *none]),
        Instr::Yield { .. } | Instr::Goto { .. } | Instr::End => {}
        _ => out.push(pc + 1),
    }
}

/// Whether `ins`, reached by a turn that started elsewhere (so with no timer or op of its
/// own under way), certainly ends the turn: a `wait`/`for` of a constant positive duration
/// sets its wake time past `now`; a `Call` of an op that takes time yields after starting it
/// (D-15).
fn ends_fresh_turn(m: &Module, ins: &Instr) -> bool {
    let positive = |e: &Expr| {
        mindart_lang::ir::eval::fold(e, &m.params).is_some_and(|v| secs_to_ms(v.as_f32()) > 0)
    };
    match ins {
        Instr::Wait { duration } | Instr::CommandFor { duration, .. } => positive(duration),
        Instr::Call { op, .. } => m.platform.ops.get(*op).is_some_and(|o| o.takes_ms > 0),
        _ => false,
    }
}

/// Per pc of `b` (and one past its end), the sensors a turn starting there can read before
/// it ends (V-3: what a behavior at that pc can read in this tick). A turn ends at the
/// latest at a `Yield`, so loops are cut there, and at a timed step or op it reaches
/// after its first instruction ([`ends_fresh_turn`]; what that step itself evaluates
/// is read).
pub fn turn_reads(m: &Module, b: &BehaviorIr, n_sensors: usize) -> Vec<Vec<bool>> {
    let n = b.code.len();
    let mut own: Vec<Vec<bool>> = Vec::with_capacity(n);
    for ins in &b.code {
        let mut set = vec![false; n_sensors];
        sensors_of_instr(ins, &mut set);
        own.push(set);
    }
    let mut out = Vec::with_capacity(n + 1);
    let mut seen = vec![false; n];
    let mut stack = Vec::new();
    let mut succ = Vec::new();
    for start in 0..=n {
        let mut set = vec![false; n_sensors];
        seen.iter_mut().for_each(|x| *x = false);
        stack.clear();
        stack.push(start);
        while let Some(pc) = stack.pop() {
            let (Some(ins), Some(false)) = (b.code.get(pc), seen.get(pc).copied()) else {
                continue;
            };
            seen[pc] = true;
            for (x, &r) in set.iter_mut().zip(&own[pc]) {
                *x |= r;
            }
            succ.clear();
            if pc != start && ends_fresh_turn(m, ins) {
                continue;
            }
            turn_successors(ins, pc, &mut succ);
            stack.extend_from_slice(&succ);
        }
        out.push(set);
    }
    out
}

/// Whether `e` is a boolean combination (`not`, `and`, `or`) of sensors and bool constants.
pub fn is_pure_sensor_bool(e: &Expr) -> bool {
    use mindart_lang::ir::{BinOp, UnOp, Value};
    match &e.kind {
        ExprKind::Sensor(_) | ExprKind::Const(Value::Bool(_)) => true,
        ExprKind::Unary(UnOp::Not, x) => is_pure_sensor_bool(x),
        ExprKind::Binary(BinOp::And | BinOp::Or, a, b) => {
            is_pure_sensor_bool(a) && is_pure_sensor_bool(b)
        }
        _ => false,
    }
}

/// Evaluates a pure boolean sensor expression (see [`is_pure_sensor_bool`]).
pub fn eval_pure(e: &Expr, sensor: &dyn Fn(usize) -> bool) -> bool {
    use mindart_lang::ir::{BinOp, UnOp, Value};
    match &e.kind {
        ExprKind::Sensor(i) => sensor(*i),
        ExprKind::Const(Value::Bool(b)) => *b,
        ExprKind::Unary(UnOp::Not, x) => !eval_pure(x, sensor),
        ExprKind::Binary(BinOp::And, a, b) => eval_pure(a, sensor) && eval_pure(b, sensor),
        ExprKind::Binary(BinOp::Or, a, b) => eval_pure(a, sensor) || eval_pure(b, sensor),
        _ => false,
    }
}

/// The sensor condition of a trigger, if it reads sensors only through one pure boolean
/// expression (`when E`, or `every P when E` with a sensor-free period).
pub fn pure_trigger(b: &BehaviorIr) -> Option<&Expr> {
    match &b.trigger {
        Trigger::When(e) if is_pure_sensor_bool(e) => Some(e),
        Trigger::Every {
            period,
            when: Some(e),
        } if is_pure_sensor_bool(e)
            && matches!(period.kind, ExprKind::Const(_) | ExprKind::Param(_)) =>
        {
            Some(e)
        }
        _ => None,
    }
}
