//! `mindart-lang`: the MBL compiler library.
//!
//! Pipeline: source text → [`syntax`] (AST with spans) → [`check`] (checked program: types,
//! names, well-formedness) → [`ir`] (one lowered form) → {[`analysis`] (hazards), the
//! interpreter in `mindart-runtime`, [`emit`] (firmware)}. Each stage returns plain data and
//! [`diag::Diagnostic`]s; nothing here prints or exits.

#![forbid(unsafe_code)]

pub mod analysis;
pub mod check;
pub mod codes;
pub mod diag;
pub mod emit;
pub mod explain;
pub mod fix;
pub mod ir;
pub mod mathf;
pub mod pipeline;
pub mod sem;

pub mod source;
pub mod stdlib;
pub mod syntax;
pub mod types;
