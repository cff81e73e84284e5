//! The program part of an emitted crate: tables, state struct, and one resumable state machine
//! per behavior (a `match pc` with one arm per IR instruction), following rules D-1..D-21 of
//! `docs/spec.md` exactly as the interpreter does; rules F-n of `docs/spec.md`.
//!
//! Knows the IR and Rust syntax; must not know the AST, the checker or the interpreter's code.

use super::hal::{self, HalNames};
use super::layout::{self, array, stored, value_ty, StructDef, U16, U32, U8};
use super::names::{camel, snake, Namespace};
use super::writer::Writer;
use crate::analysis::Analysis;
use crate::check::{Builtin, StackMethod};
use crate::ir::timing::InstrTiming;
use crate::ir::*;
use crate::source::{SourceMap, Span};
use crate::syntax::ast::Protocol;
use crate::types::Type;

const KERNEL: &str = include_str!("kernel.rs.in");
const PRELUDE: &str = include_str!("prelude.rs.in");

/// What the generator learned about the program, for the caller.
pub struct Generated {
    pub source: String,
    pub state_bytes: usize,
}

struct BehaviorNames {
    /// Field of `Program` holding the behavior's locals (`None` when it has none).
    locals_field: Option<String>,
    locals: Vec<String>,
    run_fn: String,
}

struct Gen<'a> {
    m: &'a Module,
    analysis: Option<&'a Analysis>,
    sources: &'a SourceMap,
    hal: HalNames,
    params: Vec<String>,
    vars: Vec<String>,
    behaviors: Vec<Vec<BehaviorNames>>,
    max_behaviors: usize,
    max_args: usize,
    /// 32-bit words a kept `for` argument needs: 3 when some actuator takes a `pos` or `pose`
    /// (which may be passed a pose), else 1.
    arg_words: usize,
}

/// 32-bit words of a kept command argument of declared type `ty` (the value passed may be
/// wider: a pose for a `pos`).
fn arg_words(ty: &Type) -> usize {
    match ty {
        Type::Pos | Type::Pose => 3,
        Type::Option(inner) => arg_words(inner),
        _ => 1,
    }
}

pub fn generate(m: &Module, analysis: Option<&Analysis>, sources: &SourceMap) -> Generated {
    let hal = hal::names(m);
    let mut ns = Namespace::default();
    let params = m.params.iter().map(|p| ns.fresh(snake(&p.name))).collect();
    let mut ns = Namespace::default();
    let vars = m.vars.iter().map(|v| ns.fresh(snake(&v.name))).collect();
    let mut fields = Namespace::with_reserved(&[
        "tasks", "params", "vars", "sensors", "holder", "state", "goto", "last",
    ]);
    let mut fns = Namespace::default();
    let behaviors = m
        .states
        .iter()
        .map(|s| {
            s.behaviors
                .iter()
                .map(|b| {
                    let base = format!("{}_{}", snake(&s.name), snake(&b.name));
                    let mut lns = Namespace::default();
                    BehaviorNames {
                        locals_field: (!b.locals.is_empty()).then(|| fields.fresh(base.clone())),
                        locals: b.locals.iter().map(|l| lns.fresh(snake(&l.name))).collect(),
                        run_fn: fns.fresh(format!("run_{base}")),
                    }
                })
                .collect()
        })
        .collect();
    let max_behaviors = m
        .states
        .iter()
        .map(|s| s.behaviors.len())
        .max()
        .unwrap_or(0)
        .max(1);
    let max_args = m
        .platform
        .actuators
        .iter()
        .map(|a| a.params.len())
        .max()
        .unwrap_or(0)
        .max(1);
    let arg_words = m
        .platform
        .actuators
        .iter()
        .flat_map(|a| &a.params)
        .map(|(_, t)| arg_words(t))
        .max()
        .unwrap_or(1);
    let g = Gen {
        m,
        analysis,
        sources,
        hal,
        params,
        vars,
        behaviors,
        max_behaviors,
        max_args,
        arg_words,
    };
    g.program()
}

fn f32_lit(x: f32) -> String {
    if x.is_nan() {
        // By its bits: a folded NaN (e.g. `inf - inf`) may carry a sign that `f32::NAN`
        // lacks, and `-x`, `abs` and the trace keep it (D-arith, bit for bit).
        format!("f32::from_bits({:#010x})", x.to_bits())
    } else if x.is_infinite() {
        if x > 0.0 {
            "f32::INFINITY".into()
        } else {
            "f32::NEG_INFINITY".into()
        }
    } else {
        let s = format!("{x:?}");
        let s = if s.contains('.') || s.contains('e') {
            s
        } else {
            format!("{s}.0")
        };
        if x.is_sign_negative() {
            format!("({s}f32)")
        } else {
            format!("{s}f32")
        }
    }
}

fn is_f32(t: &Type) -> bool {
    matches!(t, Type::Real | Type::Length | Type::Duration | Type::Angle)
}

/// A literal of a value as the Rust value type of `ty`.
fn value_lit(v: &Value, ty: &Type) -> String {
    match (v, ty) {
        (Value::None, _) => "None".into(),
        (_, Type::Option(inner)) => format!("Some({})", value_lit(v, inner)),
        (Value::Bool(b), _) => b.to_string(),
        (Value::Int(i), t) if is_f32(t) => f32_lit(*i as f32),
        (Value::Int(i), _) => format!("{i}i32"),
        (Value::Num(x), Type::Int) => format!("{}i32", *x as i32),
        (Value::Num(x), _) => f32_lit(*x),
        (Value::Pos(x, y), _) => format!("Pos {{ x: {}, y: {} }}", f32_lit(*x), f32_lit(*y)),
        (Value::Pose(x, y, t), _) => {
            format!(
                "Pose {{ x: {}, y: {}, theta: {} }}",
                f32_lit(*x),
                f32_lit(*y),
                f32_lit(*t)
            )
        }
        (Value::Color(c), _) => format!("{c}u8"),
        (Value::Unit, _) => "()".into(),
    }
}

/// A literal of a value in its *stored* form (an `Opt` for options).
fn stored_lit(v: &Value, ty: &Type) -> String {
    match ty {
        Type::Option(inner) => match v {
            Value::None => "Opt::ZERO".into(),
            other => format!("Opt {{ some: true, value: {} }}", stored_lit(other, inner)),
        },
        Type::Stack(..) => "Stack::EMPTY".into(),
        _ => value_lit(v, ty),
    }
}

/// Stored form of value-typed code.
fn store(code: String, ty: &Type) -> String {
    match ty {
        Type::Option(_) => format!("Opt::from({code})"),
        _ => code,
    }
}

/// Value form of stored code.
fn load(code: String, ty: &Type) -> String {
    match ty {
        Type::Option(_) => format!("{code}.get()"),
        _ => code,
    }
}

