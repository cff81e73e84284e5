//! Program members, states, behaviors and statements: locals and their scopes, assignment
//! targets, yield points of loops, triggers, `lock`/`preserves`/`resource` targets, priorities,
//! the initial state and reachability (rules T-17 to T-22, W-2 to W-12). Knows the checker's
//! tables and the AST; not files or the IR.

use super::checker::{duplicate, Checker, ConstRule, Mode, TypeSite};
use super::{CheckedBehavior, Local, Symbol};
use crate::codes::Code;
use crate::diag::{Applicability, Diagnostic};
use crate::source::Span;
use crate::syntax::ast::{self, ExprKind, StmtKind};
use crate::types::Type;
use std::collections::HashMap;

/// The most states an E0219 help lists.
const LISTED_STATES: usize = 20;

impl<'a, 't> Checker<'a, 't> {
    pub fn check_program(&mut self, prog: &'a ast::Program) {
        self.program = Some(prog);
        let mut np = 0;
        let mut nv = 0;
        for m in &prog.members {
            match m {
                ast::ProgramMember::Param(p) => {
                    self.declare(&p.name, Symbol::ProgramParam(np));
                    np += 1;
                }
                ast::ProgramMember::Var(v) => {
                    self.declare(&v.name, Symbol::Var(nv));
                    nv += 1;
                }
                _ => {}
            }
        }
        for m in &prog.members {
            match m {
                ast::ProgramMember::Param(p) => {
                    let t = self.resolve_type(&p.ty, TypeSite::Other("a param"));
                    self.program_params.push(t);
                }
                ast::ProgramMember::Var(v) => {
                    let t = self.resolve_type(&v.ty, TypeSite::Var);
                    self.vars.push(t);
                }
                _ => {}
            }
        }
        let all_platform = self.platform_params.len();
        let all_program = self.program_params.len();
        let (mut pi, mut vi) = (0, 0);
        let mut resources: HashMap<usize, Span> = HashMap::new();
        for m in &prog.members {
            match m {
                ast::ProgramMember::Param(p) => {
                    let ty = self.program_params.get(pi).cloned().unwrap_or(Type::Error);
                    self.const_expr(
                        &p.default,
                        &ty,
                        ConstRule {
                            what: "a param default",
                            platform_params: all_platform,
                            program_params: pi,
                        },
                    );
                    pi += 1;
                }
                ast::ProgramMember::Var(v) => {
                    let ty = self.vars.get(vi).cloned().unwrap_or(Type::Error);
                    if let Some(init) = &v.init {
                        if let Type::Stack(..) = ty {
                            self.expr(init);
                            self.emit(
                                Diagnostic::error(
                                    Code::E0215,
                                    format!("the stack `{}` cannot be initialized", v.name.name),
                                    init.span,
                                    "a stack starts empty",
                                )
                                .with_help(
                                    "remove the initializer and `push` elements in a behavior",
                                ),
                            );
                        } else {
                            self.const_expr(
                                init,
                                &ty,
                                ConstRule {
                                    what: "a var initializer",
                                    platform_params: all_platform,
                                    program_params: all_program,
                                },
                            );
                        }
                    }
                    vi += 1;
                }
                ast::ProgramMember::Resource(r) => {
                    match self.globals.get(r.device.name.as_str()).copied() {
                        Some(sym @ Symbol::Device(i)) => {
                            self.out.names.insert(r.device.span, sym);
                            if let Some(first) = resources.get(&i) {
                                let d = duplicate(&r.device, "resource", *first, "resource");
                                self.emit(d);
                            } else {
                                resources.insert(i, r.device.span);
                            }
                        }
                        Some(other) => {
                            let d = self.wrong_kind(&r.device, other, "a device").with_help(
                                "`resource D: protocol` sets the lock protocol of a device",
                            );
                            self.emit(d);
                        }
                        None => self.undefined(&r.device, "device", &["device"]),
                    }
                }
                ast::ProgramMember::State(_) => {}
            }
        }
        self.check_states(prog);
    }

