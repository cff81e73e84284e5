//! Firmware emitter: IR + analysis in, a `#![no_std]` Rust crate out (`mindartc build --emit
//! rust`). The crate behaves exactly like the interpreter, tick for tick (rules F-n of
//! `docs/spec.md`, on top of D-n of `docs/spec.md`), against a `Hal` trait
//! generated from the platform.
//!
//! Reads only [`crate::ir`] (and the analysis' plain data); must not know the AST, the checker
//! or the runtime. Writing to disk is [`write_crate`]; everything else is pure.

pub mod adapter;
mod hal;
pub mod layout;
pub mod mock;
mod names;
mod rust;
mod writer;

use crate::analysis::Analysis;
use crate::ir::Module;
use crate::source::SourceMap;
use std::path::{Path, PathBuf};

/// `lang/src/mathf.rs`, copied verbatim into every crate so both consumers share one math.
pub const MATHF: &str = include_str!("../mathf.rs");

/// `lang/src/sem.rs`, the meaning of values (operators, comparisons, builtins), copied
/// verbatim beside `mathf.rs`: the interpreter's evaluator and the firmware call the same
/// functions.
pub const SEM: &str = include_str!("../sem.rs");

/// Name of the marker file that identifies a directory as one of our outputs.
pub const MARKER: &str = ".mindartc-crate";

/// An emitted crate, in memory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EmittedCrate {
    pub name: String,
    /// `(path relative to the crate root, contents)`.
    pub files: Vec<(String, String)>,
    /// Static RAM of the program: `size_of::<Program>()`, by the crate's repr(C) layout.
    pub state_bytes: usize,
}

impl EmittedCrate {
    pub fn file(&self, path: &str) -> Option<&str> {
        self.files
            .iter()
            .find(|(p, _)| p == path)
            .map(|(_, c)| c.as_str())
    }
}

#[derive(Debug)]
pub enum EmitError {
    /// The target exists, is not empty, and is not a crate we wrote (no marker file).
    NotOurs(PathBuf),
    /// The target exists and is not a directory.
    NotADirectory(PathBuf),
    Io(PathBuf, std::io::Error),
}

impl std::fmt::Display for EmitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EmitError::NotOurs(p) => write!(
                f,
                "{} exists and is not a crate mindartc wrote (no {MARKER}); use --force to replace it",
                p.display()
            ),
            EmitError::NotADirectory(p) => write!(f, "{} exists and is not a directory", p.display()),
            EmitError::Io(p, e) => write!(f, "{}: {e}", p.display()),
        }
    }
}

impl std::error::Error for EmitError {}

/// A valid Cargo package name from a program name (`Forager` → `forager-firmware`).
pub fn default_crate_name(program: &str) -> String {
    let n = names::snake(program)
        .trim_end_matches('_')
        .replace('_', "-");
    format!("{n}-firmware")
}

/// Emit the crate for `module`. `analysis` gives the effective priorities and blocking bounds
/// documented beside the priority table (the tables themselves are the IR's, which the
/// interpreter reads too); `sources` resolves spans to the `.mbl` lines named in the comments
/// (spans whose file is not in it get no comment).
pub fn emit_rust(
    module: &Module,
    analysis: &Analysis,
    sources: &SourceMap,
    crate_name: &str,
) -> EmittedCrate {
    let g = rust::generate(module, Some(analysis), sources);
    let lib_name = crate_name.replace('-', "_");
    let cargo = format!(
        "[package]\nname = \"{crate_name}\"\nversion = \"0.1.0\"\nedition = \"2021\"\ndescription = \"Firmware for MBL program {}, emitted by mindartc\"\npublish = false\n\n[lib]\nname = \"{lib_name}\"\npath = \"src/lib.rs\"\n\n[dependencies]\n\n[features]\n# `mock`: the mock board of `src/mock.rs` for host tests (uses `std`).\nmock = []\n\n# A stand-alone crate, not a member of an enclosing workspace.\n[workspace]\n",
        module.name
    );
    let lib = format!(
        "//! Firmware for MBL program `{}`, emitted by mindartc. No heap, no unsafe, no dependencies.\n//! Static RAM: {} bytes (`STATE_BYTES`).\n#![no_std]\n#![forbid(unsafe_code)]\n\npub mod mathf;\npub mod sem;\nmod program;\n/// A mock board for host tests (rule F-8): the crate's own tests and feature `mock`.\n#[cfg(any(test, feature = \"mock\"))]\npub mod mock;\n\npub use program::*;\n",
        module.name, g.state_bytes
    );
    EmittedCrate {
        name: crate_name.to_string(),
        files: vec![
            (
                MARKER.to_string(),
                "This crate was written by `mindartc build --emit rust`.\n".to_string(),
            ),
            ("Cargo.toml".to_string(), cargo),
            ("src/lib.rs".to_string(), lib),
            ("src/mathf.rs".to_string(), MATHF.to_string()),
            ("src/sem.rs".to_string(), SEM.to_string()),
            ("src/program.rs".to_string(), g.source),
            ("src/mock.rs".to_string(), mock::mock_board(module)),
        ],
        state_bytes: g.state_bytes,
    }
}

