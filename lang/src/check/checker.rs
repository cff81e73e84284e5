//! The checker proper for one platform (and the program on it): the global namespace, type
//! expressions, and declarations. Expressions live in `expr.rs`, statements, behaviors and
//! states in `stmt.rs`. Knows the AST and the output tables; not files, imports or the IR.

use super::idmap::{ExprTypes, IdMap};
use super::{CheckedBehavior, Local, Symbol};
use crate::codes::Code;
use crate::diag::{Applicability, Diagnostic};
use crate::source::Span;
use crate::syntax::ast::{self, TypeExpr, TypeExprKind};
use crate::types::Type;
use std::collections::HashMap;

/// The largest stack capacity a `var` may declare (rule T-14): the firmware keeps every stack
/// in static RAM, and the Handyboard had 32 KB for everything.
pub const MAX_STACK: u32 = 64;

/// The side tables every check fills: shared by all platforms and the program of a compilation.
#[derive(Default)]
pub struct Tables {
    pub diags: Vec<Diagnostic>,
    pub types: ExprTypes,
    pub names: IdMap<Span, Symbol>,
    pub behaviors: IdMap<(usize, usize), CheckedBehavior>,
}

/// The signature of a timed operation.
#[derive(Clone, Debug)]
pub struct OpSig {
    pub params: Vec<Type>,
    pub ret: Option<Type>,
    /// Has a `takes`: calling it is a yield point.
    pub timed: bool,
}

/// Where a type expression appears: decides whether a stack is allowed.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum TypeSite {
    Var,
    Other(&'static str),
}

/// What names a constant expression (param defaults, `takes`, `restore`, `deadline`, var
/// initializers) may read: literals and params, and for a param default only the params
/// declared before it (rule T-16).
#[derive(Clone, Copy, Debug)]
pub struct ConstRule {
    /// What must be constant, for messages: "a `deadline`", "a param default".
    pub what: &'static str,
    pub platform_params: usize,
    pub program_params: usize,
}

#[derive(Clone, Copy, Debug)]
pub enum Mode {
    /// Read at run time: sensors, vars and locals allowed.
    Runtime,
    Const(ConstRule),
}

pub struct Checker<'a, 't> {
    pub out: &'t mut Tables,
    pub platform: &'a ast::Platform,
    pub program: Option<&'a ast::Program>,
    /// The value/callable namespace: platform members, program params and vars.
    pub globals: HashMap<&'a str, Symbol>,
    /// Where each global is declared (name span), for secondary labels.
    pub decl: IdMap<Symbol, Span>,
    pub sensors: Vec<Type>,
    pub actuators: Vec<Vec<Type>>,
    /// `(name, stateful)`
    pub devices: Vec<(&'a str, bool)>,
    pub platform_params: Vec<Type>,
    pub ops: Vec<OpSig>,
    pub program_params: Vec<Type>,
    pub vars: Vec<Type>,
    pub states: HashMap<&'a str, usize>,
    pub state_names: Vec<&'a ast::Ident>,
    pub mode: Mode,
    // Per behavior, while checking its body.
    pub locals: Vec<Local>,
    /// Visible locals, innermost last. Change it only through [`Checker::push_local`] and
    /// [`Checker::truncate_scope`], which keep `visible` in step.
    pub scope: Vec<ScopeEntry<'a>>,
    /// The innermost visible local of each name: lookups are O(1) and entering or leaving a
    /// scope allocates nothing, so a behavior with 100,000 locals checks in linear time.
    pub visible: HashMap<&'a str, usize>,
    /// Did-you-mean work left for this compilation, in edit-distance cells
    /// ([`super::suggest::SUGGEST_BUDGET`]).
    pub suggest_budget: u64,
    /// Spans of the enclosing `lock` resource lists.
    pub lock_stack: Vec<Span>,
    /// `(from state, to state)` for every `goto`.
    pub gotos: Vec<(usize, usize)>,
    pub current_state: usize,
}

/// One visible local: its name, and the local of that name it hides, if any (visible again
/// when this one goes out of scope).
pub struct ScopeEntry<'a> {
    pub name: &'a str,
    pub shadowed: Option<usize>,
}

pub fn kind_word(sym: Symbol) -> &'static str {
    match sym {
        Symbol::Sensor(_) => "sensor",
        Symbol::Actuator(_) => "actuator",
        Symbol::Device(_) => "device",
        Symbol::PlatformParam(_) | Symbol::ProgramParam(_) => "param",
        Symbol::Op(_) => "op",
        Symbol::Var(_) => "var",
        Symbol::State(_) => "state",
        Symbol::Behavior(..) => "behavior",
        Symbol::Local(_) => "local",
        Symbol::Builtin(_) => "builtin function",
        Symbol::StackMethod(_) => "stack method",
    }
}