/// The trace `Value` of value-typed code.
fn to_value(code: &str, ty: &Type) -> String {
    match ty {
        Type::Bool => format!("Value::Bool({code})"),
        Type::Int => format!("Value::Int({code})"),
        t if is_f32(t) => format!("Value::Num({code})"),
        Type::Pos => format!("Value::Pos({code}.x, {code}.y)"),
        Type::Pose => format!("Value::Pose({code}.x, {code}.y, {code}.theta)"),
        Type::Color => format!("Value::Color({code})"),
        Type::Option(inner) => {
            format!(
                "match {code} {{ Some(v) => {}, None => Value::None }}",
                to_value("v", inner)
            )
        }
        Type::NoneLit => "Value::None".into(),
        _ => "Value::Unit".into(),
    }
}

impl Gen<'_> {
    /// `file:line` of a span, when its file is in the source map.
    fn loc(&self, span: Span) -> Option<String> {
        let (_, f) = self.sources.files().find(|(id, _)| *id == span.file)?;
        if span.start as usize > f.text.len()
            || (span.start == 0 && span.end == 0 && f.text.is_empty())
        {
            return None;
        }
        let (line, _) = f.line_col(span.start as usize);
        let base = f.name.rsplit(['/', '\\']).next().unwrap_or(&f.name);
        Some(format!("{base}:{line}"))
    }

    /// `// file:line: first line of the statement`
    fn src_comment(&self, span: Span) -> Option<String> {
        let loc = self.loc(span)?;
        let text = self
            .sources
            .files()
            .find(|(id, _)| *id == span.file)
            .map(|(_, f)| f.text.as_str())?;
        let snippet = text
            .get(span.range())
            .unwrap_or("")
            .lines()
            .next()
            .unwrap_or("")
            .trim();
        let snippet: String = snippet
            .chars()
            .filter(|c| !c.is_control())
            .take(80)
            .collect();
        Some(if snippet.is_empty() {
            format!("// {loc}")
        } else {
            format!("// {loc}: {snippet}")
        })
    }

    fn place_code(&self, p: Place, s: usize, b: usize) -> String {
        match p {
            Place::Var(v) => format!("self.vars.{}", self.vars[v]),
            Place::Local(l) => {
                let bn = &self.behaviors[s][b];
                format!(
                    "self.{}.{}",
                    bn.locals_field.as_deref().unwrap_or("_"),
                    bn.locals[l]
                )
            }
        }
    }

    fn place_ty(&self, p: Place, s: usize, b: usize) -> &Type {
        match p {
            Place::Var(v) => &self.m.vars[v].ty,
            Place::Local(l) => &self.m.states[s].behaviors[b].locals[l].ty,
        }
    }

    /// Rust code for `e`, of the Rust value type of `e.ty` (the representation lowering
    /// decided; conversions are the IR's `Convert` nodes). Every operator and builtin is a
    /// call of the `sem` module, the file the interpreter's evaluator calls too; arguments of
    /// generated calls carry no enclosing parentheses (F-1: `unused_parens`). `(s, b)` is the
    /// behavior whose locals are in scope. Rust evaluates call arguments left to right, as
    /// the interpreter does, so `random` draws after both of its bounds.
    fn expr(&self, e: &Expr, s: usize, b: usize) -> String {
        match &e.kind {
            ExprKind::Const(v) => value_lit(v, &e.ty),
            ExprKind::Sensor(i) => load(
                format!("self.sensors.{}", self.hal.sensors[*i]),
                &self.m.platform.sensors[*i].ty,
            ),
            ExprKind::Param(i) => load(
                format!("self.params.{}", self.params[*i]),
                &self.m.params[*i].ty,
            ),
            ExprKind::Var(i) => load(format!("self.vars.{}", self.vars[*i]), &self.m.vars[*i].ty),
            ExprKind::Local(i) => {
                let p = Place::Local(*i);
                load(self.place_code(p, s, b), self.place_ty(p, s, b))
            }
            ExprKind::Tuple(items) => {
                let c: Vec<String> = items
                    .iter()
                    .map(|x| bare(&self.expr(x, s, b)).to_string())
                    .collect();
                match c.as_slice() {
                    [x, y] => format!("Pos {{ x: {x}, y: {y} }}"),
                    [x, y, t] => format!("Pose {{ x: {x}, y: {y}, theta: {t} }}"),
                    _ => "()".into(),
                }
            }
            ExprKind::Field(inner, f) => {
                let f = match f {
                    Field::X => "x",
                    Field::Y => "y",
                    Field::Theta => "theta",
                };
                format!("{}.{f}", self.expr(inner, s, b))
            }
            ExprKind::Convert(c, x) => {
                let code = self.expr(x, s, b);
                match c {
                    Conv::Widen => call("sem::widen", &[code]),
                    Conv::PosOf => call("pos_of", &[code]),
                    Conv::Some => call("Some", &[code]),
                }
            }
            ExprKind::Unary(UnOp::Not, x) => format!("!{}", operand(self.expr(x, s, b))),
            ExprKind::Unary(UnOp::Neg, x) => {
                let f = if x.ty == Type::Int {
                    "sem::i_neg"
                } else {
                    "sem::f_neg"
                };
                call(f, &[self.expr(x, s, b)])
            }
            ExprKind::Binary(op, l, r) => self.binary(*op, l, r, s, b),
            ExprKind::Builtin(f, args) => self.builtin(*f, args, &e.ty, s, b),
            ExprKind::Stack(m, p) => {
                let code = self.place_code(*p, s, b);
                let elem = match self.place_ty(*p, s, b) {
                    Type::Stack(t, _) => (**t).clone(),
                    _ => Type::Error,
                };
                match m {
                    StackMethod::Empty => format!("{code}.empty()"),
                    StackMethod::Full => format!("{code}.full()"),
                    StackMethod::Len => format!("{code}.len()"),
                    StackMethod::Top => load(format!("{code}.top()"), &elem),
                    // push and pop are instructions; as expressions they are not produced.
                    StackMethod::Push | StackMethod::Pop => load(format!("{code}.top()"), &elem),
                }
            }
        }
    }

    fn binary(&self, op: BinOp, l: &Expr, r: &Expr, s: usize, b: usize) -> String {
        let lc = self.expr(l, s, b);
        let rc = self.expr(r, s, b);
        let name = match op {
            BinOp::Or => return format!("({lc} || {rc})"),
            BinOp::And => return format!("({lc} && {rc})"),
            BinOp::Eq => "eq",
            BinOp::Ne => "ne",
            BinOp::Lt => "lt",
            BinOp::Le => "le",
            BinOp::Gt => "gt",
            BinOp::Ge => "ge",
            BinOp::Add => "add",
            BinOp::Sub => "sub",
            BinOp::Mul => "mul",
            BinOp::Div => "div",
        };
        // Lowering gave both operands one representation: dispatch on the left one's.
        match &l.ty {
            Type::Int => call(&format!("sem::i_{name}"), &[lc, rc]),
            t if is_f32(t) => call(&format!("sem::f_{name}"), &[lc, rc]),
            // bool, color, pos, pose: structural equality (the derived `PartialEq`).
            _ => {
                let sym = if op == BinOp::Ne { "!=" } else { "==" };
                format!("({lc} {sym} {rc})")
            }
        }
    }

    fn builtin(&self, f: Builtin, args: &[Expr], ty: &Type, s: usize, b: usize) -> String {
        let mut a: Vec<String> = args.iter().map(|x| self.expr(x, s, b)).collect();
        a.resize(3, "0".into());
        let p = if *ty == Type::Int { "i" } else { "f" };
        match f {
            Builtin::Distance => call("distance", &a[..2]),
            Builtin::Bearing => call("bearing", &a[..2]),
            Builtin::Abs => call(&format!("sem::{p}_abs"), &a[..1]),
            Builtin::Min => call(&format!("sem::{p}_min"), &a[..2]),
            Builtin::Max => call(&format!("sem::{p}_max"), &a[..2]),
            Builtin::Clamp => call(&format!("sem::{p}_clamp"), &a[..3]),
            Builtin::Random => {
                a[2] = "hal.random_unit()".into();
                call(&format!("sem::{p}_random"), &a[..3])
            }
        }
    }

    fn program(&self) -> Generated {
        let m = self.m;
        let mut w = Writer::new();
        let header_loc = self
            .loc(m.span)
            .map(|l| format!(" ({l})"))
            .unwrap_or_default();
        w.line(format!(
            "//! Program `{}` on platform `{}`{header_loc}, emitted by mindartc.",
            m.name, m.platform.name
        ));
        w.line("//!");
        w.line("//! Generated code: edit the `.mbl` source and emit again. Implement [`Hal`] for the board,");
        w.line("//! make a [`Program`] with [`Program::new`] and call [`Program::tick`] every tick period.");
        w.line("//! It behaves exactly like `mindartc run` (rules D-1..D-21 of the MBL spec).");
        w.blank();
        w.line("#[allow(unused_imports)]\nuse super::{mathf, sem};");
        w.line("pub use core::task::Poll;");
        w.blank();
        w.raw(PRELUDE);
        w.blank();

        // Tables.
        let n_dev = m.platform.devices.len();
        let n_states = m.states.len().max(1);
        w.line("// ---------------------------------------------------------------------------------------------");
        w.line("// Tables: priorities and ceilings (as the analysis computed them), lock protocols, preserves.");
        w.line("// ---------------------------------------------------------------------------------------------");
        w.blank();
        w.line(format!("pub const N_STATES: usize = {n_states};"));
        w.line(format!("/// The most behaviors any state has (the size of the behavior table).\npub const MAX_BEHAVIORS: usize = {};", self.max_behaviors));
        w.line(format!("pub const N_DEVICES: usize = {n_dev};"));
        w.line(format!(
            "/// The most arguments any actuator takes.\npub const MAX_ARGS: usize = {};",
            self.max_args
        ));
        w.line(format!(
            "/// 32-bit words a kept `for` argument takes (3 for a `pos` or `pose`, else 1).\npub const ARG_WORDS: usize = {};",
            self.arg_words
        ));
        w.line(
            "/// No behavior, no resource, no pending state change.\npub const NONE: u8 = u8::MAX;",
        );
        w.blank();
        w.line("/// Lock protocol of each resource.");
        w.line("#[derive(Clone, Copy, Debug, PartialEq, Eq)]");
        w.line("pub enum Protocol {\n    None,\n    Inherit,\n    Ceiling,\n}");
        w.blank();
        for (i, s) in m.states.iter().enumerate() {
            w.line(format!("/// state `{}`", s.name));
            w.line(format!(
                "pub const {}: u8 = {i};",
                snake(&s.name).to_ascii_uppercase()
            ));
        }
        w.blank();
        let nb: Vec<String> = m
            .states
            .iter()
            .map(|s| s.behaviors.len().to_string())
            .collect();
        w.line("/// Behaviors per state.");
        w.line(format!(
            "pub const N_BEHAVIORS: [usize; N_STATES] = [{}];",
            if nb.is_empty() {
                "0".into()
            } else {
                nb.join(", ")
            }
        ));
        w.line("/// Base priority of each behavior, per state, by index in source order.");
        if let Some(a) = self.analysis {
            w.line("///");
            w.line(
                "/// As `mindartc check` proved them (effective priority, worst-case blocking B):",
            );
            for (st, facts) in m.states.iter().zip(&a.states) {
                for bf in &facts.behaviors {
                    w.line(format!(
                        "/// - `{}.{}`: priority {}, effective {}, B = {}",
                        st.name, bf.name, bf.base_priority, bf.effective_priority, bf.blocking
                    ));
                }
            }
        }
        w.open("pub const PRIORITY: [[u32; MAX_BEHAVIORS]; N_STATES] = [");
        for s in &m.states {
            let mut p: Vec<String> = s.behaviors.iter().map(|b| b.priority.to_string()).collect();
            p.resize(self.max_behaviors, "0".into());
            w.line(format!("[{}], // {}", p.join(", "), s.name));
        }
        if m.states.is_empty() {
            w.line(format!("[0; {}],", self.max_behaviors));
        }
        w.close("];");
        w.line("/// ceiling(R) per state: the highest priority of a behavior of the state that locks R.");
        w.open("pub const CEILING: [[Option<u32>; N_DEVICES]; N_STATES] = [");
        for s in &m.states {
            let c: Vec<String> = (0..n_dev)
                .map(|d| match s.ceilings.get(d).copied().flatten() {
                    Some(c) => format!("Some({c})"),
                    None => "None".into(),
                })
                .collect();
            w.line(format!("[{}], // {}", c.join(", "), s.name));
        }
        if m.states.is_empty() {
            w.line("[None; N_DEVICES],");
        }
        w.close("];");
        let protos: Vec<String> = (0..n_dev)
            .map(|d| {
                let p = m
                    .resources
                    .iter()
                    .find(|r| r.device == d)
                    .map(|r| r.protocol)
                    .unwrap_or(Protocol::None);
                match p {
                    Protocol::None => "Protocol::None",
                    Protocol::Inherit => "Protocol::Inherit",
                    Protocol::Ceiling => "Protocol::Ceiling",
                }
                .to_string()
            })
            .collect();
        let devs: Vec<String> = m.platform.devices.iter().map(|d| d.name.clone()).collect();
        w.line(format!("/// Protocol per device ({}).", devs.join(", ")));
        w.line(format!(
            "pub const PROTOCOL: [Protocol; N_DEVICES] = [{}];",
            protos.join(", ")
        ));
        let restore: Vec<String> = m
            .platform
            .devices
            .iter()
            .map(|d| d.restore_ms.to_string())
            .collect();
        w.line("/// Time to restore each device on resume (`preserves`), in ms.");
        w.line(format!(
            "pub const RESTORE_MS: [u32; N_DEVICES] = [{}];",
            restore.join(", ")
        ));
        w.line("/// The devices each behavior `preserves`, in list order.");
        w.open("pub const PRESERVES: [[&[u8]; MAX_BEHAVIORS]; N_STATES] = [");
        for s in &m.states {
            let mut p: Vec<String> = s
                .behaviors
                .iter()
                .map(|b| {
                    let d: Vec<String> = b.preserves.iter().map(|d| d.to_string()).collect();
                    format!("&[{}]", d.join(", "))
                })
                .collect();
            p.resize(self.max_behaviors, "&[]".into());
            w.line(format!("[{}], // {}", p.join(", "), s.name));
        }
        if m.states.is_empty() {
            w.line(format!("[&[]; {}],", self.max_behaviors));
        }
        w.close("];");
        w.blank();

        self.events(&mut w);
        w.blank();
        hal::write_trait(&mut w, m, &self.hal);
        w.blank();

        // Storage.
        let (program, defs) = self.structs();
        let mut total = 0;
        for d in defs.iter().chain(std::iter::once(&program)) {
            self.write_struct(&mut w, d);
            w.blank();
            total = d.layout().size;
        }
        w.line("/// Size of [`Program`] in bytes: all of the program's RAM (no heap, no stack growth).");
        w.line(format!("pub const STATE_BYTES: usize = {total};"));
        w.blank();
        self.params_default(&mut w);
        w.blank();
        self.constructor(&mut w);
        w.blank();
        w.line("#[allow(dead_code)] // shared scheduler helpers; not every program needs each one");
        w.raw(KERNEL);
        w.blank();
        self.dispatch(&mut w);
        w.blank();
        for s in 0..m.states.len() {
            for b in 0..m.states[s].behaviors.len() {
                self.behavior(&mut w, s, b);
                w.blank();
            }
        }
        w.line("#[cfg(test)]");
        w.open("mod tests {");
        w.line("/// Rule F-3: the reported static RAM is the size of the compiled state.");
        w.line("#[test]");
        w.open("fn state_bytes_is_the_size_of_the_program() {");
        w.line("assert_eq!(core::mem::size_of::<super::Program>(), super::STATE_BYTES);");
        w.close("}");
        w.close("}");
        Generated {
            source: w.finish(),
            state_bytes: total,
        }
    }

    fn events(&self, w: &mut Writer) {
        w.raw(EVENTS);
    }

    fn task_def(&self) -> StructDef {
        let n_dev = self.m.platform.devices.len();
        let mut kept = StructDef::new("Kept");
        kept.field(
            "words",
            "",
            array(array(U32, self.arg_words), self.max_args),
            "",
        );
        kept.field("tags", "", array(U8, self.max_args), "");
        kept.field("len", "", U8, "");
        let mut t = StructDef::new("Task");
        t.field(
            "wake_ms",
            "u32",
            U32,
            "End of the timed step (`wait`, `for`) at `pc` (rule D-10).",
        );
        t.field(
            "restore_until_ms",
            "u32",
            U32,
            "End of the restore step after a resume (rule D-9).",
        );
        t.field(
            "last_start_ms",
            "u32",
            U32,
            "`now` of the tick it last started in (`every`, rule D-3).",
        );
        t.field(
            "saved",
            "[f32; N_DEVICES]",
            array(layout::F32, n_dev),
            "Saved state of each preserved device (rule D-7).",
        );
        t.field(
            "for_args",
            "Kept",
            kept.layout(),
            "The command of the `for` in progress, re-latched on resume (rule D-12).",
        );
        t.field("pc", "u16", U16, "Next instruction (rule D-8).");
        t.field("status", "u8", U8, "IDLE, READY or STARTED.");
        t.field(
            "flags",
            "u8",
            U8,
            "PAUSED, BLOCKED, STEP, OP, ATOMIC, RESTORING, EVER_STARTED.",
        );
        t.field(
            "blocked_on",
            "u8",
            U8,
            "The resource it is blocked on (NONE if not blocked, rule D-13).",
        );
        t.field("op", "u8", U8, "The op in progress (rule D-15).");
        t.field(
            "for_actuator",
            "u8",
            U8,
            "The actuator of the `for` in progress, NONE otherwise.",
        );
        t
    }

    fn structs(&self) -> (StructDef, Vec<StructDef>) {
        let m = self.m;
        let mut defs = Vec::new();
        let mut params = StructDef::new("Params");
        for (p, name) in m.params.iter().zip(&self.params) {
            let (ty, l) = stored(&p.ty);
            let origin = match p.origin {
                ParamOrigin::Platform => "platform",
                ParamOrigin::Program => "program",
            };
            let at = self
                .loc(p.span)
                .map(|l| format!(" ({l})"))
                .unwrap_or_default();
            params.field(
                name,
                ty,
                l,
                format!("{origin} param `{}: {}`{at}", p.name, p.ty),
            );
        }
        let mut vars = StructDef::new("Vars");
        for (v, name) in m.vars.iter().zip(&self.vars) {
            let (ty, l) = stored(&v.ty);
            let at = self
                .loc(v.span)
                .map(|l| format!(" ({l})"))
                .unwrap_or_default();
            vars.field(name, ty, l, format!("`var {}: {}`{at}", v.name, v.ty));
        }
        let mut sensors = StructDef::new("Sensors");
        for (s, name) in m.platform.sensors.iter().zip(&self.hal.sensors) {
            let (ty, l) = stored(&s.ty);
            sensors.field(name, ty, l, format!("`sensor {}: {}`", s.name, s.ty));
        }
        let task = self.task_def();
        let mut program = StructDef::new("Program");
        program.field(
            "tasks",
            "[Task; MAX_BEHAVIORS]",
            array(task.layout(), self.max_behaviors),
            "Scheduling state of the current state's behaviors, by index (reset by `goto`).",
        );
        program.field(
            "params",
            "Params",
            params.layout(),
            "The parameters it was made with.",
        );
        program.field("vars", "Vars", vars.layout(), "Program memory (`var`).");
        let mut local_defs = Vec::new();
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                let bn = &self.behaviors[s][b];
                if let Some(field) = &bn.locals_field {
                    let mut d =
                        StructDef::new(format!("{}{}Locals", camel(&st.name), camel(&beh.name)));
                    for (l, name) in beh.locals.iter().zip(&bn.locals) {
                        let (ty, lay) = stored(&l.ty);
                        d.field(name, ty, lay, format!("`let {}: {}`", l.name, l.ty));
                    }
                    program.field(
                        field,
                        d.name.clone(),
                        d.layout(),
                        format!("Locals of `{}.{}`.", st.name, beh.name),
                    );
                    local_defs.push(d);
                }
            }
        }
        program.field(
            "sensors",
            "Sensors",
            sensors.layout(),
            "This tick's sensor snapshot (rule D-2).",
        );
        program.field(
            "holder",
            "[u8; N_DEVICES]",
            array(U8, m.platform.devices.len()),
            "The behavior holding each resource, NONE if free.",
        );
        program.field("state", "u8", U8, "The current state.");
        program.field(
            "goto",
            "u8",
            U8,
            "The state a `goto` of this tick switches to, NONE if none (rule D-19).",
        );
        program.field(
            "last",
            "u8",
            U8,
            "The behavior that ran most recently (rules D-6, D-7).",
        );
        defs.push(task);
        defs.push(params);
        defs.push(vars);
        defs.push(sensors);
        defs.extend(local_defs);
        (program, defs)
    }

    fn write_struct(&self, w: &mut Writer, d: &StructDef) {
        let doc = match d.name.as_str() {
            "Task" => "Scheduling state of one behavior slot.".to_string(),
            "Params" => {
                "Parameters: `Default` gives the values the program was compiled with.".to_string()
            }
            "Vars" => "The program's `var`s.".to_string(),
            "Sensors" => "One tick's sensor snapshot.".to_string(),
            "Program" => format!(
                "All state of program `{}`: the whole RAM it needs.",
                self.m.name
            ),
            _ => "A behavior's locals (reset when it starts).".to_string(),
        };
        w.line(format!("/// {doc}"));
        w.line("#[repr(C)]");
        if d.name != "Program" {
            w.line("#[derive(Clone, Copy, Debug, PartialEq)]");
        }
        w.open(format!("pub struct {} {{", d.name));
        for f in &d.fields {
            if !f.doc.is_empty() {
                w.line(format!("/// {}", f.doc));
            }
            let vis = if d.name == "Program" && !matches!(f.name.as_str(), "params" | "vars") {
                ""
            } else {
                "pub "
            };
            w.line(format!("{vis}{}: {},", f.name, f.rust_ty));
        }
        w.close("}");
        if d.name == "Task" {
            w.blank();
            w.line("pub const IDLE: u8 = 0;\npub const READY: u8 = 1;\npub const STARTED: u8 = 2;");
            w.line("/// Paused by a preemption since it last ran (rule D-7).\npub const PAUSED: u8 = 1;");
            w.line("/// Waiting in a `Lock` (rule D-13).\npub const BLOCKED: u8 = 2;");
            w.line("/// A timed step at `pc` has begun (rule D-10).\npub const STEP: u8 = 4;");
            w.line("/// An op is in progress (rule D-15).\npub const OP: u8 = 8;");
            w.line("/// ... and it keeps its behavior the winner: atomic and timed (rule D-6).\npub const ATOMIC: u8 = 16;");
            w.line("/// In its restore step (rule D-9).\npub const RESTORING: u8 = 32;");
            w.line("/// Started since its state was entered (`every`, rule D-3).\npub const EVER_STARTED: u8 = 64;");
            w.blank();
            w.open("impl Task {");
            w.open("pub const IDLE: Task = Task {");
            w.line("wake_ms: 0,\nrestore_until_ms: 0,\nlast_start_ms: 0,\nsaved: [0.0; N_DEVICES],\nfor_args: Kept::EMPTY,");
            w.line("pc: 0,\nstatus: IDLE,\nflags: 0,\nblocked_on: NONE,\nop: NONE,\nfor_actuator: NONE,");
            w.close("};");
            w.close("}");
        }
    }

    fn params_default(&self, w: &mut Writer) {
        w.open("impl Default for Params {");
        w.line("/// The values `mindartc build` was given (defaults or `--set`).");
        w.open("fn default() -> Params {");
        w.open("Params {");
        for (p, name) in self.m.params.iter().zip(&self.params) {
            w.line(format!("{name}: {},", bare(&stored_lit(&p.value, &p.ty))));
        }
        w.close("}");
        w.close("}");
        w.close("}");
    }

    fn constructor(&self, w: &mut Writer) {
        let m = self.m;
        w.open("impl Program {");
        w.line("/// The program before its first tick: the initial state, every behavior idle, every var at");
        w.line("/// its initial value (rule D-1).");
        w.open("pub fn new(params: Params) -> Program {");
        w.open("Program {");
        w.line("tasks: [Task::IDLE; MAX_BEHAVIORS],");
        w.line("params,");
        w.open("vars: Vars {");
        for (v, name) in m.vars.iter().zip(&self.vars) {
            w.line(format!("{name}: {},", bare(&stored_lit(&v.init, &v.ty))));
        }
        w.close("},");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                let bn = &self.behaviors[s][b];
                if let Some(field) = &bn.locals_field {
                    let ty = format!("{}{}Locals", camel(&st.name), camel(&beh.name));
                    w.open(format!("{field}: {ty} {{"));
                    for (l, name) in beh.locals.iter().zip(&bn.locals) {
                        w.line(format!("{name}: {},", zero_stored(&l.ty)));
                    }
                    w.close("},");
                }
            }
        }
        w.open("sensors: Sensors {");
        for (sn, name) in m.platform.sensors.iter().zip(&self.hal.sensors) {
            w.line(format!("{name}: {},", zero_stored(&sn.ty)));
        }
        w.close("},");
        w.line("holder: [NONE; N_DEVICES],");
        w.line(format!("state: {},", m.initial));
        w.line("goto: NONE,");
        w.line("last: NONE,");
        w.close("}");
        w.close("}");
        w.blank();
        w.line("/// The current state (see the state constants).");
        w.open("pub fn state(&self) -> u8 {");
        w.line("self.state");
        w.close("}");
        w.close("}");
    }

    fn dispatch(&self, w: &mut Writer) {
        let m = self.m;
        w.line("// ---------------------------------------------------------------------------------------------");
        w.line("// Dispatch: the program-specific parts of the scheduler.");
        w.line("// ---------------------------------------------------------------------------------------------");
        w.blank();
        w.open("impl Program {");
        // sample
        w.line("/// D-2: read every sensor, in sensor order.");
        w.open("fn sample(&mut self, hal: &mut impl Hal) {");
        for (sn, name) in m.platform.sensors.iter().zip(&self.hal.sensors) {
            w.line(format!(
                "self.sensors.{name} = {};",
                store(format!("hal.{name}()"), &sn.ty)
            ));
        }
        if m.platform.sensors.is_empty() {
            w.line("let _ = hal;");
        }
        w.close("}");
        w.blank();
        // trigger
        w.line("/// D-3: whether the trigger of behavior `b` of state `s` holds.");
        w.open(
            "fn trigger(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) -> bool {",
        );
        w.line("let _ = (&hal, now_ms);");
        w.open("match (s, b) {");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                w.line(format!("// {}.{}", st.name, beh.name));
                match &beh.trigger {
                    Trigger::Always => w.line(format!("({s}, {b}) => true,")),
                    Trigger::When(e) => {
                        w.line(format!("({s}, {b}) => {},", bare(&self.expr(e, s, b))))
                    }
                    Trigger::Every { period, when } => {
                        w.open(format!("({s}, {b}) => {{"));
                        w.line(format!(
                            "let period_ms = secs_to_ms({});",
                            bare(&self.expr(period, s, b))
                        ));
                        w.line(format!("let t = self.tasks[{b}];"));
                        w.line("let due = t.flags & EVER_STARTED == 0 || now_ms.saturating_sub(t.last_start_ms) >= period_ms;");
                        match when {
                            Some(c) => w.line(format!("due && {}", self.expr(c, s, b))),
                            None => w.line("due"),
                        }
                        w.close("}");
                    }
                }
            }
        }
        w.line("_ => false,");
        w.close("}");
        w.close("}");
        w.blank();
        // reset locals
        w.line("/// D-8: a starting behavior's locals are reset to their zero values.");
        w.open("fn reset_locals(&mut self, s: usize, b: usize) {");
        w.open("match (s, b) {");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                let bn = &self.behaviors[s][b];
                if let Some(field) = &bn.locals_field {
                    let ty = format!("{}{}Locals", camel(&st.name), camel(&beh.name));
                    w.open(format!("({s}, {b}) => {{"));
                    w.open(format!("self.{field} = {ty} {{"));
                    for (l, name) in beh.locals.iter().zip(&bn.locals) {
                        w.line(format!("{name}: {},", zero_stored(&l.ty)));
                    }
                    w.close("};");
                    w.close("}");
                }
            }
        }
        w.line("_ => {}");
        w.close("}");
        w.close("}");
        w.blank();
        // run
        w.line("/// D-8: run behavior `b` of state `s` to its next yield point.");
        w.open("fn run(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) {");
        w.open("match (s, b) {");
        for (s, st) in m.states.iter().enumerate() {
            for b in 0..st.behaviors.len() {
                w.line(format!(
                    "({s}, {b}) => self.{}(hal, now_ms),",
                    self.behaviors[s][b].run_fn
                ));
            }
        }
        w.line("_ => {}");
        w.close("}");
        w.close("}");
        w.blank();
        // save / restore
        w.line("/// D-7: save each device `b` preserves (not during its restore step).");
        w.open("fn save_devices(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) {");
        w.open("for &d in preserves(s, b) {");
        w.open("match d {");
        for (d, names) in self.hal.devices.iter().enumerate() {
            if let Some((save, _)) = names {
                w.open(format!("{d} => {{"));
                w.line(format!("let v = hal.{save}();"));
                w.open("if let Some(t) = self.tasks.get_mut(b) {");
                w.line(format!("t.saved[{d}] = v;"));
                w.close("}");
                w.close("}");
            }
        }
        w.line("_ => {}");
        w.close("}");
        w.line("hal.event(now_ms, Event::Save { b: (s as u8, b as u8), device: d });");
        w.close("}");
        w.close("}");
        w.blank();
        w.line("/// D-9: put each preserved device back; returns the restore step's length in ms.");
        w.open("fn restore_devices(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) -> u32 {");
        w.line("let mut ms: u32 = 0;");
        w.open("for &d in preserves(s, b) {");
        w.open("match d {");
        for (d, names) in self.hal.devices.iter().enumerate() {
            if let Some((_, restore)) = names {
                w.line(format!(
                    "{d} => hal.{restore}(self.tasks.get(b).map_or(0.0, |t| t.saved[{d}])),"
                ));
            }
        }
        w.line("_ => {}");
        w.close("}");
        w.line("hal.event(now_ms, Event::Restore { b: (s as u8, b as u8), device: d });");
        w.line("ms = ms.saturating_add(RESTORE_MS.get(d as usize).copied().unwrap_or(0));");
        w.close("}");
        w.line("ms");
        w.close("}");
        w.blank();
        w.line("/// D-9: a `for` whose time has not run out latches its command again.");
        w.open("fn relatch(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) {");
        w.open("let Some(&t) = self.tasks.get(b) else {");
        w.line("return;");
        w.close("};");
        w.open("if t.flags & STEP != 0 && t.for_actuator != NONE && now_ms < t.wake_ms {");
        w.line("let args = t.for_args.args();");
        w.line("latch(hal, t.for_actuator, &args);");
        w.line("hal.event(now_ms, Event::Command { b: (s as u8, b as u8), actuator: t.for_actuator, args });");
        w.close("}");
        w.close("}");
        w.close("}");
        w.blank();
        // lock resources
        w.line("/// The resources of the `Lock` at `pc` of behavior `b` of state `s` (rule D-4).");
        w.open("fn lock_resources(s: usize, b: usize, pc: usize) -> &'static [u8] {");
        w.open("match (s, b, pc) {");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                for (pc, ins) in beh.code.iter().enumerate() {
                    if let Instr::Lock { resources } = ins {
                        w.line(format!("({s}, {b}, {pc}) => &{},", u8_list(resources)));
                    }
                }
            }
        }
        w.line("_ => &[],");
        w.close("}");
        w.close("}");
        w.blank();
        // abort
        w.line("/// D-7, D-19: give up op `op` in progress.");
        // A platform without ops names no `hal` method here (F-1: no unused variable).
        let hal_arg = if self.hal.ops.is_empty() {
            "_hal"
        } else {
            "hal"
        };
        w.open(format!("fn abort_op({hal_arg}: &mut impl Hal, op: u8) {{"));
        w.open("match op {");
        for (i, (_, _, abort)) in self.hal.ops.iter().enumerate() {
            w.line(format!("{i} => hal.{abort}(),"));
        }
        w.line("_ => {}");
        w.close("}");
        w.close("}");
        w.blank();
        // latch
        w.line("/// D-9: latch a kept command again.");
        w.open("fn latch(hal: &mut impl Hal, actuator: u8, args: &Args) {");
        w.open("match actuator {");
        for (i, (a, name)) in m
            .platform
            .actuators
            .iter()
            .zip(&self.hal.actuators)
            .enumerate()
        {
            let conv: Vec<String> = (0..a.params.len())
                .map(|k| format!("FromValue::from_value(args.items[{k}])"))
                .collect();
            w.line(format!("{i} => hal.{name}({}),", conv.join(", ")));
        }
        w.line("_ => {}");
        w.close("}");
        w.close("}");
    }

    fn behavior(&self, w: &mut Writer, s: usize, b: usize) {
        let st = &self.m.states[s];
        let beh = &st.behaviors[b];
        let at = self
            .loc(beh.span)
            .map(|l| format!(" ({l})"))
            .unwrap_or_default();
        w.open("impl Program {");
        w.line(format!(
            "/// `{}.{}`, priority {}{at}.",
            st.name, beh.name, beh.priority
        ));
        w.open(format!(
            "fn {}(&mut self, hal: &mut impl Hal, now_ms: u32) {{",
            self.behaviors[s][b].run_fn
        ));
        w.line(format!("const S: usize = {s};\nconst B: usize = {b};"));
        w.line("let me = (S as u8, B as u8);");
        w.line("let _ = me;");
        // The turn budget is the timing model's (`ir::timing::TURN_FUEL`), shared with the
        // interpreter.
        let fuel = grouped(crate::ir::timing::TURN_FUEL);
        w.line(format!(
            "// D-17: a turn that reaches no yield point in {} instructions ends there.",
            fuel.replace('_', " ")
        ));
        w.open(format!("for _ in 0..{fuel} {{"));
        w.open("match self.tasks[B].pc {");
        // Where a turn ends, and whether an op keeps its behavior the winner, is the timing
        // model's classification, the table the interpreter keeps too.
        let timing = crate::ir::timing::Clock::of(self.m).body(beh);
        for (pc, (ins, t)) in beh.code.iter().zip(&timing).enumerate() {
            if let Some(c) = beh.spans.get(pc).and_then(|sp| self.src_comment(*sp)) {
                w.line(c);
            }
            w.open(format!("{pc} => {{"));
            self.instr(w, ins, *t, pc, s, b);
            w.close("}");
        }
        w.open("_ => {");
        w.line("// past the end of the body: finish (lowering always ends a body with `End`)");
        w.line("self.finish(hal, now_ms, S, B);");
        w.line("return;");
        w.close("}");
        w.close("}");
        w.close("}");
        w.close("}");
        w.close("}");
    }

    fn set_pc(&self, pc: usize) -> String {
        format!("self.tasks[B].pc = {pc};")
    }

    /// Evaluate an actuator's arguments into `a0, a1, ...` (left to right); returns the hal call
    /// arguments and the trace values.
    fn command_args(
        &self,
        w: &mut Writer,
        actuator: ActuatorId,
        args: &[Expr],
        s: usize,
        b: usize,
    ) -> (Vec<String>, Vec<String>) {
        // Lowering converted each argument to its parameter's declared type (D-11), so the
        // value is passed, and traced, as it is.
        let _ = actuator;
        let mut call = Vec::new();
        let mut vals = Vec::new();
        for (i, a) in args.iter().enumerate() {
            w.line(format!(
                "let a{i}: {} = {};",
                value_ty(&a.ty),
                bare(&self.expr(a, s, b))
            ));
            call.push(format!("a{i}"));
            vals.push(to_value(&format!("a{i}"), &a.ty));
        }
        (call, vals)
    }

    fn instr(&self, w: &mut Writer, ins: &Instr, t: InstrTiming, pc: usize, s: usize, b: usize) {
        let next = self.set_pc(pc + 1);
        match ins {
            Instr::Assign { place, value } => {
                let ty = self.place_ty(*place, s, b);
                let code = self.expr(value, s, b);
                w.line(format!(
                    "{} = {};",
                    self.place_code(*place, s, b),
                    bare(&store(code, ty))
                ));
                w.line(next);
            }
            Instr::Command { actuator, args } => {
                let (call, vals) = self.command_args(w, *actuator, args, s, b);
                w.line(format!(
                    "hal.{}({});",
                    self.hal.actuators[*actuator],
                    call.join(", ")
                ));
                w.line(format!(
                    "hal.event(now_ms, Event::Command {{ b: me, actuator: {actuator}, args: Args::of(&[{}]) }});",
                    vals.join(", ")
                ));
                w.line(next);
            }
            Instr::CommandFor {
                actuator,
                args,
                duration,
            } => {
                w.open("if self.tasks[B].flags & STEP == 0 {");
                let (call, vals) = self.command_args(w, *actuator, args, s, b);
                w.line(format!(
                    "let ms = secs_to_ms({});",
                    bare(&self.expr(duration, s, b))
                ));
                w.line(format!(
                    "hal.{}({});",
                    self.hal.actuators[*actuator],
                    call.join(", ")
                ));
                w.line(format!("let args = Args::of(&[{}]);", vals.join(", ")));
                w.line(format!(
                    "hal.event(now_ms, Event::Command {{ b: me, actuator: {actuator}, args }});"
                ));
                w.line(format!("self.tasks[B].for_actuator = {actuator};"));
                w.line("self.tasks[B].for_args = Kept::of(&args);");
                w.line("self.begin_step(B, now_ms, ms);");
                w.close("}");
                w.open("if !self.step_done(B, now_ms) {");
                w.line("return;");
                w.close("}");
                w.line(next);
            }
            Instr::Call { op, args, dest } => {
                let o = &self.m.platform.ops[*op];
                let (start, poll, _) = &self.hal.ops[*op];
                w.open("if self.tasks[B].flags & OP == 0 {");
                let mut call = Vec::new();
                for (i, a) in args.iter().enumerate() {
                    w.line(format!(
                        "let a{i}: {} = {};",
                        value_ty(&a.ty),
                        bare(&self.expr(a, s, b))
                    ));
                    call.push(format!("a{i}"));
                }
                call.push("now_ms".into());
                call.push(o.takes_ms.to_string());
                w.line(format!("hal.{start}({});", call.join(", ")));
                w.line(format!(
                    "self.op_started(hal, now_ms, S, B, {op}, {});",
                    t.keeps_winner
                ));
                if t.ends_turn {
                    w.line("return; // first polled in the next turn");
                }
                w.close("}");
                let bind = if dest.is_some() && o.ret.is_some() {
                    "v"
                } else {
                    "_"
                };
                w.open(format!("match hal.{poll}(now_ms) {{"));
                w.line("Poll::Pending => return,");
                w.open(format!("Poll::Ready({bind}) => {{"));
                w.line("self.op_ended(hal, now_ms, S, B);");
                if let (Some(d), Some(ret)) = (dest, &o.ret) {
                    let ty = self.place_ty(*d, s, b);
                    w.line(format!(
                        "{} = {};",
                        self.place_code(*d, s, b),
                        bare(&store(conv_code("v".into(), ret, ty), ty))
                    ));
                }
                w.line(next);
                w.close("}");
                w.close("}");
            }
            Instr::Push { stack, value } => {
                let elem = match self.place_ty(*stack, s, b) {
                    Type::Stack(t, _) => (**t).clone(),
                    _ => value.ty.clone(),
                };
                let code = store(self.expr(value, s, b), &elem);
                w.line(format!("let v = {};", bare(&code)));
                w.line(format!("{}.push(v);", self.place_code(*stack, s, b)));
                w.line(next);
            }
            Instr::Pop { stack, dest } => {
                let sc = self.place_code(*stack, s, b);
                match dest {
                    Some(d) => {
                        let dty = self.place_ty(*d, s, b);
                        let elem = match self.place_ty(*stack, s, b) {
                            Type::Stack(t, _) => (**t).clone(),
                            _ => dty.clone(),
                        };
                        let v = store(
                            conv_code(load(format!("{sc}.pop()"), &elem), &elem, dty),
                            dty,
                        );
                        w.line(format!("{} = {};", self.place_code(*d, s, b), bare(&v)));
                    }
                    None => w.line(format!("{sc}.pop();")),
                }
                w.line(next);
            }
            Instr::Wait { duration } => {
                w.open("if self.tasks[B].flags & STEP == 0 {");
                w.line(format!(
                    "let ms = secs_to_ms({});",
                    bare(&self.expr(duration, s, b))
                ));
                w.line("self.begin_step(B, now_ms, ms);");
                w.close("}");
                w.open("if !self.step_done(B, now_ms) {");
                w.line("return;");
                w.close("}");
                w.line(next);
            }
            Instr::WaitUntil { cond } => {
                w.open(format!("if !{} {{", paren(self.expr(cond, s, b))));
                w.line("return;");
                w.close("}");
                w.line(next);
            }
            Instr::Jump { target } => w.line(self.set_pc(*target)),
            Instr::Branch { cond, then, els } => {
                w.line(format!(
                    "self.tasks[B].pc = if {} {{ {then} }} else {{ {els} }};",
                    bare(&self.expr(cond, s, b))
                ));
            }
            Instr::BranchSome {
                value,
                bind,
                some,
                none,
            } => {
                let p = Place::Local(*bind);
                let ty = self.place_ty(p, s, b);
                let inner = match &value.ty {
                    Type::Option(t) => (**t).clone(),
                    t => t.clone(),
                };
                let v = if matches!(value.ty, Type::Option(_) | Type::NoneLit) {
                    self.expr(value, s, b)
                } else {
                    format!("Some({})", self.expr(value, s, b))
                };
                w.open(format!("match {} {{", bare(&v)));
                w.open("Some(v) => {");
                w.line(format!(
                    "{} = {};",
                    self.place_code(p, s, b),
                    bare(&store(conv_code("v".into(), &inner, ty), ty))
                ));
                w.line(self.set_pc(*some));
                w.close("}");
                w.line(format!(
                    "None => {}",
                    self.set_pc(*none).trim_end_matches(';').to_string() + ","
                ));
                w.close("}");
            }
            Instr::Yield { target } => {
                w.line(self.set_pc(*target));
                if t.ends_turn {
                    w.line("return; // loop back-edge (rule D-17)");
                }
            }
            Instr::Lock { resources } => {
                w.open(format!(
                    "if !self.lock(hal, now_ms, S, B, &{}) {{",
                    u8_list(resources)
                ));
                w.line("return; // blocked (rule D-13)");
                w.close("}");
                w.line(next);
            }
            Instr::Unlock { resources } => {
                w.line(format!(
                    "self.unlock(hal, now_ms, S, B, &{});",
                    u8_list(resources)
                ));
                w.line(next);
            }
            Instr::Goto { state } => {
                w.line("self.finish(hal, now_ms, S, B);");
                w.line(format!(
                    "self.goto = {state}; // {}",
                    self.m
                        .states
                        .get(*state)
                        .map(|s| s.name.as_str())
                        .unwrap_or("?")
                ));
                w.line("return;");
            }
            Instr::End => {
                w.line("self.finish(hal, now_ms, S, B);");
                w.line("return;");
            }
        }
    }
}

