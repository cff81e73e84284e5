//! The abstract syntax tree of MBL, exactly as written (after parsing, before any checking).
//!
//! Every node has a `span`. Expressions also have an [`ExprId`], unique within one parse of one
//! file set, so later stages keep side tables (types, resolutions) without a second tree.
//! `PartialEq` on the AST ignores nothing, spans and ids included: a test that compares trees
//! modulo spans compares a printed form (the formatter's text, or a test's own printer as in
//! `lang/tests/syntax_parse.rs`) or clears the spans first (`lang/tests/syntax_roundtrip.rs`).

use crate::source::Span;

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// One parsed `.mbl` file.
#[derive(Clone, Debug, PartialEq)]
pub struct File {
    pub items: Vec<Item>,
    /// Every `//` and `///` comment, in source order, so the formatter can keep them.
    pub comments: Vec<Comment>,
    /// Byte offset of the first line of each run of blank lines, so the formatter can keep
    /// the user's grouping of members and statements.
    pub blank_lines: Vec<u32>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Comment {
    /// The text including the leading `//` or `///`, without the newline; or a whole block
    /// comment from `/*` to `*/` (newlines included, verbatim).
    pub text: String,
    /// Nothing but whitespace precedes the comment on its line (else it trails code).
    pub own_line: bool,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Import(Import),
    Platform(Platform),
    Program(Program),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Import {
    /// The string between the quotes: `mindart` (stdlib) or `path/to/file.mbl`.
    pub path: String,
    pub path_span: Span,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Platform {
    pub name: Ident,
    pub members: Vec<PlatformMember>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum PlatformMember {
    Sensor(SensorDecl),
    Actuator(ActuatorDecl),
    Device(DeviceDecl),
    Param(ParamDecl),
    Op(OpDecl),
}

/// `sensor ir_front: bool`
#[derive(Clone, Debug, PartialEq)]
pub struct SensorDecl {
    pub name: Ident,
    pub ty: TypeExpr,
    pub span: Span,
}

/// `actuator drive(left: real, right: real)`
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorDecl {
    pub name: Ident,
    pub params: Vec<FormalParam>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct FormalParam {
    pub name: Ident,
    pub ty: TypeExpr,
    pub span: Span,
}

/// `device turret stateful [restore 300ms]`
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceDecl {
    pub name: Ident,
    pub stateful: bool,
    /// Time to restore the device's state on resume (`preserves`); 0 when absent.
    pub restore: Option<Expr>,
    pub span: Span,
}

/// `param localize_time: duration = 5s` (in a platform or a program)
#[derive(Clone, Debug, PartialEq)]
pub struct ParamDecl {
    pub name: Ident,
    pub ty: TypeExpr,
    pub default: Expr,
    pub span: Span,
}

/// `op localize() -> option<pose> uses camera, turret takes localize_time atomic`
#[derive(Clone, Debug, PartialEq)]
pub struct OpDecl {
    pub name: Ident,
    pub params: Vec<FormalParam>,
    pub ret: Option<TypeExpr>,
    /// Devices and actuators the op uses.
    pub uses: Vec<Ident>,
    /// Upper bound on the op's duration; an op without `takes` is instantaneous.
    pub takes: Option<Expr>,
    pub atomic: bool,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub name: Ident,
    pub platform: Ident,
    pub members: Vec<ProgramMember>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ProgramMember {
    Param(ParamDecl),
    Var(VarDecl),
    Resource(ResourceDecl),
    State(StateDecl),
}

/// `var seen: stack<pos, 3>` / `var fix: option<pose> = none`
#[derive(Clone, Debug, PartialEq)]
pub struct VarDecl {
    pub name: Ident,
    pub ty: TypeExpr,
    pub init: Option<Expr>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    None,
    Inherit,
    Ceiling,
}

impl Protocol {
    pub fn as_str(self) -> &'static str {
        match self {
            Protocol::None => "none",
            Protocol::Inherit => "inherit",
            Protocol::Ceiling => "ceiling",
        }
    }
}

/// `resource camera: ceiling`
#[derive(Clone, Debug, PartialEq)]
pub struct ResourceDecl {
    pub device: Ident,
    pub protocol: Protocol,
    pub protocol_span: Span,
    pub span: Span,
}

/// `[initial] state FindTarget { behavior ... }`
#[derive(Clone, Debug, PartialEq)]
pub struct StateDecl {
    pub name: Ident,
    pub initial: bool,
    pub behaviors: Vec<Behavior>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Behavior {
    pub name: Ident,
    pub priority: u32,
    pub priority_span: Span,
    /// `None` only when the source omitted it (an error reported by the checker).
    pub trigger: Option<Trigger>,
    /// Max time from trigger to start.
    pub deadline: Option<Expr>,
    pub preserves: Vec<Ident>,
    pub body: Block,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Trigger {
    pub kind: TriggerKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TriggerKind {
    /// `when E`
    When(Expr),
    /// `every E [when E]`
    Every { period: Expr, when: Option<Expr> },
    /// `after D` (a constant duration)
    After(Expr),
    /// `always`
    Always,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub stmts: Vec<Stmt>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    /// `let x[: T] = E`
    Let {
        name: Ident,
        ty: Option<TypeExpr>,
        value: Expr,
    },
    /// `x = E`
    Assign { target: Ident, value: Expr },
    /// A call used as a statement: actuator, op, builtin or stack method.
    Expr(Expr),
    /// `actuator(args) for E`
    For { call: Expr, duration: Expr },
    /// `wait E`
    Wait(Expr),
    /// `wait until E`
    WaitUntil(Expr),
    /// `if E { } [else { } | else if ...]`
    If {
        cond: Expr,
        then: Block,
        els: Option<Box<Else>>,
    },
    /// `if let x = E { } [else ...]`
    IfLet {
        name: Ident,
        value: Expr,
        then: Block,
        els: Option<Box<Else>>,
    },
    /// `loop { }`
    Loop(Block),
    /// `repeat E { }`
    Repeat { count: Expr, body: Block },
    /// `lock D, ... { }`
    Lock { resources: Vec<Ident>, body: Block },
    /// `goto STATE`
    Goto(Ident),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Else {
    Block(Block),
    /// `else if ...` / `else if let ...`: the statement is an `If` or `IfLet`.
    If(Stmt),
}

/// Unique id of an expression node within one compilation (assigned by the parser).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct ExprId(pub u32);

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub id: ExprId,
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Unit {
    M,
    Cm,
    Mm,
    S,
    Ms,
    /// Minutes (60 s).
    Min,
    /// Hours (3600 s).
    H,
    Deg,
    Rad,
}

impl Unit {
    pub fn as_str(self) -> &'static str {
        match self {
            Unit::M => "m",
            Unit::Cm => "cm",
            Unit::Mm => "mm",
            Unit::S => "s",
            Unit::Ms => "ms",
            Unit::Min => "min",
            Unit::H => "h",
            Unit::Deg => "deg",
            Unit::Rad => "rad",
        }
    }
    pub fn from_suffix(s: &str) -> Option<Unit> {
        Some(match s {
            "m" => Unit::M,
            "cm" => Unit::Cm,
            "mm" => Unit::Mm,
            "s" => Unit::S,
            "ms" => Unit::Ms,
            "min" => Unit::Min,
            "h" => Unit::H,
            "deg" => Unit::Deg,
            "rad" => Unit::Rad,
            _ => return None,
        })
    }
    /// Factor to the SI base of the unit's dimension (m, s, rad).
    pub fn to_si(self) -> f64 {
        match self {
            Unit::M | Unit::S | Unit::Rad => 1.0,
            Unit::Cm => 0.01,
            Unit::Mm | Unit::Ms => 0.001,
            Unit::Min => 60.0,
            Unit::H => 3600.0,
            Unit::Deg => std::f64::consts::PI / 180.0,
        }
    }
    /// Every unit suffix, as S-4 lists them.
    pub const ALL: [Unit; 9] = [
        Unit::M,
        Unit::Cm,
        Unit::Mm,
        Unit::S,
        Unit::Ms,
        Unit::Min,
        Unit::H,
        Unit::Deg,
        Unit::Rad,
    ];
    /// A quantity written outside MBL source (a command-line option, a script): a number with
    /// an optional fraction and sign, then, glued or after spaces, one of the S-4 suffixes
    /// (`250ms`, `1.5 h`). `None` when the number or the suffix is not one.
    pub fn parse_quantity(text: &str) -> Option<(f64, Unit)> {
        let t = text.trim();
        let at = t.find(|c: char| c.is_ascii_alphabetic())?;
        let (num, suffix) = t.split_at(at);
        let v: f64 = num.trim().parse().ok()?;
        Some((v, Unit::from_suffix(suffix)?))
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnOp {
    Not,
    Neg,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinOp {
    Or,
    And,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Add,
    Sub,
    Mul,
    Div,
}

impl BinOp {
    pub fn as_str(self) -> &'static str {
        match self {
            BinOp::Or => "or",
            BinOp::And => "and",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
        }
    }
    /// Binding strength: higher binds tighter. `or` 1, `and` 2, comparisons 3, `+ -` 4, `* /` 5.
    pub fn precedence(self) -> u8 {
        match self {
            BinOp::Or => 1,
            BinOp::And => 2,
            BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => 3,
            BinOp::Add | BinOp::Sub => 4,
            BinOp::Mul | BinOp::Div => 5,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// `3`
    Int(i64),
    /// `0.8`
    Real(f64),
    /// `0.5m`, `200ms`, `90deg`: the number as written and its unit.
    Quantity {
        value: f64,
        unit: Unit,
    },
    Bool(bool),
    /// `none`
    None,
    /// `#red`: a color literal (the name without `#`).
    Color(String),
    /// `(x, y)` is a pos; `(x, y, theta)` is a pose.
    Tuple(Vec<Expr>),
    /// `(e)`: kept so the formatter reproduces the source.
    Paren(Box<Expr>),
    /// A name: a sensor, param, var or local.
    Name(Ident),
    /// `e.x`, `e.y`, `e.theta`
    Field {
        base: Box<Expr>,
        field: Ident,
    },
    Unary {
        op: UnOp,
        operand: Box<Expr>,
    },
    Binary {
        op: BinOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// `f(args)`: an actuator, op or builtin.
    Call {
        callee: Ident,
        args: Vec<Expr>,
    },
    /// `recv.method(args)`: stack methods.
    Method {
        recv: Box<Expr>,
        method: Ident,
        args: Vec<Expr>,
    },
}

/// A type as written.
#[derive(Clone, Debug, PartialEq)]
pub struct TypeExpr {
    pub kind: TypeExprKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TypeExprKind {
    /// `bool int real length duration angle pos pose color` (or an unknown name, reported later)
    Named(Ident),
    /// `option<T>`
    Option(Box<TypeExpr>),
    /// `stack<T, N>`
    Stack {
        elem: Box<TypeExpr>,
        capacity: u32,
        capacity_span: Span,
    },
}
