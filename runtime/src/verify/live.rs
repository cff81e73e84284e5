//! Live data for the search key (rule V-2a of `docs/spec.md`): which vars and locals a future
//! tick can still read before it writes them, per state and per behavior pc. A var or local
//! that every future path overwrites before reading it (or never reads) cannot make two
//! states behave differently, so the key leaves it out.
//!
//! Owns the backward dataflow over the IR: per behavior and pc the live vars and locals;
//! per state the vars live when it is entered. Edges: the code's own (a `Yield` continues at
//! its target in a later tick), `End` back to the behavior's start (it may be triggered
//! again), `Goto S` to `S`'s entry. A var is live in a state when a trigger of the state
//! reads it, or some behavior of it, from its pc (from its start when not started), may read
//! it before writing it: another behavior's write does not kill it, since the read may come
//! first in some schedule.

use mindart_lang::ir::{BehaviorIr, Expr, ExprKind, Instr, Module, Place, Trigger};
use mindart_lang::types::Type;

/// Reads of vars and locals in an expression.
fn uses_of_expr(e: &Expr, vars: &mut [bool], locals: &mut [bool]) {
    let mark = |set: &mut [bool], i: usize| {
        if let Some(x) = set.get_mut(i) {
            *x = true;
        }
    };
    match &e.kind {
        ExprKind::Var(v) => mark(vars, *v),
        ExprKind::Local(l) => mark(locals, *l),
        ExprKind::Stack(_, p) => match p {
            Place::Var(v) => mark(vars, *v),
            Place::Local(l) => mark(locals, *l),
        },
        ExprKind::Const(_) | ExprKind::Param(_) | ExprKind::Sensor(_) => {}
        ExprKind::Tuple(xs) | ExprKind::Builtin(_, xs) => {
            for x in xs {
                uses_of_expr(x, vars, locals);
            }
        }
        ExprKind::Field(x, _) | ExprKind::Unary(_, x) | ExprKind::Convert(_, x) => {
            uses_of_expr(x, vars, locals)
        }
        ExprKind::Binary(_, a, b) => {
            uses_of_expr(a, vars, locals);
            uses_of_expr(b, vars, locals);
        }
    }
}

fn mark_place(p: &Place, vars: &mut [bool], locals: &mut [bool]) {
    let (set, i) = match p {
        Place::Var(v) => (vars, *v),
        Place::Local(l) => (locals, *l),
    };
    if let Some(x) = set.get_mut(i) {
        *x = true;
    }
}

/// What `ins` reads (`uses`) and what it certainly overwrites whole (`defs`: only a plain
/// assignment of a non-stack place; an op's result, a pop or a bind may not happen).
fn uses_defs(
    m: &Module,
    b: &BehaviorIr,
    ins: &Instr,
    uses: (&mut [bool], &mut [bool]),
    defs: (&mut [bool], &mut [bool]),
) {
    let (uv, ul) = uses;
    match ins {
        Instr::Assign { place, value } => {
            uses_of_expr(value, uv, ul);
            let ty = match place {
                Place::Var(v) => m.vars.get(*v).map(|x| &x.ty),
                Place::Local(l) => b.locals.get(*l).map(|x| &x.ty),
            };
            if !matches!(ty, Some(Type::Stack(..)) | None) {
                mark_place(place, defs.0, defs.1);
            }
        }
        Instr::Push { stack, value } => {
            uses_of_expr(value, uv, ul);
            mark_place(stack, uv, ul);
        }
        Instr::Pop { stack, .. } => mark_place(stack, uv, ul),
        Instr::Wait { duration: e }
        | Instr::WaitUntil { cond: e }
        | Instr::Branch { cond: e, .. }
        | Instr::BranchSome { value: e, .. } => uses_of_expr(e, uv, ul),
        Instr::Command { args, .. } | Instr::Call { args, .. } => {
            for a in args {
                uses_of_expr(a, uv, ul);
            }
        }
        Instr::CommandFor { args, duration, .. } => {
            for a in args {
                uses_of_expr(a, uv, ul);
            }
            uses_of_expr(duration, uv, ul);
        }
        Instr::Jump { .. }
        | Instr::Yield { .. }
        | Instr::Lock { .. }
        | Instr::Unlock { .. }
        | Instr::Goto { .. }
        | Instr::End => {}
    }
}

fn trigger_uses(t: &Trigger, vars: &mut [bool]) {
    let mut no_locals: [bool; 0] = [];
    match t {
        Trigger::Always | Trigger::After { .. } => {}
        Trigger::When(e) => uses_of_expr(e, vars, &mut no_locals),
        Trigger::Every { period, when } => {
            uses_of_expr(period, vars, &mut no_locals);
            if let Some(w) = when {
                uses_of_expr(w, vars, &mut no_locals);
            }
        }
    }
}

