//! The canonical layout of MBL source.

use crate::diag::Diagnostic;
use crate::syntax::ast;

pub fn format_file(_file: &ast::File) -> String {
    String::new()
}

pub fn format_source(_src: &str) -> Result<String, Vec<Diagnostic>> {
    Ok(String::new())
}