/// Code of representation `from` as one of `to`, by the conversion table lowering uses
/// (`ir::eval::conversions`): for values that come from the `Hal` (op results) or a stack.
fn conv_code(code: String, from: &Type, to: &Type) -> String {
    let mut code = code;
    for c in crate::ir::eval::conversions(from, to) {
        code = match c {
            Conv::Widen => call("sem::widen", &[code]),
            Conv::PosOf => call("pos_of", &[code]),
            Conv::Some => call("Some", &[code]),
        };
    }
    code
}

/// `f(a, b, ...)` with each argument stripped of enclosing parentheses.
fn call(f: &str, args: &[String]) -> String {
    let a: Vec<&str> = args.iter().map(|x| bare(x)).collect();
    format!("{f}({})", a.join(", "))
}

/// `code` as the operand of a prefix operator: parenthesized only when it has a space outside
/// brackets (so `!x.full()` and `!sem::f_lt(a, b)` stay bare; rustc warns about needless
/// parentheses, F-1).
fn operand(code: String) -> String {
    let mut depth = 0i32;
    let spaced = code.chars().any(|c| {
        match c {
            '(' | '[' | '{' => depth += 1,
            ')' | ']' | '}' => depth -= 1,
            _ => {}
        }
        c == ' ' && depth == 0
    });
    if spaced {
        format!("({code})")
    } else {
        code
    }
}