/// The live sets of a module.
#[derive(Clone, Debug, Default)]
pub struct Liveness {
    /// `[state][behavior][pc]`: vars live before `code[pc]` (one past the end: as at `End`).
    vars_at: Vec<Vec<Vec<Vec<bool>>>>,
    /// `[state][behavior][pc]`: the behavior's locals live before `code[pc]`.
    locals_at: Vec<Vec<Vec<Vec<bool>>>>,
    /// `[state]`: vars read by the state's triggers.
    trigger_vars: Vec<Vec<bool>>,
}

fn or_into(dst: &mut [bool], src: &[bool]) -> bool {
    let mut changed = false;
    for (d, &s) in dst.iter_mut().zip(src) {
        if s && !*d {
            *d = true;
            changed = true;
        }
    }
    changed
}

impl Liveness {
    pub fn new(m: &Module) -> Liveness {
        let nv = m.vars.len();
        let mut lv = Liveness::default();
        for st in &m.states {
            let mut tv = vec![false; nv];
            for b in &st.behaviors {
                trigger_uses(&b.trigger, &mut tv);
            }
            lv.trigger_vars.push(tv);
            lv.vars_at.push(
                st.behaviors
                    .iter()
                    .map(|b| vec![vec![false; nv]; b.code.len() + 1])
                    .collect(),
            );
            lv.locals_at.push(
                st.behaviors
                    .iter()
                    .map(|b| vec![vec![false; b.locals.len()]; b.code.len() + 1])
                    .collect(),
            );
        }
        // Per instruction: uses and defs, computed once.
        type Ud = (Vec<bool>, Vec<bool>, Vec<bool>, Vec<bool>);
        let ud: Vec<Vec<Vec<Ud>>> = m
            .states
            .iter()
            .map(|st| {
                st.behaviors
                    .iter()
                    .map(|b| {
                        b.code
                            .iter()
                            .map(|ins| {
                                let nl = b.locals.len();
                                let (mut uv, mut ul) = (vec![false; nv], vec![false; nl]);
                                let (mut dv, mut dl) = (vec![false; nv], vec![false; nl]);
                                uses_defs(m, b, ins, (&mut uv, &mut ul), (&mut dv, &mut dl));
                                (uv, ul, dv, dl)
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        // Vars: a fixpoint over every behavior of every state (gotos link the states).
        loop {
            let mut changed = false;
            let entry: Vec<Vec<bool>> = (0..m.states.len()).map(|s| lv.entry(s)).collect();
            for (s, st) in m.states.iter().enumerate() {
                for (bi, b) in st.behaviors.iter().enumerate() {
                    for pc in (0..b.code.len()).rev() {
                        let mut out = vec![false; nv];
                        match &b.code[pc] {
                            Instr::Goto { state } => {
                                if let Some(e) = entry.get(*state) {
                                    or_into(&mut out, e);
                                }
                            }
                            ins => {
                                for succ in successors(ins, pc, b.code.len()) {
                                    or_into(&mut out, &lv.vars_at[s][bi][succ]);
                                }
                            }
                        }
                        let (uv, _, dv, _) = &ud[s][bi][pc];
                        for ((o, &u), &d) in out.iter_mut().zip(uv).zip(dv) {
                            *o = u || (*o && !d);
                        }
                        changed |= or_into(&mut lv.vars_at[s][bi][pc], &out);
                    }
                    // Falling off the end is `End`: the behavior may start again.
                    let start = lv.vars_at[s][bi][0].clone();
                    let n = b.code.len();
                    changed |= or_into(&mut lv.vars_at[s][bi][n], &start);
                }
            }
            if !changed {
                break;
            }
        }
        // Locals: per behavior; a start re-zeroes them, so `End` and `Goto` end their life.
        for (s, st) in m.states.iter().enumerate() {
            for (bi, b) in st.behaviors.iter().enumerate() {
                loop {
                    let mut changed = false;
                    for pc in (0..b.code.len()).rev() {
                        let mut out = vec![false; b.locals.len()];
                        let ins = &b.code[pc];
                        if !matches!(ins, Instr::Goto { .. } | Instr::End) {
                            for succ in successors(ins, pc, b.code.len()) {
                                if succ < b.code.len() {
                                    or_into(&mut out, &lv.locals_at[s][bi][succ]);
                                }
                            }
                        }
                        let (_, ul, _, dl) = &ud[s][bi][pc];
                        for ((o, &u), &d) in out.iter_mut().zip(ul).zip(dl) {
                            *o = u || (*o && !d);
                        }
                        changed |= or_into(&mut lv.locals_at[s][bi][pc], &out);
                    }
                    if !changed {
                        break;
                    }
                }
            }
        }
        lv
    }

    /// Vars live when `state` is entered (every behavior at its start).
    fn entry(&self, state: usize) -> Vec<bool> {
        let mut e = self.trigger_vars.get(state).cloned().unwrap_or_default();
        for per_pc in self.vars_at.get(state).into_iter().flatten() {
            if let Some(x) = per_pc.first() {
                or_into(&mut e, x);
            }
        }
        e
    }

    /// The vars live now: the state's triggers' and, per behavior, those live at `pc(b)`
    /// (`None`: not started, so at its start).
    pub fn live_vars(
        &self,
        state: usize,
        pc: &dyn Fn(usize) -> Option<usize>,
        out: &mut Vec<bool>,
    ) {
        out.clear();
        out.extend(self.trigger_vars.get(state).into_iter().flatten().copied());
        for (b, per_pc) in self.vars_at.get(state).into_iter().flatten().enumerate() {
            let at = pc(b).unwrap_or(0);
            if let Some(x) = per_pc.get(at).or(per_pc.first()) {
                or_into(out, x);
            }
        }
    }

    /// Whether local `l` of started behavior `b` at `pc` is live.
    pub fn live_local(&self, state: usize, b: usize, pc: usize, l: usize) -> bool {
        self.locals_at
            .get(state)
            .and_then(|s| s.get(b))
            .and_then(|p| p.get(pc))
            .and_then(|x| x.get(l))
            .copied()
            .unwrap_or(true)
    }
}

/// Every successor of `code[pc]` across ticks (a `Yield` continues at its target).
fn successors(ins: &Instr, pc: usize, n: usize) -> Vec<usize> {
    let v = match ins {
        Instr::Jump { target } | Instr::Yield { target } => vec![*target],
        Instr::Branch { then, els, .. } => vec![*then, *els],
        Instr::BranchSome { some, none, .. } => vec![*some, *none],
        Instr::Goto { .. } => vec![],
        Instr::End => vec![n],
        _ => vec![pc + 1],
    };
    v.into_iter().map(|x| x.min(n)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mindart_lang::pipeline::compile_str;

    fn module(src: &str) -> Module {
        let c = compile_str("t.mbl", src, &[]);
        match c.module {
            Some(m) => m,
            None => panic!("does not lower: {:?}", c.diagnostics),
        }
    }

    fn var(m: &Module, name: &str) -> usize {
        m.vars
            .iter()
            .position(|v| v.name == name)
            .unwrap_or(usize::MAX)
    }

    fn live_at_entry(lv: &Liveness, state: usize) -> Vec<bool> {
        let mut out = Vec::new();
        lv.live_vars(state, &|_| None, &mut out);
        out
    }

    /// V-2a on the forager: `DetectTarget` resets the approach counters before `goto
    /// GrabTarget`, so they are dead in the other states and live in `GrabTarget`.
    #[test]
    fn v2a_the_foragers_approach_counters_are_live_only_in_grab_target() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/forager.mbl");
        let src = std::fs::read_to_string(path).unwrap_or_default();
        let m = module(&src);
        let lv = Liveness::new(&m);
        let state = |n: &str| m.states.iter().position(|s| s.name == n).unwrap_or(0);
        for v in ["attempts", "redos", "steps"] {
            let i = var(&m, v);
            assert!(
                !live_at_entry(&lv, state("FindTarget"))[i],
                "{v} in FindTarget"
            );
            assert!(
                !live_at_entry(&lv, state("ReturnTarget"))[i],
                "{v} in ReturnTarget"
            );
            assert!(
                live_at_entry(&lv, state("GrabTarget"))[i],
                "{v} in GrabTarget"
            );
        }
        assert!(live_at_entry(&lv, state("FindTarget"))[var(&m, "seen")]);
    }

    /// A var written before a `goto` and read after the way back stays live in the state
    /// gone to; a var only written is never live; a local read before its behavior's wait
    /// is dead after it.
    #[test]
    fn v2a_liveness_follows_gotos_and_ends_locals_at_their_last_read() {
        let m = module(
            "import \"mindart\"\nprogram P on MinDART {\n    var x: int = 0\n    var w: int = 0\n    initial state S {\n        behavior A priority 2 when ir_front {\n            x = 1\n            w = 2\n            goto T\n        }\n        behavior B priority 1 always {\n            let y: bool = ir_left\n            if y {\n                wait 100ms\n            }\n            if x == 1 {\n                wait 200ms\n            }\n        }\n    }\n    state T {\n        behavior C priority 1 always {\n            wait 100ms\n            goto S\n        }\n    }\n}\n",
        );
        let lv = Liveness::new(&m);
        let (x, w) = (var(&m, "x"), var(&m, "w"));
        assert!(live_at_entry(&lv, 0)[x]);
        assert!(
            live_at_entry(&lv, 1)[x],
            "x is read in S after T's goto back"
        );
        assert!(!live_at_entry(&lv, 0)[w] && !live_at_entry(&lv, 1)[w]);
        let b = &m.states[0].behaviors[1];
        let wait = b
            .code
            .iter()
            .position(|i| matches!(i, Instr::Wait { .. }))
            .unwrap_or(0);
        assert!(!lv.live_local(0, 1, wait, 0), "y is dead at the wait");
    }
}
