//! A coarse token scan of MBL source, used beside the pest grammar for what a PEG cannot do
//! well: collecting comments for the formatter, reporting lexical errors (unterminated string
//! or block comment, stray character, unbalanced brackets) once each, and telling the recovery loop where
//! brackets open and close so it can resynchronise at member and statement boundaries.
//!
//! It must agree with `mbl.pest` on what is a comment, a string and a bracket; it knows
//! nothing of the grammar's productions.

use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};
use crate::syntax::ast::Comment;

/// Brackets nested deeper than this are refused (E0110), so no later recursive pass can run
/// out of stack on hostile input.
pub const MAX_NESTING: usize = 64;

/// Every construct a later pass recurses on, counted together: open brackets, the links of an
/// `else if` / `else if let` chain, and the `option<` / `stack<` of a type. Deeper than this is
/// refused (E0110) before the grammar runs, so no pass can run out of stack (S-17).
pub const MAX_RECURSION: usize = 256;

/// The lexer keeps at most this many of its diagnostics; the rest are counted in a note on
/// the last one kept, so a file of garbage costs memory for a screenful, not per byte.
pub const MAX_LEX_DIAGNOSTICS: usize = 100;

fn push_capped(diags: &mut Vec<Diagnostic>, omitted: &mut usize, d: Diagnostic) {
    if diags.len() < MAX_LEX_DIAGNOSTICS {
        diags.push(d);
    } else {
        *omitted += 1;
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TokKind {
    /// An identifier-shaped word (keyword or name).
    Word,
    /// Digits with an optional fraction and suffix.
    Number,
    Str,
    Color,
    Open(u8),
    Close(u8),
    /// Any other punctuation (`:`, `,`, `->`, `==`, `+`, ...).
    Punct,
}

#[derive(Clone, Debug)]
pub struct Tok {
    pub kind: TokKind,
    pub start: usize,
    pub end: usize,
    /// First token on its line.
    pub line_first: bool,
    /// Column (in bytes) of the first token of this token's line: its indentation.
    pub indent: usize,
    /// Bracket depth outside this token (an opener and its closer have the depth around them).
    pub depth: usize,
    /// For an opener: the byte offset where its contents end (its closer's start, or where
    /// the recovery decided it must have been closed) and the offset after its closer.
    pub close: Option<(usize, usize)>,
}

pub struct Lexed {
    pub toks: Vec<Tok>,
    pub comments: Vec<Comment>,
    /// Start of each run of blank lines (see [`crate::syntax::ast::File::blank_lines`]).
    pub blank_lines: Vec<u32>,
    pub diags: Vec<Diagnostic>,
}

fn is_word_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}
fn is_word_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

pub fn closer_of(open: u8) -> u8 {
    match open {
        b'(' => b')',
        b'[' => b']',
        _ => b'}',
    }
}

pub fn lex(src: &str, file: FileId) -> Lexed {
    let b = src.as_bytes();
    let mut toks: Vec<Tok> = Vec::new();
    let mut comments = Vec::new();
    let mut diags = Vec::new();
    let mut i = 0;
    let mut line_start = 0;
    let mut line_has_tok = false;
    let mut line_has_comment = false;
    let mut prev_blank = false;
    let mut blank_lines = Vec::new();
    let mut indent = 0;
    let mut unterminated_comment = false;
    let mut omitted = 0usize;
    let sp = |s: usize, e: usize| Span::new(file, s, e);
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            let blank = !line_has_tok && !line_has_comment;
            if blank && !prev_blank && line_start > 0 {
                blank_lines.push(line_start as u32);
            }
            prev_blank = blank;
            i += 1;
            line_start = i;
            line_has_tok = false;
            line_has_comment = false;
            continue;
        }
        if c == b' ' || c == b'\t' || c == b'\r' {
            i += 1;
            continue;
        }
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            let end = src[i..].find('\n').map(|n| i + n).unwrap_or(b.len());
            let text = src[i..end].trim_end_matches('\r');
            comments.push(Comment {
                text: text.to_string(),
                own_line: !line_has_tok,
                span: sp(i, i + text.len()),
            });
            line_has_comment = true;
            i = end;
            continue;
        }
        if c == b'/' && b.get(i + 1) == Some(&b'*') {
            // A block comment ends at the first `*/`; it does not nest (S-15).
            let close = src.get(i + 2..).and_then(|rest| rest.find("*/"));
            let end = match close {
                Some(n) => i + 2 + n + 2,
                None => {
                    unterminated_comment = true;
                    diags.push(
                        Diagnostic::error(
                            Code::E0111,
                            "unterminated block comment",
                            sp(i, i + 2),
                            "this comment has no closing `*/`",
                        )
                        .with_help(
                            "close the comment with `*/`; block comments do not nest, so an \
                             inner `/*` does not need its own `*/`",
                        ),
                    );
                    b.len()
                }
            };
            comments.push(Comment {
                text: src[i..end].to_string(),
                own_line: !line_has_tok,
                span: sp(i, end),
            });
            line_has_comment = true;
            // Lines the comment spans are neither blank nor indented code: the next token's
            // indentation is measured from the comment's last line.
            if let Some(nl) = src[i..end].rfind('\n') {
                line_start = i + nl + 1;
            }
            i = end;
            continue;
        }
        let start = i;
        let kind;
        if is_word_start(c) {
            while i < b.len() && is_word_char(b[i]) {
                i += 1;
            }
            kind = TokKind::Word;
        } else if c.is_ascii_digit() {
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            if b.get(i) == Some(&b'.') && b.get(i + 1).is_some_and(|d| d.is_ascii_digit()) {
                i += 1;
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
            }
            while i < b.len() && is_word_char(b[i]) {
                i += 1;
            }
            kind = TokKind::Number;
        } else if c == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                i += 1;
            }
            if b.get(i) == Some(&b'"') {
                i += 1;
            } else {
                push_capped(
                    &mut diags,
                    &mut omitted,
                    Diagnostic::error(
                        Code::E0105,
                        "unterminated string literal",
                        sp(start, i),
                        "this string has no closing `\"`",
                    )
                    .with_help("close the string with `\"` on the same line"),
                );
            }
            kind = TokKind::Str;
        } else if c == b'#' && b.get(i + 1).is_some_and(|&d| is_word_start(d)) {
            i += 1;
            while i < b.len() && is_word_char(b[i]) {
                i += 1;
            }
            kind = TokKind::Color;
        } else if matches!(c, b'(' | b'{' | b'[') {
            i += 1;
            kind = TokKind::Open(c);
        } else if matches!(c, b')' | b'}' | b']') {
            i += 1;
            kind = TokKind::Close(c);
        } else if b"=!<>-".contains(&c)
            && matches!(
                (c, b.get(i + 1)),
                (b'=' | b'!' | b'<' | b'>', Some(b'=')) | (b'-', Some(b'>'))
            )
        {
            i += 2;
            kind = TokKind::Punct;
        } else if b":,.=<>+-*/".contains(&c) {
            i += 1;
            kind = TokKind::Punct;
        } else {
            // One whole character, however many bytes, so the span is on a char boundary.
            let len = src[i..].chars().next().map(char::len_utf8).unwrap_or(1);
            i += len;
            let shown = &src[start..i];
            let d = Diagnostic::error(
                Code::E0106,
                format!("stray character `{}` in the program", shown.escape_debug()),
                sp(start, i),
                "not part of any MBL token",
            );
            let d = match c {
                b'#' => d.with_help("a color literal is `#` followed by a name, as in `#red`"),
                b'!' => d.with_help("negation is written `not`; `!=` is not-equal"),
                b'&' | b'|' => d.with_help("write `and` / `or`"),
                b';' => d.with_help("statements need no separator: put each on its own line"),
                b'/' | b'*' => d,
                _ => d.with_help("remove it"),
            };
            // A run of stray characters is one error.
            if let Some(last) = diags.last_mut() {
                if last.code == Code::E0106 && last.primary.span.end as usize == start {
                    last.primary.span.end = i as u32;
                    continue;
                }
            }
            push_capped(&mut diags, &mut omitted, d);
            continue;
        }
        let first = !line_has_tok;
        if first {
            indent = start - line_start;
        }
        line_has_tok = true;
        toks.push(Tok {
            kind,
            start,
            end: i,
            line_first: first,
            indent,
            depth: 0,
            close: None,
        });
    }
    // An unterminated comment swallows the closers after it: reporting each bracket it left
    // open would only repeat E0111.
    match_brackets(
        &mut toks,
        src.len(),
        file,
        &mut diags,
        &mut omitted,
        !unterminated_comment,
    );
    check_recursion(&toks, src, file, &mut diags);
    if omitted > 0 {
        if let Some(last) = diags.last_mut() {
            last.omitted += omitted;
            last.notes.push(format!(
                "{omitted} more lexical error{} after this one not reported",
                if omitted == 1 { "" } else { "s" }
            ));
        }
    }
    Lexed {
        toks,
        comments,
        blank_lines,
        diags,
    }
}