/// Replace the crate's files in an existing directory one by one (temporary file beside each,
/// then rename), leaving every other file there alone.
fn update_in_place(krate: &EmittedCrate, dir: &Path) -> Result<(), EmitError> {
    use std::io::Write;
    for (rel, contents) in &krate.files {
        let path = dir.join(rel);
        let d = path.parent().unwrap_or(dir);
        std::fs::create_dir_all(d).map_err(io(d))?;
        let mut tmp = tempfile::NamedTempFile::new_in(d).map_err(io(d))?;
        tmp.write_all(contents.as_bytes()).map_err(io(&path))?;
        tmp.persist(&path)
            .map_err(|e| EmitError::Io(path.clone(), e.error))?;
    }
    Ok(())
}

fn io(p: &Path) -> impl FnOnce(std::io::Error) -> EmitError + '_ {
    move |e| EmitError::Io(p.to_path_buf(), e)
}

/// Write atomically: build the crate in a temp dir beside `dir`, then rename it into place.
/// Refuses to replace an existing non-empty directory that is not one of our outputs (marker
/// file [`MARKER`]) unless `force`. Into an existing directory only the crate's own files are
/// replaced, each atomically: files the user added there (`Cargo.lock`, `target/`, a
/// `src/extra.rs`) are kept.
pub fn write_crate(krate: &EmittedCrate, dir: &Path, force: bool) -> Result<(), EmitError> {
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if dir.exists() {
        if !dir.is_dir() {
            return Err(EmitError::NotADirectory(dir.to_path_buf()));
        }
        let empty = std::fs::read_dir(dir).map_err(io(dir))?.next().is_none();
        if !empty && !dir.join(MARKER).is_file() && !force {
            return Err(EmitError::NotOurs(dir.to_path_buf()));
        }
    }
    if dir.exists() {
        return update_in_place(krate, dir);
    }
    std::fs::create_dir_all(&parent).map_err(io(&parent))?;
    let tmp = tempfile::Builder::new()
        .prefix(".mindartc-emit-")
        .tempdir_in(&parent)
        .map_err(io(&parent))?;
    for (rel, contents) in &krate.files {
        let path = tmp.path().join(rel);
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d).map_err(io(d))?;
        }
        std::fs::write(&path, contents).map_err(io(&path))?;
    }
    if dir.exists() {
        // Move the old crate aside first so a failure leaves either the old or the new one.
        let old = tempfile::Builder::new()
            .prefix(".mindartc-old-")
            .tempdir_in(&parent)
            .map_err(io(&parent))?;
        let aside = old.path().join("crate");
        std::fs::rename(dir, &aside).map_err(io(dir))?;
        if let Err(e) = std::fs::rename(tmp.path(), dir) {
            let _ = std::fs::rename(&aside, dir);
            return Err(EmitError::Io(dir.to_path_buf(), e));
        }
        drop(old);
    } else {
        std::fs::rename(tmp.path(), dir).map_err(io(dir))?;
    }
    // The temp dir now lives at `dir`; do not let its guard delete it.
    let _ = tmp.keep();
    Ok(())
}
