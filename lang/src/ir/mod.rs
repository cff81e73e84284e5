//! The IR: one lowered form of a checked program, read by all three consumers — the hazard
//! analysis (`crate::analysis`), the interpreter (`mindart-runtime`) and the firmware emitter
//! (`crate::emit`). One meaning of a program, three readers.
//!
//! Shape (see `docs/ARCHITECTURE.md`, "The IR"):
//! - a [`Module`] holds the platform's interface (sensors, actuators, devices, ops), params with
//!   their values, vars, resources with protocols, and states;
//! - each [`BehaviorIr`] has flat, resumable code: `code[pc]` is an [`Instr`]; control flow is
//!   explicit jumps, so a behavior's position is one `pc` (the interpreter and the emitted
//!   firmware both keep exactly that). [`BehaviorIr::cfg`] gives the petgraph view, with yield
//!   edges marked, for the analysis;
//! - facts the analysis and the runtime both need are computed once by lowering and stored as
//!   plain data: the locks held at each instruction, critical sections with their worst-case
//!   duration (in whole ticks of the module's tick, by the timing model of [`timing`]),
//!   per-state ceilings.
//!
//! Must not know: the AST (beyond spans for diagnostics), the simulator, Rust code generation.

pub mod eval;
pub mod lower;
pub mod timing;

use crate::check::{Builtin, StackMethod};
use crate::source::Span;
use crate::syntax::ast::Protocol;
use crate::types::Type;
use serde::Serialize;

pub type SensorId = usize;
pub type ActuatorId = usize;
pub type DeviceId = usize;
pub type OpId = usize;
pub type ParamId = usize;
pub type VarId = usize;
pub type LocalId = usize;
pub type StateId = usize;
/// Index of a behavior within its state.
pub type BehaviorId = usize;
/// Index into [`BehaviorIr::code`].
pub type Pc = usize;

/// A run-time value. `Copy` and allocation-free so the tick loop never allocates.
/// Quantities (length, duration, angle) are `Num` in SI base units (m, s, rad).
/// `option<T>` is `None` or the inner value itself (nested options are rejected by the checker).
/// Stacks are not values: they live in var/local storage (see [`Place`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Value {
    Unit,
    Bool(bool),
    Int(i32),
    Num(f32),
    Pos(f32, f32),
    Pose(f32, f32, f32),
    Color(u8),
    None,
}

impl Value {
    pub fn as_bool(self) -> bool {
        matches!(self, Value::Bool(true))
    }
    /// Numeric view (`Int` widens).
    pub fn as_f32(self) -> f32 {
        match self {
            Value::Num(x) => x,
            Value::Int(i) => i as f32,
            _ => 0.0,
        }
    }
    pub fn as_i32(self) -> i32 {
        match self {
            Value::Int(i) => i,
            Value::Num(x) => x as i32,
            _ => 0,
        }
    }
    /// The value a fresh var or local of `ty` holds, and what `top()`/`pop()` of an empty stack
    /// give (rule D-stack in the spec): false, 0, 0.0, (0, 0), (0, 0, 0), color 0, none.
    pub fn zero(ty: &Type) -> Value {
        match ty {
            Type::Bool => Value::Bool(false),
            Type::Int => Value::Int(0),
            Type::Real | Type::Length | Type::Duration | Type::Angle => Value::Num(0.0),
            Type::Pos => Value::Pos(0.0, 0.0),
            Type::Pose => Value::Pose(0.0, 0.0, 0.0),
            Type::Color => Value::Color(0),
            Type::Option(_) | Type::NoneLit => Value::None,
            Type::Stack(..) | Type::Unit | Type::Error => Value::Unit,
        }
    }
}

/// Worst-case duration, in milliseconds, or unbounded (`loop`, `wait until`, a duration that
/// depends on sensors or vars).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum Bound {
    Ms(u64),
    Unbounded,
}

impl Bound {
    pub const ZERO: Bound = Bound::Ms(0);
    #[allow(clippy::should_implement_trait)]
    pub fn add(self, o: Bound) -> Bound {
        match (self, o) {
            (Bound::Ms(a), Bound::Ms(b)) => Bound::Ms(a.saturating_add(b)),
            _ => Bound::Unbounded,
        }
    }
    pub fn max(self, o: Bound) -> Bound {
        std::cmp::max(self, o)
    }
    pub fn times(self, n: u64) -> Bound {
        match self {
            Bound::Ms(a) => Bound::Ms(a.saturating_mul(n)),
            Bound::Unbounded if n == 0 => Bound::ZERO,
            Bound::Unbounded => Bound::Unbounded,
        }
    }
    pub fn is_bounded(self) -> bool {
        matches!(self, Bound::Ms(_))
    }
}