/// Pairs brackets and sets depths. A closer that is first on a line indented less than its
/// would-be opener's line is taken to close an outer bracket: the inner opener is reported
/// unclosed (E0102) there, the way a reader who trusts the indentation would see it.
fn match_brackets(
    toks: &mut [Tok],
    eof: usize,
    file: FileId,
    diags: &mut Vec<Diagnostic>,
    omitted: &mut usize,
    report_unclosed_at_eof: bool,
) {
    let mut stack: Vec<usize> = Vec::new();
    for k in 0..toks.len() {
        match toks[k].kind {
            TokKind::Open(_) => {
                toks[k].depth = stack.len();
                stack.push(k);
                if stack.len() > MAX_NESTING {
                    // The file is refused whole (the parser does not run on it): the rest of
                    // its brackets need no pairing, which on a hostile file would cost
                    // O(openers) per closer.
                    for t in toks.iter_mut().skip(k) {
                        t.depth = MAX_NESTING;
                    }
                    for &o in &stack {
                        toks[o].close = Some((eof, eof));
                    }
                    diags.push(
                        Diagnostic::error(
                            Code::E0110,
                            "brackets nested too deeply",
                            Span::new(file, toks[k].start, toks[k].end),
                            format!("more than {MAX_NESTING} levels of nesting"),
                        )
                        .with_help("split the expression or block into smaller pieces"),
                    );
                    return;
                }
            }
            TokKind::Close(c) => {
                // Pop openers this closer skips over because of indentation or kind; a run of
                // them is one E0102.
                let mut skipped: Vec<usize> = Vec::new();
                loop {
                    let Some(&top) = stack.last() else {
                        toks[k].depth = 0;
                        push_capped(
                            diags,
                            omitted,
                            Diagnostic::error(
                                Code::E0108,
                                format!("unexpected closing `{}`", c as char),
                                Span::new(file, toks[k].start, toks[k].end),
                                "nothing is open here",
                            )
                            .with_help(
                                "remove it, or add the opening bracket it was meant to close",
                            ),
                        );
                        break;
                    };
                    let TokKind::Open(o) = toks[top].kind else {
                        break;
                    };
                    let same_kind = closer_of(o) == c;
                    let dedented = toks[k].line_first && toks[k].indent < toks[top].indent;
                    let outer_matches = stack[..stack.len() - 1].iter().rev().any(|&o2| {
                        matches!(toks[o2].kind, TokKind::Open(x) if closer_of(x) == c)
                            && (!toks[k].line_first || toks[k].indent >= toks[o2].indent)
                    });
                    if same_kind && !(dedented && outer_matches) {
                        stack.pop();
                        toks[top].close = Some((toks[k].start, toks[k].end));
                        toks[k].depth = stack.len();
                        break;
                    }
                    if !outer_matches {
                        // Nothing outside fits either: this closer is the stray one.
                        toks[k].depth = stack.len();
                        push_capped(
                            diags,
                            omitted,
                            Diagnostic::error(
                                Code::E0108,
                                format!("unexpected closing `{}`", c as char),
                                Span::new(file, toks[k].start, toks[k].end),
                                format!("expected `{}` here", closer_of(o) as char),
                            )
                            .with_label(
                                Span::new(file, toks[top].start, toks[top].end),
                                "to close this bracket",
                            )
                            .with_help("remove it, or make it match the open bracket"),
                        );
                        break;
                    }
                    stack.pop();
                    toks[top].close = Some((toks[k].start, toks[k].start));
                    skipped.push(top);
                }
                if !skipped.is_empty() {
                    let d = unclosed(file, toks, &skipped, toks[k].start, toks[k].end);
                    push_capped(diags, omitted, d);
                }
            }
            _ => toks[k].depth = stack.len(),
        }
    }
    // Innermost first, like the openers a closer skips.
    let left: Vec<usize> = stack.iter().rev().copied().collect();
    for &top in &left {
        toks[top].close = Some((eof, eof));
    }
    if report_unclosed_at_eof && !left.is_empty() {
        diags.push(unclosed(file, toks, &left, eof, eof));
    }
}