impl<'a, 't> Checker<'a, 't> {
    pub fn new(out: &'t mut Tables, platform: &'a ast::Platform) -> Self {
        Checker {
            out,
            platform,
            program: None,
            globals: HashMap::new(),
            decl: IdMap::default(),
            sensors: Vec::new(),
            actuators: Vec::new(),
            devices: Vec::new(),
            platform_params: Vec::new(),
            ops: Vec::new(),
            program_params: Vec::new(),
            vars: Vec::new(),
            states: HashMap::new(),
            state_names: Vec::new(),
            mode: Mode::Runtime,
            locals: Vec::new(),
            scope: Vec::new(),
            visible: HashMap::new(),
            suggest_budget: super::suggest::SUGGEST_BUDGET,
            lock_stack: Vec::new(),
            gotos: Vec::new(),
            current_state: 0,
        }
    }

    /// The innermost visible local called `name`.
    pub fn lookup_local(&self, name: &str) -> Option<usize> {
        self.visible.get(name).copied()
    }

    /// Make local `i` visible as `name` (innermost); the local it hides, if any.
    pub fn push_local(&mut self, name: &'a str, i: usize) -> Option<usize> {
        let shadowed = self.visible.insert(name, i);
        self.scope.push(ScopeEntry { name, shadowed });
        shadowed
    }

    /// Leave the block that began when the scope was `mark` long.
    pub fn truncate_scope(&mut self, mark: usize) {
        while self.scope.len() > mark {
            let Some(e) = self.scope.pop() else {
                break;
            };
            match e.shadowed {
                Some(outer) => self.visible.insert(e.name, outer),
                None => self.visible.remove(e.name),
            };
        }
    }

    pub fn emit(&mut self, d: Diagnostic) {
        self.out.diags.push(d);
    }

    /// Declare a global; a second declaration of a name is E0203 with a label on the first.
    pub fn declare(&mut self, name: &'a ast::Ident, sym: Symbol) -> bool {
        if let Some(prev) = self.globals.get(name.name.as_str()).copied() {
            let first = self.decl.get(&prev).copied().unwrap_or(name.span);
            self.emit(duplicate(name, kind_word(sym), first, kind_word(prev)));
            return false;
        }
        self.globals.insert(&name.name, sym);
        self.decl.insert(sym, name.span);
        true
    }

    /// Resolve a written type (rules T-1, T-13, T-14).
    pub fn resolve_type(&mut self, te: &TypeExpr, site: TypeSite) -> Type {
        match &te.kind {
            TypeExprKind::Named(id) => match Type::from_name(&id.name) {
                Some(t) => t,
                None => {
                    let known = [
                        "bool", "int", "real", "length", "duration", "angle", "pos", "pose",
                        "color",
                    ];
                    let mut d = Diagnostic::error(
                        Code::E0205,
                        format!("unknown type `{}`", id.name),
                        id.span,
                        "not a type of MBL",
                    );
                    d = match super::suggest::closest(&id.name, known) {
                        Some(s) => d.with_help(format!("did you mean `{s}`?")).with_suggestion(
                            id.span,
                            s,
                            Applicability::MaybeIncorrect,
                        ),
                        None => d.with_help(
                            "the types are bool int real length duration angle pos pose color \
                             option<T> stack<T, N>",
                        ),
                    };
                    self.emit(d);
                    Type::Error
                }
            },
            TypeExprKind::Option(inner) => {
                let t = self.resolve_type(inner, TypeSite::Other("an option"));
                match t {
                    Type::Option(_) => {
                        self.emit(
                            Diagnostic::error(
                                Code::E0212,
                                "nested options are not allowed",
                                te.span,
                                "an option of an option",
                            )
                            .with_help(
                                "an option holds one value or none; use a single `option<T>`",
                            ),
                        );
                        Type::Error
                    }
                    Type::Error => Type::Error,
                    t => Type::Option(Box::new(t)),
                }
            }
            TypeExprKind::Stack {
                elem,
                capacity,
                capacity_span,
            } => {
                let el = self.resolve_type(elem, TypeSite::Other("a stack element"));
                if let TypeSite::Other(what) = site {
                    self.emit(
                        Diagnostic::error(
                            Code::E0212,
                            format!("a stack cannot be {what}"),
                            te.span,
                            "stacks live only in `var`s",
                        )
                        .with_help("declare the stack as a program `var` and use its methods"),
                    );
                    return Type::Error;
                }
                if *capacity < 1 || *capacity > MAX_STACK {
                    self.emit(
                        Diagnostic::error(
                            Code::E0212,
                            format!("stack capacity {capacity} is out of range"),
                            *capacity_span,
                            format!("must be between 1 and {MAX_STACK}"),
                        )
                        .with_help(
                            "the firmware keeps every stack in static memory: choose a capacity \
                             from 1 to 64",
                        ),
                    );
                    return Type::Error;
                }
                if el == Type::Error {
                    return Type::Error;
                }
                Type::Stack(Box::new(el), *capacity)
            }
        }
    }

