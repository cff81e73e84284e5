//! The MBL parser: source text to [`ast::File`], with every syntax error it can find (E01xx).
//!
//! The grammar is `mbl.pest` (normative). A file is first parsed whole; only if that fails
//! does the recovery loop run: it cuts the source into items, members, behaviors and
//! statements at their boundaries (using the bracket structure from [`super::lexer`]),
//! parses each piece with its own entry rule, reports each failing piece once, and keeps
//! every piece that parsed. It knows nothing of names, types or the IR.
//!
//! Split along its seams: [`build`] turns pest pairs into the AST, [`describe`] turns a pest
//! error into an E01xx diagnostic, [`recover`] cuts a failing file into pieces. The keyword
//! lists here are checked both ways against `mbl.pest` (`tests` below).

mod build;
mod describe;
mod recover;

use build::Builder;
use describe::error_diag;
use recover::Recovery;

use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};
use crate::syntax::ast;
use crate::syntax::lexer;
use pest::Parser as _;

#[derive(pest_derive::Parser)]
#[grammar = "syntax/mbl.pest"]
pub(crate) struct MblParser;

/// Expressions nested deeper than this are refused (E0110).
pub const MAX_EXPR_DEPTH: usize = 128;

/// Words the grammar spells as keywords (`kw_*` rules) without reserving them: `on` (only
/// after `program NAME`) and the type constructors `option` and `stack` (only before `<`).
/// An editor highlights them with [`KEYWORDS`].
pub const CONTEXTUAL_KEYWORDS: &[&str] = &["on", "option", "stack"];

/// Every reserved word (S-2). `on` is not among them: it is special only after
/// `program NAME`, so the platform's `actuator beacon(on: bool)` keeps its natural name.
pub const KEYWORDS: &[&str] = &[
    "import",
    "platform",
    "program",
    "sensor",
    "actuator",
    "device",
    "stateful",
    "restore",
    "param",
    "op",
    "uses",
    "takes",
    "atomic",
    "var",
    "resource",
    "none",
    "inherit",
    "ceiling",
    "initial",
    "state",
    "behavior",
    "priority",
    "when",
    "every",
    "after",
    "always",
    "deadline",
    "preserves",
    "let",
    "if",
    "else",
    "loop",
    "repeat",
    "lock",
    "goto",
    "wait",
    "until",
    "for",
    "true",
    "false",
    "not",
    "and",
    "or",
];

pub fn is_keyword(w: &str) -> bool {
    KEYWORDS.contains(&w)
}

/// The words an item starts with (`item` in `mbl.pest`); recovery cuts a file before each.
pub(crate) const ITEM_STARTS: &[&str] = &["import", "platform", "program"];
/// The words a platform member starts with (`platform_member`).
pub(crate) const PLATFORM_MEMBER_STARTS: &[&str] = &["sensor", "actuator", "device", "param", "op"];
/// The words a program member starts with (`program_member`; `initial` before `state`).
pub(crate) const PROGRAM_MEMBER_STARTS: &[&str] = &["param", "var", "resource", "initial", "state"];
/// The word a state's member starts with (`behavior`).
pub(crate) const STATE_MEMBER_STARTS: &[&str] = &["behavior"];
/// The keywords a statement may start with (`stmt`); a statement may also start with a name.
pub(crate) const STMT_KEYWORDS: &[&str] = &["let", "if", "loop", "repeat", "lock", "goto", "wait"];

/// Parse one file. Always returns a File (with whatever items could be recovered) and every
/// syntax error found. ExprIds are taken from `*next_id` and incremented, so ids stay unique
/// across all files of a compilation.
pub fn parse_file(src: &str, file: FileId, next_id: &mut u32) -> (ast::File, Vec<Diagnostic>) {
    // The whole-file attempt runs without pest's error detail (it roughly halves the parse
    // time); its error is never shown, because a failing file goes through recovery below,
    // which re-parses the pieces with detail on.
    let lexed = lexer::lex(src, file);
    let whole = Span::new(file, 0, src.len());
    let too_deep = lexed.diags.iter().any(|d| d.code == Code::E0110);
    if !too_deep {
        if let Ok(mut pairs) = MblParser::parse(Rule::file, src) {
            let mut b = Builder::new(file, 0, next_id);
            let mut items = Vec::new();
            if let Some(f) = pairs.next() {
                for p in f.into_inner() {
                    if let Some(it) = b.item(p) {
                        items.push(it);
                    }
                }
            }
            let diags = b.diags;
            let f = ast::File {
                items,
                comments: lexed.comments,
                blank_lines: lexed.blank_lines,
                span: whole,
            };
            return (f, diags);
        }
    }
    let _detail = ErrorDetail::on();
    let mut r = Recovery {
        src,
        file,
        lexed: &lexed,
        next_id,
        diags: Vec::new(),
    };
    let items = if too_deep {
        Vec::new()
    } else {
        r.items(0, src.len())
    };
    let mut diags = r.diags;
    diags.extend(lexed.diags.iter().cloned());
    crate::diag::sort(&mut diags);
    let f = ast::File {
        items,
        comments: lexed.comments.clone(),
        blank_lines: lexed.blank_lines.clone(),
        span: whole,
    };
    (f, diags)
}

/// Parse a lone expression (used for `--set name=value` on the command line).
pub fn parse_expr(
    src: &str,
    file: FileId,
    next_id: &mut u32,
) -> Result<ast::Expr, Vec<Diagnostic>> {
    let _detail = ErrorDetail::on();
    let lexed = lexer::lex(src, file);
    if !lexed.diags.is_empty() {
        return Err(lexed.diags);
    }
    match MblParser::parse(Rule::expr_only, src) {
        Ok(mut pairs) => {
            let mut b = Builder::new(file, 0, next_id);
            let e = pairs
                .next()
                .and_then(|p| p.into_inner().find(|q| q.as_rule() == Rule::expr))
                .map(|p| b.expr(p));
            match e {
                Some(e) if b.diags.is_empty() => Ok(e),
                _ => Err(b.diags),
            }
        }
        Err(e) => Err(vec![error_diag(&e, src, file, &lexed, 0)]),
    }
}

/// Holds pest's error detail on while any parse that reports pest errors runs.
///
/// pest reads one process-wide flag when a parse starts. The fast whole-file attempt leaves it
/// alone, so it runs without detail whenever no recovery is in progress; a recovery (or a lone
/// expression parse) switches it on for its whole duration. Counting the holders under one
/// lock keeps the flag on while any of them, on any thread, still parses: otherwise one
/// finishing recovery could switch detail off under another and change its diagnostics.
struct ErrorDetail;

static DETAIL_HOLDERS: std::sync::Mutex<usize> = std::sync::Mutex::new(0);

impl ErrorDetail {
    fn on() -> ErrorDetail {
        let mut n = DETAIL_HOLDERS.lock().unwrap_or_else(|e| e.into_inner());
        *n += 1;
        pest::set_error_detail(true);
        ErrorDetail
    }
}

impl Drop for ErrorDetail {
    fn drop(&mut self) {
        let mut n = DETAIL_HOLDERS.lock().unwrap_or_else(|e| e.into_inner());
        *n = n.saturating_sub(1);
        if *n == 0 {
            pest::set_error_detail(false);
        }
    }
}

#[cfg(test)]
mod grammar_tests;
