//! Body flattening and sections: one behavior's statements to flat resumable code (`code[pc]`,
//! explicit jumps, a `Yield` per loop back-edge), the locks held at each pc, the critical
//! sections with their preemption points, and the worst case of every statement composed
//! from the timing model (rules H-time, H-wcet).

use super::*;

/// The worst case of a statement: the longest run that falls through to the next statement,
/// and the longest that leaves by `goto` (`None`: no such path).
#[derive(Clone, Copy, Debug)]
pub(super) struct W {
    pub(super) fall: Option<Bound>,
    pub(super) exit: Option<Bound>,
}

impl W {
    pub(super) const ZERO: W = W {
        fall: Some(Bound::ZERO),
        exit: None,
    };
    pub(super) fn cost(b: Bound) -> W {
        W {
            fall: Some(b),
            exit: None,
        }
    }
    pub(super) fn then(self, o: W) -> W {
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
    pub(super) fn or(self, o: W) -> W {
        W {
            fall: omax(self.fall, o.fall),
            exit: omax(self.exit, o.exit),
        }
    }
    /// Either way out; `Unbounded` when there is none (the code never ends).
    pub(super) fn total(self) -> Bound {
        omax(self.fall, self.exit).unwrap_or(Bound::Unbounded)
    }
}

pub(super) fn omax(a: Option<Bound>, b: Option<Bound>) -> Option<Bound> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, None) => a,
        (None, b) => b,
    }
}

/// Lowering of one behavior's body.
pub(super) struct Fn<'c, 'a> {
    pub(super) cx: &'c mut Cx<'a>,
    pub(super) locals: Vec<LocalIr>,
    pub(super) code: Vec<Instr>,
    pub(super) spans: Vec<Span>,
    pub(super) held: Vec<Vec<DeviceId>>,
    pub(super) cur_held: Vec<DeviceId>,
    pub(super) sections: Vec<CriticalSection>,
    pub(super) repeats: usize,
}

impl Fn<'_, '_> {
    pub(super) fn emit(&mut self, i: Instr, span: Span) -> Pc {
        self.code.push(i);
        self.spans.push(span);
        self.held.push(self.cur_held.clone());
        self.code.len() - 1
    }
    pub(super) fn pc(&self) -> Pc {
        self.code.len()
    }
    /// The worst case of the instruction at `pc` (rule H-time), as a cost.
    pub(super) fn cost(&self, pc: Pc) -> W {
        W::cost(self.ticks(pc))
    }
    pub(super) fn ticks(&self, pc: Pc) -> Bound {
        let clock = self.cx.clock();
        match self.code.get(pc) {
            Some(i) => clock.bound(clock.instr(i).ticks),
            None => Bound::ZERO,
        }
    }
    pub(super) fn patch(&mut self, at: Pc, to: Pc) {
        match self.code.get_mut(at) {
            Some(Instr::Jump { target }) => *target = to,
            Some(Instr::Branch { els, .. }) => *els = to,
            Some(Instr::BranchSome { none, .. }) => *none = to,
            _ => {}
        }
    }

    pub(super) fn block(&mut self, b: &ast::Block) -> W {
        let mut w = W::ZERO;
        for s in &b.stmts {
            w = w.then(self.stmt(s));
        }
        w
    }

    pub(super) fn op_call(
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
    pub(super) fn assign(&mut self, place: Option<Place>, value: &ast::Expr, span: Span) -> W {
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

    pub(super) fn stmt(&mut self, s: &ast::Stmt) -> W {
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
                // Invariant: lowering runs only on a program that checked without errors, and
                // the checker declares the name of every `if let` as a local of its behavior.
                let bind = match self.cx.c.symbol(name) {
                    Some(Symbol::Local(l)) => l,
                    other => unreachable!(
                        "`if let {}` of a checked program resolves to {other:?}, not a local",
                        name.name
                    ),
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
                // Invariant: the checker resolves every `goto` target to a state of the
                // program or reports E0219, and lowering runs only without errors.
                let state = match self.cx.c.symbol(id) {
                    Some(Symbol::State(s)) => s,
                    other => unreachable!(
                        "`goto {}` of a checked program resolves to {other:?}, not a state",
                        id.name
                    ),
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
    pub(super) fn arms(
        &mut self,
        at: Pc,
        then: &ast::Block,
        els: Option<&ast::Else>,
        span: Span,
    ) -> W {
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