fn paren(code: String) -> String {
    if bare(&code).len() != code.len() {
        code
    } else {
        format!("({code})")
    }
}

/// `code` without parentheses that enclose all of it (for statement positions, where rustc
/// would warn about them).
fn bare(code: &str) -> &str {
    let mut c = code;
    while c.starts_with('(') && c.ends_with(')') {
        let mut depth = 0i32;
        let mut closes_at_end = true;
        for (i, ch) in c.char_indices() {
            match ch {
                '(' => depth += 1,
                ')' => {
                    depth -= 1;
                    if depth == 0 && i != c.len() - 1 {
                        closes_at_end = false;
                        break;
                    }
                }
                _ => {}
            }
        }
        if !closes_at_end {
            break;
        }
        c = &c[1..c.len() - 1];
    }
    c
}

fn u8_list(items: &[usize]) -> String {
    let v: Vec<String> = items.iter().map(|d| d.to_string()).collect();
    format!("[{}]", v.join(", "))
}

fn zero_stored(ty: &Type) -> String {
    match ty {
        Type::Option(_) => "Opt::ZERO".into(),
        Type::Stack(..) => "Stack::EMPTY".into(),
        Type::Bool => "false".into(),
        Type::Int => "0".into(),
        Type::Color => "0".into(),
        Type::Pos => "Pos::ZERO".into(),
        Type::Pose => "Pose::ZERO".into(),
        t if is_f32(t) => "0.0".into(),
        _ => "()".into(),
    }
}

const EVENTS: &str = include_str!("events.rs.in");

/// `n` with `_` between groups of three digits (`10_000`), as the emitted code writes it.
fn grouped(n: u32) -> String {
    let d = n.to_string();
    let mut out = String::new();
    for (i, c) in d.chars().enumerate() {
        if i > 0 && (d.len() - i).is_multiple_of(3) {
            out.push('_');
        }
        out.push(c);
    }
    out
}