/// E0110 once when brackets, `else if` links and type arguments together nest deeper than
/// [`MAX_RECURSION`].
fn check_recursion(toks: &[Tok], src: &str, file: FileId, diags: &mut Vec<Diagnostic>) {
    if diags.iter().any(|d| d.code == Code::E0110) {
        return;
    }
    // Per open bracket: the `else if` links and open type arguments at that level.
    let mut frames: Vec<(usize, usize)> = vec![(0, 0)];
    let mut extra = 0usize;
    let text = |t: &Tok| src.get(t.start..t.end).unwrap_or("");
    for (k, t) in toks.iter().enumerate() {
        let next = toks.get(k + 1);
        match t.kind {
            TokKind::Open(_) => frames.push((0, 0)),
            TokKind::Close(_) if frames.len() > 1 => {
                if let Some((c, a)) = frames.pop() {
                    extra -= c + a;
                }
            }
            TokKind::Word => {
                let w = text(t);
                let Some(top) = frames.last_mut() else {
                    continue;
                };
                let next_is = |s: &str| next.is_some_and(|n| text(n) == s);
                if w == "else" && next_is("if") {
                    top.0 += 1;
                    extra += 1;
                } else if w == "if" && !(k > 0 && text(&toks[k - 1]) == "else") {
                    extra -= top.0;
                    top.0 = 0;
                } else if (w == "option" || w == "stack") && next_is("<") {
                    top.1 += 1;
                    extra += 1;
                }
            }
            TokKind::Punct if text(t) == ">" => {
                if let Some(top) = frames.last_mut() {
                    if top.1 > 0 {
                        top.1 -= 1;
                        extra -= 1;
                    }
                }
            }
            _ => {}
        }
        if frames.len() - 1 + extra > MAX_RECURSION {
            diags.push(
                Diagnostic::error(
                    Code::E0110,
                    "program nested too deeply",
                    Span::new(file, t.start, t.end),
                    format!(
                        "more than {MAX_RECURSION} levels of nesting \
                         (brackets, `else if` links and `option<`/`stack<` together)"
                    ),
                )
                .with_help(
                    "split the `else if` chain, the block or the nested type into smaller \
                     pieces",
                ),
            );
            return;
        }
    }
}

/// One E0102 for a run of unclosed openers (`run[0]` the innermost), located where a closer
/// was expected: the innermost opener is labelled, and the others are counted.
fn unclosed(file: FileId, toks: &[Tok], run: &[usize], at: usize, at_end: usize) -> Diagnostic {
    let open = &toks[run[0]];
    let o = match open.kind {
        TokKind::Open(o) => o,
        _ => b'{',
    };
    let c = closer_of(o) as char;
    let d = Diagnostic::error(
        Code::E0102,
        format!("unclosed `{}`", o as char),
        Span::new(file, at, at_end),
        format!("expected `{c}` before this"),
    )
    .with_label(
        Span::new(file, open.start, open.end),
        "this bracket is never closed",
    );
    match run.last() {
        Some(&outer) if run.len() > 1 => {
            let o2 = &toks[outer];
            d.with_label(
                Span::new(file, o2.start, o2.end),
                format!(
                    "{} more brackets, from this one on, are never closed",
                    run.len() - 1
                ),
            )
            .with_note(format!("{} brackets are unclosed here", run.len()))
            .with_help(format!(
                "add the missing `{c}` and the closers of the others"
            ))
        }
        _ => d.with_help(format!("add the missing `{c}`")),
    }
}
