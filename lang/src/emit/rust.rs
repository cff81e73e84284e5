//! The program part of an emitted crate: tables, state struct, and one resumable state machine
//! per behavior (a `match pc` with one arm per IR instruction), following rules D-1..D-21 of
//! `docs/spec.md` exactly as the interpreter does; rules F-n of `docs/spec.md`.
//!
//! This file owns the generator's context (`Gen`: the names chosen for params, vars, behaviors
//! and their locals) and the order of the emitted file. The parts, in the manner of RTIC's
//! `codegen/`: `ids` (typed ids of the platform's and program's members), `tables` (priority tables), `state` (the storage structs and
//! constructor), `dispatch` (the glue the kernel calls), `behaviors` (one state machine per
//! behavior) and `expr` (expressions, literals, loads and stores).
//!
//! Knows the IR and Rust syntax; must not know the AST, the checker or the interpreter's code.

use super::hal::{self, HalNames};
use super::layout::{self, array, stored, value_ty, Layout, StructDef, U16, U32, U8};
use super::names::{camel, snake, Namespace};
use super::writer::Writer;
use crate::analysis::Analysis;
use crate::check::{Builtin, StackMethod};
use crate::ir::timing::InstrTiming;
use crate::ir::*;
use crate::source::{SourceMap, Span};
use crate::syntax::ast::Protocol;
use crate::types::Type;

mod behaviors;
mod dispatch;
mod expr;
mod ids;
mod state;
mod tables;

use expr::*;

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
    ids: ids::Ids,
    max_behaviors: usize,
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
    let g = Gen {
        m,
        analysis,
        sources,
        hal,
        params,
        vars,
        behaviors,
        ids: ids::ids(m),
        max_behaviors,
    };
    g.program()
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

        self.id_enums(&mut w);
        self.tables(&mut w);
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
        w.line("/// Size of [`Program`] in bytes: all of the program's static RAM (no heap; `tick` needs stack on top).");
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
}

const EVENTS: &str = include_str!("events.rs.in");