    /// Collect the platform's declarations into the namespace (rule W-1, T-1), then check
    /// their types and constant expressions.
    pub fn check_platform(&mut self) {
        let p = self.platform;
        let mut counts = [0usize; 5];
        for m in &p.members {
            let (name, sym) = match m {
                ast::PlatformMember::Sensor(s) => (&s.name, Symbol::Sensor(counts[0])),
                ast::PlatformMember::Actuator(a) => (&a.name, Symbol::Actuator(counts[1])),
                ast::PlatformMember::Device(d) => (&d.name, Symbol::Device(counts[2])),
                ast::PlatformMember::Param(q) => (&q.name, Symbol::PlatformParam(counts[3])),
                ast::PlatformMember::Op(o) => (&o.name, Symbol::Op(counts[4])),
            };
            let k = match sym {
                Symbol::Sensor(_) => 0,
                Symbol::Actuator(_) => 1,
                Symbol::Device(_) => 2,
                Symbol::PlatformParam(_) => 3,
                _ => 4,
            };
            counts[k] += 1;
            // Index stays the declaration order even for a duplicate, so later members keep
            // the indices the IR gives them.
            if !self.declare(name, sym) {
                self.decl.entry(sym).or_insert(name.span);
            }
        }
        // Signatures first (ops and params may be used before their declaration).
        for m in &p.members {
            match m {
                ast::PlatformMember::Sensor(s) => {
                    let t = self.resolve_type(&s.ty, TypeSite::Other("a sensor's type"));
                    self.sensors.push(t);
                }
                ast::PlatformMember::Actuator(a) => {
                    let ts = self.formal_params(&a.params, "an actuator parameter");
                    self.actuators.push(ts);
                }
                ast::PlatformMember::Device(d) => self.devices.push((&d.name.name, d.stateful)),
                ast::PlatformMember::Param(q) => {
                    let t = self.resolve_type(&q.ty, TypeSite::Other("a param"));
                    self.platform_params.push(t);
                }
                ast::PlatformMember::Op(o) => {
                    let params = self.formal_params(&o.params, "an op parameter");
                    let ret = o
                        .ret
                        .as_ref()
                        .map(|r| self.resolve_type(r, TypeSite::Other("an op result")));
                    self.ops.push(OpSig {
                        params,
                        ret,
                        timed: o.takes.is_some(),
                    });
                }
            }
        }
        let mut param_i = 0;
        let all_platform = self.platform_params.len();
        for m in &p.members {
            match m {
                ast::PlatformMember::Param(q) => {
                    let ty = self
                        .platform_params
                        .get(param_i)
                        .cloned()
                        .unwrap_or(Type::Error);
                    self.const_expr(
                        &q.default,
                        &ty,
                        ConstRule {
                            what: "a param default",
                            platform_params: param_i,
                            program_params: 0,
                        },
                    );
                    param_i += 1;
                }
                ast::PlatformMember::Device(d) => {
                    if let Some(r) = &d.restore {
                        self.const_expr(
                            r,
                            &Type::Duration,
                            ConstRule {
                                what: "a `restore` time",
                                platform_params: all_platform,
                                program_params: 0,
                            },
                        );
                        self.check_duration_value(r, "a `restore` time");
                    }
                }
                ast::PlatformMember::Op(o) => {
                    for u in &o.uses {
                        match self.globals.get(u.name.as_str()).copied() {
                            Some(sym @ (Symbol::Device(_) | Symbol::Actuator(_))) => {
                                self.out.names.insert(u.span, sym);
                            }
                            Some(other) => {
                                let d = self.wrong_kind(u, other, "a device or an actuator");
                                self.emit(d.with_help(
                                    "`uses` lists the devices and actuators the op drives",
                                ));
                            }
                            None => {
                                self.undefined(u, "device or actuator", &["device", "actuator"])
                            }
                        }
                    }
                    if let Some(t) = &o.takes {
                        self.const_expr(
                            t,
                            &Type::Duration,
                            ConstRule {
                                what: "a `takes` bound",
                                platform_params: all_platform,
                                program_params: 0,
                            },
                        );
                        self.check_duration_value(t, "a `takes` bound");
                    }
                }
                _ => {}
            }
        }
    }