    fn check_states(&mut self, prog: &'a ast::Program) {
        let states: Vec<&'a ast::StateDecl> = prog
            .members
            .iter()
            .filter_map(|m| match m {
                ast::ProgramMember::State(s) => Some(s),
                _ => None,
            })
            .collect();
        for (i, s) in states.iter().enumerate() {
            self.state_names.push(&s.name);
            if let Some(&first) = self.states.get(s.name.name.as_str()) {
                let at = states[first].name.span;
                self.emit(duplicate(&s.name, "state", at, "state"));
            } else {
                self.states.insert(&s.name.name, i);
            }
        }
        // Rule W-3: exactly one initial state.
        let initials: Vec<&ast::StateDecl> = states.iter().copied().filter(|s| s.initial).collect();
        match initials.as_slice() {
            [] => {
                let mut d = Diagnostic::error(
                    Code::E0216,
                    format!("program `{}` has no initial state", prog.name.name),
                    prog.name.span,
                    "no state is marked `initial`",
                );
                d = match states.first() {
                    Some(s) => {
                        // With one state there is no other start it could have meant.
                        let sure = if states.len() == 1 {
                            Applicability::MachineApplicable
                        } else {
                            Applicability::MaybeIncorrect
                        };
                        d.with_help(format!(
                            "mark the state the robot starts in: `initial state {}`",
                            s.name.name
                        ))
                        .with_suggestion(
                            Span::new(s.span.file, s.span.start as usize, s.span.start as usize),
                            "initial ",
                            sure,
                        )
                    }
                    None => d.with_help("add a state: `initial state Start { behavior ... }`"),
                };
                self.emit(d);
            }
            [_] => {}
            [first, rest @ ..] => {
                for s in rest {
                    self.emit(
                        Diagnostic::error(
                            Code::E0217,
                            format!(
                                "program `{}` has more than one initial state",
                                prog.name.name
                            ),
                            s.name.span,
                            "a second initial state",
                        )
                        .with_label(first.name.span, "the first initial state")
                        .with_help(format!(
                            "keep `initial` on one state only: remove it from `{}`",
                            s.name.name
                        )),
                    );
                }
            }
        }
        for (si, s) in states.iter().enumerate() {
            self.current_state = si;
            let mut names: HashMap<&str, Span> = HashMap::new();
            let mut prios: HashMap<u32, &ast::Behavior> = HashMap::new();
            for (bi, b) in s.behaviors.iter().enumerate() {
                if let Some(first) = names.get(b.name.name.as_str()) {
                    self.emit(duplicate(&b.name, "behavior", *first, "behavior"));
                } else {
                    names.insert(&b.name.name, b.name.span);
                }
                if let Some(other) = prios.get(&b.priority) {
                    self.emit(
                        Diagnostic::error(
                            Code::E0218,
                            format!("two behaviors of state `{}` have priority {}", s.name.name, b.priority),
                            b.priority_span,
                            format!("`{}` reuses this priority", b.name.name),
                        )
                        .with_label(other.priority_span, format!("`{}` has it already", other.name.name))
                        .with_help("priorities decide which behavior controls the robot; give each behavior of a state its own"),
                    );
                } else {
                    prios.insert(b.priority, b);
                }
                self.check_behavior(si, bi, b);
            }
        }
        // Rule W-12 (W0401): states reachable from the initial one through `goto`s.
        if let Some(init) = states.iter().position(|s| s.initial) {
            let mut adj: Vec<Vec<usize>> = vec![Vec::new(); states.len()];
            for &(a, b) in &self.gotos {
                if let Some(v) = adj.get_mut(a) {
                    v.push(b);
                }
            }
            let mut seen = vec![false; states.len()];
            let mut work = vec![init];
            seen[init] = true;
            while let Some(s) = work.pop() {
                for &t in &adj[s] {
                    if t < seen.len() && !seen[t] {
                        seen[t] = true;
                        work.push(t);
                    }
                }
            }
            for (i, s) in states.iter().enumerate() {
                // A duplicate state already has its E0203; it cannot be a goto target.
                let canonical = self.states.get(s.name.name.as_str()) == Some(&i);
                if !seen[i] && canonical {
                    self.emit(
                        Diagnostic::warning(
                            Code::W0401,
                            format!("state `{}` is unreachable", s.name.name),
                            s.name.span,
                            "no `goto` path leads here",
                        )
                        .with_label(states[init].name.span, "the program starts here")
                        .with_help(format!(
                            "add `goto {}` to a behavior of a reachable state, or remove the state",
                            s.name.name
                        )),
                    );
                }
            }
        }
    }