impl std::fmt::Display for Bound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Bound::Ms(ms) if ms % 1000 == 0 => write!(f, "{}s", ms / 1000),
            Bound::Ms(ms) => write!(f, "{ms}ms"),
            Bound::Unbounded => f.write_str("unbounded"),
        }
    }
}

/// Seconds (as MBL stores a duration) to whole milliseconds, the one rounding rule every
/// consumer uses (rule D-time): round half up, negative clamps to 0. Defined in
/// [`crate::sem::secs_to_ms`], which the firmware shares.
pub fn secs_to_ms(s: f32) -> u32 {
    crate::sem::secs_to_ms(s)
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Module {
    pub name: String,
    pub platform: PlatformIr,
    /// Platform params first (in declaration order), then program params.
    pub params: Vec<ParamIr>,
    pub vars: Vec<VarIr>,
    /// One entry per platform device, in device order (`none` when the program declares no
    /// `resource` for it).
    pub resources: Vec<ResourceIr>,
    pub states: Vec<StateIr>,
    pub initial: StateId,
    pub span: Span,
    /// Params referenced only where lowering folded them into numbers (`deadline`, `takes`,
    /// `restore`, other params' defaults), so the unused-param lint (W0412) still sees them.
    /// Sorted. Consumers other than the analysis can ignore it.
    pub folded_params: Vec<ParamId>,
    /// The tick length, ms, every duration of the analysis is counted in and the runtime's
    /// default `dt` (rule H-time: a `duration` param named `tick`, else 100 ms).
    pub tick_ms: u32,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlatformIr {
    pub name: String,
    pub sensors: Vec<SensorIr>,
    pub actuators: Vec<ActuatorIr>,
    pub devices: Vec<DeviceIr>,
    pub ops: Vec<OpIr>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SensorIr {
    pub name: String,
    pub ty: Type,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActuatorIr {
    pub name: String,
    pub params: Vec<(String, Type)>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeviceIr {
    pub name: String,
    pub stateful: bool,
    /// Time to restore the device on resume (`preserves`), from `restore E`; 0 if absent.
    pub restore_ms: u32,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OpIr {
    pub name: String,
    pub params: Vec<(String, Type)>,
    pub ret: Option<Type>,
    pub devices: Vec<DeviceId>,
    pub actuators: Vec<ActuatorId>,
    /// `takes` evaluated with the module's param values; 0 when the op has no `takes`.
    pub takes_ms: u32,
    pub atomic: bool,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ParamOrigin {
    Platform,
    Program,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamIr {
    pub name: String,
    pub ty: Type,
    /// The default, or the value given with `--set name=value`.
    pub value: Value,
    pub origin: ParamOrigin,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VarIr {
    pub name: String,
    pub ty: Type,
    /// Initial value (for a stack: the empty stack, `Value::Unit`).
    pub init: Value,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResourceIr {
    pub device: DeviceId,
    pub protocol: Protocol,
    /// The `resource` declaration, if any.
    pub span: Option<Span>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StateIr {
    pub name: String,
    pub initial: bool,
    /// In source order (not priority order).
    pub behaviors: Vec<BehaviorIr>,
    /// Per device: ceiling(R) in this state, the highest base priority of a behavior of this
    /// state that locks it (`None` when no behavior of the state locks it).
    pub ceilings: Vec<Option<u32>>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Trigger {
    When(Expr),
    /// `every period [when cond]`: ready at most once per period (rule D-3).
    Every {
        period: Expr,
        when: Option<Expr>,
    },
    /// `after D`: ready once per state entry, from the first tick at least `delay_ms` after
    /// the entry (rule D-3); `D` is constant, folded with the module's param values.
    After {
        delay_ms: u32,
    },
    Always,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BehaviorIr {
    pub name: String,
    pub priority: u32,
    pub trigger: Trigger,
    /// Max time from trigger to start, evaluated with the module's param values.
    pub deadline_ms: Option<u32>,
    pub preserves: Vec<DeviceId>,
    pub locals: Vec<LocalIr>,
    pub code: Vec<Instr>,
    /// `spans[pc]`: the source statement `code[pc]` comes from.
    pub spans: Vec<Span>,
    /// `held[pc]`: the devices lexically locked at `code[pc]` (before it executes), sorted.
    pub held: Vec<Vec<DeviceId>>,
    /// The `lock` regions, outermost first.
    pub sections: Vec<CriticalSection>,
    /// Devices the behavior uses (through ops) anywhere, sorted.
    pub devices_used: Vec<DeviceId>,
    /// Devices the behavior locks anywhere, sorted.
    pub devices_locked: Vec<DeviceId>,
    /// Actuators the behavior commands (directly or through ops), sorted.
    pub actuators_used: Vec<ActuatorId>,
    /// Worst-case duration of the whole body when run without preemption or blocking: the
    /// most tick boundaries from its start to its end, in ms (rule H-time).
    pub wcet: Bound,
    pub span: Span,
    pub name_span: Span,
    pub priority_span: Span,
    pub deadline_span: Option<Span>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LocalIr {
    pub name: String,
    pub ty: Type,
}

/// A `lock D, ... { }` region: `code[start]` is its [`Instr::Lock`], `code[end]` its
/// [`Instr::Unlock`] (the region's own instructions are `start+1 .. end`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriticalSection {
    pub resources: Vec<DeviceId>,
    /// Devices already held when this section's lock is taken (nesting), sorted.
    pub outer: Vec<DeviceId>,
    pub start: Pc,
    pub end: Pc,
    /// Worst-case time from taking the lock to releasing it, without preemption or blocking:
    /// the most tick boundaries between them, in ms (a whole number of ticks; rule H-time).
    pub wcet: Bound,
    /// Preemption points inside the section (rule H-time): where the holder can be preempted
    /// while holding (a timed wait or `for`, a non-atomic timed op, a loop back-edge, an inner
    /// lock).
    pub yields: Vec<Pc>,
    /// Span of the `lock` statement's resource list (for labels).
    pub span: Span,
}

/// Where a value is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Place {
    Var(VarId),
    Local(LocalId),
}

/// One instruction. Those marked *yield point* may end the behavior's execution for the tick
/// (rules D-8 and H-time); all others run to the next instruction in the same tick. Which ones do,
/// for how many ticks, and whether they are preemption points is decided in one place, the
/// timing model ([`timing::Clock::instr`]), which every reader consults.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Instr {
    /// `x = e` / `let x = e`
    Assign {
        place: Place,
        value: Expr,
    },
    /// `actuator(args)`: latch a command.
    Command {
        actuator: ActuatorId,
        args: Vec<Expr>,
    },
    /// `actuator(args) for d` — *yield point*: latch, then wait `d` (wall clock). On resume after
    /// preemption the same command is latched again for the remaining time.
    CommandFor {
        actuator: ActuatorId,
        args: Vec<Expr>,
        duration: Expr,
    },
    /// Call an op — *yield point* while it runs (an op with `takes_ms == 0` completes in the
    /// same tick). The result, if any, goes to `dest`. An atomic op keeps its behavior the winner
    /// until it ends; a non-atomic op in progress is aborted when its behavior is preempted and
    /// started again on resume (rule D-15).
    Call {
        op: OpId,
        args: Vec<Expr>,
        dest: Option<Place>,
    },
    /// `s.push(x)` (ignored when the stack is full)
    Push {
        stack: Place,
        value: Expr,
    },
    /// `s.pop()` / `x = s.pop()` (the zero value when empty)
    Pop {
        stack: Place,
        dest: Option<Place>,
    },
    /// `wait d` — *yield point* (wall clock).
    Wait {
        duration: Expr,
    },
    /// `wait until c` — *yield point* each tick `c` is false.
    WaitUntil {
        cond: Expr,
    },
    Jump {
        target: Pc,
    },
    /// Go to `then` if `cond` holds, else to `els`.
    Branch {
        cond: Expr,
        then: Pc,
        els: Pc,
    },
    /// `if let x = value`: if `value` is not none, store it in `bind` and go to `some`, else to
    /// `none`.
    BranchSome {
        value: Expr,
        bind: LocalId,
        some: Pc,
        none: Pc,
    },
    /// Loop back-edge of `loop` or `repeat` — *yield point*: execution resumes at `target` on
    /// the next tick (rule D-17), so no loop can starve the tick.
    Yield {
        target: Pc,
    },
    /// Take all `resources` at once or none — *yield point* when any is held by another
    /// behavior (the behavior becomes blocked on it).
    Lock {
        resources: Vec<DeviceId>,
    },
    /// Release the resources of the matching `Lock`.
    Unlock {
        resources: Vec<DeviceId>,
    },
    /// `goto S`: the behavior finishes now and the state switches at the end of the tick.
    Goto {
        state: StateId,
    },
    /// End of the body: the behavior finishes and becomes idle.
    End,
}

impl Instr {
    /// Successor pcs in the control-flow graph.
    pub fn successors(&self, pc: Pc) -> Vec<Pc> {
        match self {
            Instr::Jump { target } | Instr::Yield { target } => vec![*target],
            Instr::Branch { then, els, .. } => vec![*then, *els],
            Instr::BranchSome { some, none, .. } => vec![*some, *none],
            Instr::Goto { .. } | Instr::End => vec![],
            Instr::Assign { .. }
            | Instr::Command { .. }
            | Instr::CommandFor { .. }
            | Instr::Call { .. }
            | Instr::Push { .. }
            | Instr::Pop { .. }
            | Instr::Wait { .. }
            | Instr::WaitUntil { .. }
            | Instr::Lock { .. }
            | Instr::Unlock { .. } => vec![pc + 1],
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum EdgeKind {
    /// Control passes within the same tick.
    Flow,
    /// Control may pass only after the behavior yields (a later tick).
    Yield,
}

impl BehaviorIr {
    /// The control-flow graph: one node per pc (node index == pc), edges marked by whether
    /// they leave an instruction that can end the turn (the timing model's `ends_turn`).
    pub fn cfg(&self, clock: &timing::Clock) -> petgraph::graph::DiGraph<Pc, EdgeKind> {
        let mut g = petgraph::graph::DiGraph::with_capacity(self.code.len(), self.code.len() + 4);
        for pc in 0..self.code.len() {
            g.add_node(pc);
        }
        for (pc, ins) in self.code.iter().enumerate() {
            let kind = if clock.instr(ins).ends_turn {
                EdgeKind::Yield
            } else {
                EdgeKind::Flow
            };
            for s in ins.successors(pc) {
                if s < self.code.len() {
                    g.add_edge(
                        petgraph::graph::NodeIndex::new(pc),
                        petgraph::graph::NodeIndex::new(s),
                        kind,
                    );
                }
            }
        }
        g
    }
}

/// A typed, resolved expression. Pure except for `random` (which draws from the robot's
/// random stream, left to right).
///
/// `ty` is the expression's *representation type*, decided once by lowering: the value it
/// evaluates to is of exactly that shape (`Int` → `Value::Int`, `Real` and quantities →
/// `Value::Num`, `Bool`, `Pos`, `Pose`, `Color`, an option → `Value::None` or its inner
/// value's shape). Lowering inserts [`ExprKind::Convert`] wherever a value changes
/// representation (int → real, pose → pos, a plain value → an option), so the operands of an
/// arithmetic operator, a comparison or a numeric builtin always have one representation and
/// no reader (evaluator, emitter) infers or coerces types again.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Expr {
    pub kind: ExprKind,
    pub ty: Type,
}

/// A change of representation, made explicit by lowering (rules T-3, D-11, D-arith).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Conv {
    /// `int` → `real` or a quantity (`sem::widen`): mixed arithmetic, comparisons and numeric
    /// builtins, and an int stored, passed or pushed where a real is declared.
    Widen,
    /// `pose` → `pos`: the pose's position, where a pos is declared.
    PosOf,
    /// `T` → `option<T>`: at run time the same value (an option is `none` or its value); the
    /// firmware wraps it in `Some`.
    Some,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Field {
    X,
    Y,
    Theta,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum UnOp {
    Not,
    /// Numeric negation (int or f32 by the operand's type).
    Neg,
}

/// Binary operators. Arithmetic is `Int` (i32, wrapping) when both operands are `int`, else
/// `f32` (an `int` operand widens). Comparisons compare values of one type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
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
    /// Integer division truncates; division by zero gives 0 (rule D-arith).
    Div,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum ExprKind {
    Const(Value),
    Sensor(SensorId),
    Param(ParamId),
    Var(VarId),
    Local(LocalId),
    /// `(x, y)` → pos, `(x, y, theta)` → pose
    Tuple(Vec<Expr>),
    Field(Box<Expr>, Field),
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Builtin(Builtin, Vec<Expr>),
    /// `empty full len top` on a stack in `Place` (push/pop are instructions).
    Stack(StackMethod, Place),
    /// The operand converted to `ty` (see [`Conv`]).
    Convert(Conv, Box<Expr>),
}

impl Expr {
    pub fn constant(v: Value, ty: Type) -> Expr {
        Expr {
            kind: ExprKind::Const(v),
            ty,
        }
    }
}