    fn formal_params(&mut self, ps: &'a [ast::FormalParam], what: &'static str) -> Vec<Type> {
        let mut seen: HashMap<&str, Span> = HashMap::new();
        let mut out = Vec::new();
        for fp in ps {
            if let Some(first) = seen.get(fp.name.name.as_str()) {
                let d = duplicate(&fp.name, "parameter", *first, "parameter");
                self.emit(d);
            } else {
                seen.insert(&fp.name.name, fp.name.span);
            }
            out.push(self.resolve_type(&fp.ty, TypeSite::Other(what)));
        }
        out
    }

    /// Check a constant expression against a type (rules T-15, T-16).
    pub fn const_expr(&mut self, e: &'a ast::Expr, ty: &Type, rule: ConstRule) {
        let saved = self.mode;
        self.mode = Mode::Const(rule);
        let found = self.expr(e);
        self.mode = saved;
        self.expect(&found, ty, e);
    }

    /// E0208: a name of the wrong kind where `expected` was needed.
    pub fn wrong_kind(&self, id: &ast::Ident, found: Symbol, expected: &str) -> Diagnostic {
        let kind = kind_word(found);
        let mut d = Diagnostic::error(
            Code::E0208,
            format!("expected {expected}, found {kind} `{}`", id.name),
            id.span,
            format!("this is {} {kind}", article(kind)),
        );
        if let Some(at) = self.decl.get(&found) {
            if *at != id.span {
                d = d.with_label(*at, format!("`{}` is declared here", id.name));
            }
        }
        d
    }

    /// E0204 with a "did you mean" over the globals of the given kinds.
    pub fn undefined(&mut self, id: &ast::Ident, what: &str, kinds: &[&str]) {
        let sugg = self.suggest_name(&id.name, kinds);
        let mut d = Diagnostic::error(
            Code::E0204,
            format!("cannot find {what} `{}`", id.name),
            id.span,
            "not found in this scope",
        );
        d = match sugg {
            Some(s) => d.with_help(format!("did you mean `{s}`?")).with_suggestion(
                id.span,
                s,
                Applicability::MaybeIncorrect,
            ),
            None => d.with_help(format!(
                "declare it first, or check the spelling of `{}`",
                id.name
            )),
        };
        self.emit(d);
    }
}

impl Checker<'_, '_> {
    /// The closest name of the given kinds to `name`, within this compilation's
    /// did-you-mean budget (gathering and sorting the candidates counts against it too).
    fn suggest_name(&mut self, name: &str, kinds: &[&str]) -> Option<String> {
        let locals = kinds.contains(&"local");
        let gather = self.globals.len() as u64 + if locals { self.scope.len() as u64 } else { 0 };
        if self.suggest_budget < gather {
            self.suggest_budget = 0;
            return None;
        }
        self.suggest_budget -= gather;
        let mut cands: Vec<&str> = self
            .globals
            .iter()
            .filter(|(_, s)| kinds.contains(&kind_word(**s)))
            .map(|(n, _)| *n)
            .collect();
        if locals {
            cands.extend(self.scope.iter().map(|e| e.name));
        }
        if kinds.contains(&"builtin function") {
            cands.extend(BUILTINS);
        }
        cands.sort_unstable();
        super::suggest::closest_within(name, cands.iter().copied(), &mut self.suggest_budget)
            .map(str::to_string)
    }
}

pub const BUILTINS: [&str; 7] = [
    "distance", "bearing", "abs", "min", "max", "random", "clamp",
];

pub fn article(word: &str) -> &'static str {
    match word.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => "an",
        _ => "a",
    }
}

/// E0203: a second declaration of a name.
pub fn duplicate(name: &ast::Ident, kind: &str, first: Span, first_kind: &str) -> Diagnostic {
    let scope = match kind {
        "state" => "states of a program must have distinct names",
        "behavior" => "behaviors of one state must have distinct names",
        "parameter" => "the parameters of one actuator or op must have distinct names",
        "platform" => "platforms of one compilation must have distinct names",
        "local" => "a local may not shadow a visible local, var, param or sensor",
        "resource" => "declare each device's lock protocol once",
        _ => "sensors, actuators, devices, params, ops and vars share one namespace",
    };
    Diagnostic::error(
        Code::E0203,
        format!("`{}` is declared twice", name.name),
        name.span,
        format!("this {kind} reuses the name"),
    )
    .with_label(
        first,
        format!(
            "first declared here as {} {first_kind}",
            article(first_kind)
        ),
    )
    .with_help(format!("rename one of them: {scope}"))
}