    fn check_behavior(&mut self, si: usize, bi: usize, b: &'a ast::Behavior) {
        self.locals.clear();
        self.truncate_scope(0);
        // Growing the scope map rehashes every visible name; a body's statements bound its
        // top-level locals, the common case of a behavior with very many.
        self.visible.reserve(b.body.stmts.len());
        self.lock_stack.clear();
        self.mode = Mode::Runtime;
        match &b.trigger {
            None => self.emit(
                Diagnostic::error(
                    Code::E0221,
                    format!("behavior `{}` has no trigger", b.name.name),
                    b.name.span,
                    "never becomes ready",
                )
                .with_help(
                    "add `always`, `when CONDITION`, `every PERIOD` or `after DELAY` after the priority",
                ),
            ),
            Some(t) => match &t.kind {
                ast::TriggerKind::When(c) => {
                    let ty = self.expr(c);
                    self.expect(&ty, &Type::Bool, c);
                }
                ast::TriggerKind::Every { period, when } => {
                    let ty = self.expr(period);
                    self.expect(&ty, &Type::Duration, period);
                    if let Some(c) = when {
                        let ty = self.expr(c);
                        self.expect(&ty, &Type::Bool, c);
                    }
                }
                ast::TriggerKind::After(d) => {
                    // A constant, so that the earliest start is known statically (rule T-15).
                    self.const_expr(
                        d,
                        &Type::Duration,
                        ConstRule {
                            what: "an `after` delay",
                            platform_params: self.platform_params.len(),
                            program_params: self.program_params.len(),
                        },
                    );
                    self.check_duration_value(d, "an `after` delay");
                }
                ast::TriggerKind::Always => {}
            },
        }
        if let Some(d) = &b.deadline {
            self.const_expr(
                d,
                &Type::Duration,
                ConstRule {
                    what: "a `deadline`",
                    platform_params: self.platform_params.len(),
                    program_params: self.program_params.len(),
                },
            );
            self.check_duration_value(d, "a `deadline`");
        }
        for p in &b.preserves {
            match self.globals.get(p.name.as_str()).copied() {
                Some(sym @ Symbol::Device(i)) => {
                    self.out.names.insert(p.span, sym);
                    let stateful = self.devices.get(i).is_some_and(|d| d.1);
                    if !stateful {
                        let mut d = Diagnostic::error(
                            Code::E0222,
                            format!("device `{}` has no state to preserve", p.name),
                            p.span,
                            "not a stateful device",
                        )
                        .with_help(format!(
                            "remove `{0}` from `preserves`, or declare `device {0} stateful` in the platform",
                            p.name
                        ));
                        if let Some(at) = self.decl.get(&sym) {
                            d = d.with_label(*at, "declared without `stateful` here");
                        }
                        self.emit(d);
                    }
                }
                Some(other) => {
                    let d = self.wrong_kind(p, other, "a stateful device").with_help(
                        "`preserves` names stateful devices whose state is restored on resume",
                    );
                    self.emit(d);
                }
                None => self.undefined(p, "device", &["device"]),
            }
        }
        self.block(&b.body);
        let locals = std::mem::take(&mut self.locals);
        self.out
            .behaviors
            .insert((si, bi), CheckedBehavior { locals });
    }

    fn block(&mut self, b: &'a ast::Block) {
        let mark = self.scope.len();
        for s in &b.stmts {
            self.stmt(s);
        }
        self.truncate_scope(mark);
    }

    /// Declare a local in the current block (rule T-19): it may not shadow a visible name.
    fn bind_local(&mut self, name: &'a ast::Ident, ty: Type) {
        let i = self.locals.len();
        // One lookup both makes the local visible and finds the local it would shadow.
        let shadowed = self.push_local(&name.name, i);
        let prev = shadowed
            .and_then(|p| self.locals.get(p))
            .map(|l| (l.span, "local"))
            .or_else(|| {
                self.globals.get(name.name.as_str()).and_then(|sym| {
                    self.decl
                        .get(sym)
                        .map(|s| (*s, super::checker::kind_word(*sym)))
                })
            });
        if let Some((first, kind)) = prev {
            self.emit(duplicate(name, "local", first, kind));
        }
        self.locals.push(Local {
            name: name.name.clone(),
            ty,
            span: name.span,
        });
        self.out.names.insert(name.span, Symbol::Local(i));
    }

