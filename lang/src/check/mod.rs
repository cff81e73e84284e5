//! Name resolution, types with units, and well-formedness: AST in, [`CheckedProgram`] out.
//!
//! Owns rules T-n and W-n of `docs/spec.md` and codes E02xx, W0401-W0403. Knows the AST and
//! the stdlib; must not know the IR, the analysis or the runtime.
//!
//! The checked program is the AST plus side tables: the type of every expression (by
//! [`ExprId`](crate::syntax::ast::ExprId)) and what every name refers to (by the span of the
//! identifier). Indices in a [`Symbol`] are declaration order among members of the same kind (the i-th `sensor` of the
//! platform is `Sensor(i)`), which is also the order the IR uses.

mod checker;
mod constval;
mod driver;
mod expr;
pub mod idmap;
mod stmt;
pub mod suggest;

pub use checker::MAX_STACK;
pub use driver::{check_parsed, check_path, check_str, Compilation};
pub use expr::fits;

use crate::source::Span;
use crate::syntax::ast;
use crate::types::Type;
use idmap::{ExprTypes, IdMap};

/// Builtin functions callable in expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Builtin {
    /// `distance(a: pos|pose, b: pos|pose) -> length`
    Distance,
    /// `bearing(from: pose, to: pos) -> angle`, relative to the heading, in (-pi, pi]
    Bearing,
    /// `abs(x)` for any numeric type
    Abs,
    /// `min(a, b)`, `max(a, b)`: same numeric type
    Min,
    Max,
    /// `random(lo, hi)`: uniform in [lo, hi), same numeric type (int: lo..hi-1)
    Random,
    /// `clamp(x, lo, hi)`
    Clamp,
}

impl Builtin {
    pub fn from_name(name: &str) -> Option<Builtin> {
        Some(match name {
            "distance" => Builtin::Distance,
            "bearing" => Builtin::Bearing,
            "abs" => Builtin::Abs,
            "min" => Builtin::Min,
            "max" => Builtin::Max,
            "random" => Builtin::Random,
            "clamp" => Builtin::Clamp,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            Builtin::Distance => "distance",
            Builtin::Bearing => "bearing",
            Builtin::Abs => "abs",
            Builtin::Min => "min",
            Builtin::Max => "max",
            Builtin::Random => "random",
            Builtin::Clamp => "clamp",
        }
    }
}

/// Stack methods: `s.empty() s.full() s.len() s.top() s.push(x) s.pop()`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum StackMethod {
    Empty,
    Full,
    Len,
    Top,
    Push,
    Pop,
}

impl StackMethod {
    pub fn from_name(name: &str) -> Option<StackMethod> {
        Some(match name {
            "empty" => StackMethod::Empty,
            "full" => StackMethod::Full,
            "len" => StackMethod::Len,
            "top" => StackMethod::Top,
            "push" => StackMethod::Push,
            "pop" => StackMethod::Pop,
            _ => return None,
        })
    }
}

/// What a name refers to. Indices: see the module docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Symbol {
    Sensor(usize),
    Actuator(usize),
    Device(usize),
    PlatformParam(usize),
    Op(usize),
    ProgramParam(usize),
    Var(usize),
    State(usize),
    /// `(state, behavior)`
    Behavior(usize, usize),
    /// Index into the enclosing behavior's [`CheckedBehavior::locals`].
    Local(usize),
    Builtin(Builtin),
    StackMethod(StackMethod),
}

/// A local (`let x`, `if let x = ...`, or a `repeat` counter the checker does not create) of one
/// behavior, numbered in source order of declaration.
#[derive(Clone, Debug, PartialEq)]
pub struct Local {
    pub name: String,
    pub ty: Type,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct CheckedBehavior {
    pub locals: Vec<Local>,
}

/// A program (or a platform alone) that passed checking with no errors.
#[derive(Clone, Debug)]
pub struct CheckedProgram {
    /// The platform the program runs on (or the only platform of a platform-only file).
    pub platform: ast::Platform,
    /// `None` when the checked file declares only platforms.
    pub program: Option<ast::Program>,
    /// Type of every expression in the platform and the program.
    pub types: ExprTypes,
    /// Every identifier *use* (names in expressions, assignment targets, `goto` targets,
    /// `uses`, `preserves`, `lock`, `resource` and call callees), keyed by its span.
    /// Declarations are not in it.
    pub names: IdMap<Span, Symbol>,
    /// Per `(state, behavior)`: its locals. Binding sites of locals (`let x`, `if let x`) are
    /// in `names` too, as `Symbol::Local(i)`.
    pub behaviors: IdMap<(usize, usize), CheckedBehavior>,
}

impl CheckedProgram {
    pub fn type_of(&self, e: &ast::Expr) -> &Type {
        self.types.get(&e.id).unwrap_or(&Type::Error)
    }
    pub fn symbol(&self, id: &ast::Ident) -> Option<Symbol> {
        self.names.get(&id.span).copied()
    }
}
