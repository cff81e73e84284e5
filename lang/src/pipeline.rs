//! The whole front half in one call: check, lower (with `--set` overrides), analyze. What the
//! CLI, the runtime's tests and the emitter's tests use so that every consumer sees a program
//! the same way.

use crate::analysis::{self, Analysis};
use crate::check::{self, CheckedProgram, Compilation};
use crate::diag::{self, Diagnostic};
use crate::ir::{self, Module};
use crate::source::SourceMap;
use std::path::Path;

pub struct Compiled {
    pub sources: SourceMap,
    /// The parsed files, index == `FileId.0` (the root first): what the outline of an editor
    /// shows even when checking failed.
    pub files: Vec<crate::syntax::ast::File>,
    pub checked: Option<CheckedProgram>,
    /// Present when the file holds a program that checked and lowered (hazards may still be
    /// reported: see `has_errors`).
    pub module: Option<Module>,
    pub analysis: Option<Analysis>,
    /// Every diagnostic of every stage, sorted by position.
    pub diagnostics: Vec<Diagnostic>,
}

impl Compiled {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(|d| d.is_error())
    }
    /// The module and its analysis, only when there are no errors at all.
    pub fn clean(&self) -> Option<(&Module, &Analysis)> {
        if self.has_errors() {
            return None;
        }
        Some((self.module.as_ref()?, self.analysis.as_ref()?))
    }
}

/// Check, lower and analyze a file on disk. Err only when the root file cannot be read.
pub fn compile_path(path: &Path, overrides: &[String]) -> std::io::Result<Compiled> {
    Ok(finish(check::check_path(path)?, overrides))
}

/// Check, lower and analyze source text (imports relative to `name`'s directory).
pub fn compile_str(name: &str, src: &str, overrides: &[String]) -> Compiled {
    finish(check::check_str(name, src), overrides)
}

fn finish(c: Compilation, overrides: &[String]) -> Compiled {
    let Compilation {
        mut sources,
        files,
        checked,
        mut diagnostics,
    } = c;
    let mut module = None;
    let mut analysis = None;
    if let Some(ch) = checked.as_ref().filter(|ch| ch.program.is_some()) {
        match ir::lower::lower(ch, &mut sources, overrides) {
            Ok(m) => {
                let a = analysis::analyze(&m);
                diagnostics.extend(a.diagnostics.iter().cloned());
                analysis = Some(a);
                module = Some(m);
            }
            Err(ds) => diagnostics.extend(ds),
        }
    }
    diag::sort(&mut diagnostics);
    Compiled {
        sources,
        files,
        checked,
        module,
        analysis,
        diagnostics,
    }
}