    fn stmt(&mut self, s: &'a ast::Stmt) {
        match &s.kind {
            StmtKind::Let { name, ty, value } => {
                let found = self.expr_top(value, true);
                let local_ty = match ty {
                    Some(te) => {
                        let t = self.resolve_type(te, TypeSite::Other("a local"));
                        self.expect(&found, &t, value);
                        t
                    }
                    None => {
                        match found {
                            Type::NoneLit => {
                                self.emit(
                                    Diagnostic::error(
                                        Code::E0206,
                                        format!("cannot tell the type of `{}`", name.name),
                                        value.span,
                                        "`none` of which option?",
                                    )
                                    .with_help(format!(
                                        "write the type: `let {}: option<T> = none`",
                                        name.name
                                    )),
                                );
                                Type::Error
                            }
                            Type::Unit => {
                                self.emit(
                                Diagnostic::error(
                                    Code::E0206,
                                    "mismatched types",
                                    value.span,
                                    "this call returns no value",
                                )
                                .with_help("call it on its own line; only ops with `-> T` give a value"),
                            );
                                Type::Error
                            }
                            t => t,
                        }
                    }
                };
                self.bind_local(name, local_ty);
            }
            StmtKind::Assign { target, value } => {
                let found = self.expr_top(value, true);
                if let Some(t) = self.assign_target(target) {
                    self.expect(&found, &t, value);
                }
            }
            StmtKind::Expr(e) => {
                let t = self.expr_top(e, true);
                let effect = match &e.kind {
                    ExprKind::Call { callee, .. } => matches!(
                        self.out.names.get(&callee.span),
                        Some(Symbol::Actuator(_) | Symbol::Op(_))
                    ),
                    ExprKind::Method { method, .. } => matches!(
                        self.out.names.get(&method.span),
                        Some(Symbol::StackMethod(
                            super::StackMethod::Push | super::StackMethod::Pop
                        ))
                    ),
                    _ => false,
                };
                if !effect && t != Type::Error {
                    self.emit(
                        Diagnostic::warning(
                            Code::W0403,
                            "this statement has no effect",
                            e.span,
                            format!(
                                "computes {} and drops it",
                                if t == Type::Unit {
                                    "nothing".to_string()
                                } else {
                                    format!("a `{t}`")
                                }
                            ),
                        )
                        .with_help("keep the value with `let x = ...`, or remove the statement"),
                    );
                }
            }
            StmtKind::For { call, duration } => {
                let is_actuator = match &call.kind {
                    ExprKind::Call { callee, .. } => matches!(
                        self.globals.get(callee.name.as_str()),
                        Some(Symbol::Actuator(_))
                    ),
                    _ => false,
                };
                self.expr_top(call, true);
                if !is_actuator {
                    let what = match &call.kind {
                        ExprKind::Call { callee, .. } => {
                            match self.globals.get(callee.name.as_str()) {
                                Some(Symbol::Op(_)) => {
                                    format!("`{}` is an op: it takes its own time", callee.name)
                                }
                                _ => format!("`{}` is not an actuator", callee.name),
                            }
                        }
                        _ => "not an actuator command".to_string(),
                    };
                    self.emit(
                        Diagnostic::error(
                            Code::E0223,
                            "`for` needs an actuator command",
                            call.span,
                            what,
                        )
                        .with_help("write `actuator(args) for DURATION`, e.g. `drive(0.5, 0.5) for 1s`; to pause, use `wait`"),
                    );
                }
                let t = self.expr(duration);
                self.expect(&t, &Type::Duration, duration);
                self.check_duration_value(duration, "a `for` duration");
            }
            StmtKind::Wait(e) => {
                let t = self.expr(e);
                self.expect(&t, &Type::Duration, e);
                self.check_duration_value(e, "a `wait`");
            }
            StmtKind::WaitUntil(e) => {
                let t = self.expr(e);
                self.expect(&t, &Type::Bool, e);
            }
            StmtKind::If { cond, then, els } => {
                let t = self.expr(cond);
                self.expect(&t, &Type::Bool, cond);
                self.block(then);
                self.else_(els);
            }
            StmtKind::IfLet {
                name,
                value,
                then,
                els,
            } => {
                let t = self.expr(value);
                let inner = match t {
                    Type::Option(inner) => *inner,
                    Type::Error => Type::Error,
                    other => {
                        let help = if other == Type::NoneLit {
                            "`none` never matches: the then-block would never run".to_string()
                        } else {
                            format!("`if let` unwraps an `option<T>`; for a `{other}` use `let` or `if`")
                        };
                        self.emit(
                            Diagnostic::error(
                                Code::E0206,
                                "mismatched types",
                                value.span,
                                format!("expected an `option<T>`, found `{other}`"),
                            )
                            .with_help(help),
                        );
                        Type::Error
                    }
                };
                let mark = self.scope.len();
                self.bind_local(name, inner);
                self.block(then);
                self.truncate_scope(mark);
                self.else_(els);
            }
            StmtKind::Loop(body) => {
                self.block(body);
                if !self.has_yield(body) {
                    let kw = Span {
                        file: s.span.file,
                        start: s.span.start,
                        end: s.span.start.saturating_add(4).min(s.span.end),
                    };
                    self.emit(
                        Diagnostic::error(
                            Code::E0220,
                            "this `loop` has no yield point",
                            kw,
                            "nothing in the body lets time pass",
                        )
                        .with_label(
                            body.span,
                            "no `wait`, `for`, timed op call, `lock` or nested loop here",
                        )
                        .with_help("add a yield point inside the loop, e.g. `wait 100ms`"),
                    );
                }
            }
            StmtKind::Repeat { count, body } => {
                let t = self.expr(count);
                self.expect(&t, &Type::Int, count);
                self.check_count_value(count, "a `repeat` count");
                self.block(body);
            }
            StmtKind::Lock { resources, body } => {
                for r in resources {
                    match self.globals.get(r.name.as_str()).copied() {
                        Some(sym @ Symbol::Device(_)) => {
                            self.out.names.insert(r.span, sym);
                        }
                        Some(other) => {
                            let d = self
                                .wrong_kind(r, other, "a device")
                                .with_help("`lock` takes devices (the platform's `device`s)");
                            self.emit(d);
                        }
                        None => self.undefined(r, "device", &["device"]),
                    }
                }
                let list = match (resources.first(), resources.last()) {
                    (Some(a), Some(b)) => a.span.to(b.span),
                    _ => s.span,
                };
                self.lock_stack.push(list);
                self.block(body);
                self.lock_stack.pop();
            }
            StmtKind::Goto(target) => match self.states.get(target.name.as_str()).copied() {
                Some(to) => {
                    self.out.names.insert(target.span, Symbol::State(to));
                    self.gotos.push((self.current_state, to));
                    if let Some(lock) = self.lock_stack.last().copied() {
                        self.emit(
                            Diagnostic::warning(
                                Code::W0402,
                                "`goto` inside a `lock`",
                                s.span,
                                "the state switches at the end of the tick",
                            )
                            .with_label(lock, "the lock is released when the state switches at the end of the tick")
                            .with_help("move the `goto` after the `lock` block so the critical section ends where it reads"),
                        );
                    }
                }
                None => {
                    let help = self.unknown_state_help(&target.name);
                    self.emit(
                        Diagnostic::error(
                            Code::E0219,
                            format!("`goto` to an unknown state `{}`", target.name),
                            target.span,
                            "no such state in this program",
                        )
                        .with_help(help),
                    );
                }
            },
        }
    }

