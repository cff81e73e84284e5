//! Syntax: the pest grammar (`mbl.pest`, the normative syntax), the AST, the parser with error
//! recovery (codes E01xx), and the formatter. Knows nothing of types, names or the IR.

pub mod ast;
pub mod format;
pub mod lexer;
pub mod parser;

pub use format::{format_file, format_source};
pub use parser::{parse_expr, parse_file};