    /// Help for a `goto` to an unknown state: the closest state (within the did-you-mean
    /// budget) or the states there are, at most [`LISTED_STATES`] of them so that a program of
    /// thousands of states and bad `goto`s does not print each list in full.
    fn unknown_state_help(&mut self, name: &str) -> String {
        let n = self.states.len() as u64;
        let mut cands: Vec<&str> = Vec::new();
        if self.suggest_budget >= n {
            self.suggest_budget -= n;
            cands = self.states.keys().copied().collect();
            cands.sort_unstable();
        }
        let sugg =
            super::suggest::closest_within(name, cands.iter().copied(), &mut self.suggest_budget);
        if let Some(s) = sugg {
            return format!("did you mean `{s}`?");
        }
        if self.states.is_empty() {
            return "declare the state first".to_string();
        }
        if cands.is_empty() {
            cands = self.state_names.iter().map(|s| s.name.as_str()).collect();
            cands.truncate(LISTED_STATES);
            cands.sort_unstable();
        }
        let shown = cands.len().min(LISTED_STATES);
        let mut list = cands[..shown].join(", ");
        if self.states.len() > shown {
            list.push_str(&format!(" and {} more", self.states.len() - shown));
        }
        format!("the states are {list}")
    }

    fn else_(&mut self, els: &'a Option<Box<ast::Else>>) {
        match els.as_deref() {
            None => {}
            Some(ast::Else::Block(b)) => self.block(b),
            Some(ast::Else::If(s)) => self.stmt(s),
        }
    }

    /// The assignment target's type (rule T-20): vars and locals only.
    fn assign_target(&mut self, target: &'a ast::Ident) -> Option<Type> {
        if let Some(li) = self.lookup_local(&target.name) {
            self.out.names.insert(target.span, Symbol::Local(li));
            return self.locals.get(li).map(|l| l.ty.clone());
        }
        match self.globals.get(target.name.as_str()).copied() {
            Some(sym @ Symbol::Var(i)) => {
                self.out.names.insert(target.span, sym);
                let t = self.vars.get(i).cloned().unwrap_or(Type::Error);
                if let Type::Stack(..) = t {
                    self.emit(
                        Diagnostic::error(
                            Code::E0215,
                            format!("the stack `{}` is not a value", target.name),
                            target.span,
                            "cannot assign a whole stack",
                        )
                        .with_help(format!(
                            "change it with `{0}.push(x)` and `{0}.pop()`",
                            target.name
                        )),
                    );
                    return None;
                }
                Some(t)
            }
            Some(sym) => {
                self.out.names.insert(target.span, sym);
                let kind = super::checker::kind_word(sym);
                let help = match sym {
                    Symbol::PlatformParam(_) | Symbol::ProgramParam(_) => {
                        "params are fixed for a run (set them with `--set`); declare a `var` to change a value".to_string()
                    }
                    Symbol::Sensor(_) => "sensors are read-only: the robot's body sets them each tick".to_string(),
                    _ => "only vars and locals can be assigned".to_string(),
                };
                let mut d = Diagnostic::error(
                    Code::E0213,
                    format!("cannot assign to {kind} `{}`", target.name),
                    target.span,
                    format!(
                        "`{}` is {} {kind}",
                        target.name,
                        super::checker::article(kind)
                    ),
                )
                .with_help(help);
                if let Some(at) = self.decl.get(&sym) {
                    d = d.with_label(
                        *at,
                        format!("declared as {} {kind} here", super::checker::article(kind)),
                    );
                }
                self.emit(d);
                None
            }
            None => {
                self.undefined(target, "var or local", &["var", "local"]);
                None
            }
        }
    }

    /// Whether a block holds a yield point (rule W-7): `wait`, `wait until`, a `for`
    /// command, a timed op call, a `lock`, or a nested loop.
    fn has_yield(&self, b: &ast::Block) -> bool {
        self.stmts_yield(&b.stmts)
    }

    fn stmts_yield(&self, stmts: &[ast::Stmt]) -> bool {
        stmts.iter().any(|s| match &s.kind {
            StmtKind::Wait(_)
            | StmtKind::WaitUntil(_)
            | StmtKind::For { .. }
            | StmtKind::Loop(_)
            | StmtKind::Repeat { .. }
            | StmtKind::Lock { .. } => true,
            StmtKind::Let { value: e, .. }
            | StmtKind::Assign { value: e, .. }
            | StmtKind::Expr(e) => self.is_timed_call(e),
            StmtKind::If { then, els, .. } | StmtKind::IfLet { then, els, .. } => {
                self.has_yield(then)
                    || match els.as_deref() {
                        None => false,
                        Some(ast::Else::Block(b)) => self.has_yield(b),
                        Some(ast::Else::If(s)) => self.stmts_yield(std::slice::from_ref(s)),
                    }
            }
            StmtKind::Goto(_) => false,
        })
    }

    fn is_timed_call(&self, e: &ast::Expr) -> bool {
        match &e.kind {
            ExprKind::Call { callee, .. } => match self.globals.get(callee.name.as_str()) {
                Some(Symbol::Op(i)) => self.ops.get(*i).is_some_and(|o| o.timed),
                _ => false,
            },
            _ => false,
        }
    }
}
