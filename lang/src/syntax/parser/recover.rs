//! Error recovery: when the whole file does not parse, cut it into items, members, behaviors
//! and statements at their boundaries (the bracket structure from the lexer), parse each piece
//! with its own entry rule, report each failing piece once and keep every piece that parsed.

use super::build::{assemble_behavior, Builder};
use super::{
    error_diag, is_keyword, MblParser, Rule, ITEM_STARTS, PLATFORM_MEMBER_STARTS,
    PROGRAM_MEMBER_STARTS, STATE_MEMBER_STARTS, STMT_KEYWORDS,
};
use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};
use crate::syntax::ast::*;
use crate::syntax::lexer::{Lexed, Tok, TokKind};
use pest::iterators::Pair;
use pest::Parser as _;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Ctx {
    Items,
    Platform,
    Program,
    State,
    Block,
}

pub(super) struct Recovery<'a> {
    pub(super) src: &'a str,
    pub(super) file: FileId,
    pub(super) lexed: &'a Lexed,
    pub(super) next_id: &'a mut u32,
    pub(super) diags: Vec<Diagnostic>,
}

impl Recovery<'_> {
    fn text(&self, t: &Tok) -> &str {
        self.src.get(t.start..t.end).unwrap_or("")
    }

    /// Indices of the tokens in `[lo, hi)` at bracket depth `depth`.
    fn level(&self, lo: usize, hi: usize, depth: usize) -> Vec<usize> {
        (0..self.lexed.toks.len())
            .filter(|&k| {
                let t = &self.lexed.toks[k];
                t.start >= lo && t.start < hi && t.depth == depth
            })
            .collect()
    }

    fn starts_piece(&self, ctx: Ctx, k: usize, prev: Option<usize>) -> bool {
        let t = &self.lexed.toks[k];
        let w = self.text(t);
        let prev_text = prev.map(|p| self.text(&self.lexed.toks[p])).unwrap_or("");
        if t.kind != TokKind::Word {
            return false;
        }
        match ctx {
            Ctx::Items => ITEM_STARTS.contains(&w),
            Ctx::Platform => PLATFORM_MEMBER_STARTS.contains(&w),
            // `initial state` is one piece: `state` after `initial` does not start another.
            Ctx::Program => {
                PROGRAM_MEMBER_STARTS.contains(&w) && !(w == "state" && prev_text == "initial")
            }
            Ctx::State => STATE_MEMBER_STARTS.contains(&w),
            Ctx::Block => {
                let kw_start = STMT_KEYWORDS.contains(&w);
                if !kw_start && (is_keyword(w) || !t.line_first) {
                    return false;
                }
                // A statement keyword, or a name first on its line, starts a statement unless
                // what precedes left something open (an operator, a comma, a keyword wanting
                // an operand, as `let` before `loop` in `let loop = 1`).
                match prev.map(|p| &self.lexed.toks[p]) {
                    None => true,
                    Some(p) => match p.kind {
                        TokKind::Punct | TokKind::Open(_) => false,
                        TokKind::Word => {
                            let pt = self.text(p);
                            !is_keyword(pt) || matches!(pt, "true" | "false" | "none")
                        }
                        _ => true,
                    },
                }
            }
        }
    }

    /// Cut `[lo, hi)` (the inside of a container at `depth`) into pieces.
    fn pieces(&self, ctx: Ctx, lo: usize, hi: usize, depth: usize) -> Vec<(usize, usize)> {
        let lvl = self.level(lo, hi, depth);
        let mut starts = Vec::new();
        let mut prev = None;
        for &k in &lvl {
            if self.starts_piece(ctx, k, prev) {
                starts.push(self.lexed.toks[k].start);
            }
            prev = Some(k);
        }
        // Anything before the first piece is a piece of its own (and will fail to parse).
        let first_tok = self
            .lexed
            .toks
            .iter()
            .find(|t| t.start >= lo && t.start < hi)
            .map(|t| t.start);
        if let Some(f) = first_tok {
            if starts.first() != Some(&f) {
                starts.insert(0, f);
            }
        }
        let mut out = Vec::new();
        for (i, &s) in starts.iter().enumerate() {
            let e = starts.get(i + 1).copied().unwrap_or(hi);
            out.push((s, e));
        }
        out
    }

    /// A lexical error already covers this piece: its own parse error would repeat it.
    fn covered(&self, a: usize, b: usize) -> bool {
        self.lexed.diags.iter().any(|d| {
            std::iter::once(&d.primary)
                .chain(d.secondary.iter())
                .any(|l| (l.span.start as usize) >= a && (l.span.start as usize) <= b)
        })
    }

    fn leaf_error(&mut self, e: &pest::error::Error<Rule>, a: usize, b: usize) {
        if self.covered(a, b) {
            return;
        }
        let d = error_diag(e, self.src, self.file, self.lexed, a);
        self.diags.push(d);
    }

    /// The first `{` at `depth` in `[a, b)`: (its start, contents end, after its closer).
    fn brace(&self, a: usize, b: usize, depth: usize) -> Option<(usize, usize, usize)> {
        self.lexed
            .toks
            .iter()
            .find(|t| {
                t.start >= a && t.start < b && t.depth == depth && t.kind == TokKind::Open(b'{')
            })
            .and_then(|t| t.close.map(|(ce, after)| (t.start, ce, after)))
    }

    fn trailing(&mut self, after: usize, b: usize, what: &str) {
        let stray = self
            .lexed
            .toks
            .iter()
            .find(|t| t.start >= after && t.start < b)
            .map(|t| (t.start, t.end));
        if let Some((s, e)) = stray {
            if self.covered(s, b) {
                return;
            }
            let text = self.src.get(s..e).unwrap_or("");
            self.diags.push(
                Diagnostic::error(
                    Code::E0101,
                    format!("unexpected `{text}` after the end of this {what}"),
                    Span::new(self.file, s, e),
                    "unexpected here",
                )
                .with_help("remove it, or move it inside the braces"),
            );
        }
    }

    pub(super) fn items(&mut self, lo: usize, hi: usize) -> Vec<Item> {
        let mut out = Vec::new();
        for (a, b) in self.pieces(Ctx::Items, lo, hi, 0) {
            let src = self.src;
            let text = src.get(a..b).unwrap_or("");
            match MblParser::parse(Rule::item_only, text) {
                Ok(pairs) => {
                    let mut bl = Builder::new(self.file, a, &mut *self.next_id);
                    for p in pairs.flatten().take(2) {
                        if matches!(p.as_rule(), Rule::import | Rule::platform | Rule::program) {
                            if let Some(it) = bl.item(p) {
                                out.push(it);
                            }
                            break;
                        }
                    }
                    self.diags.append(&mut bl.diags);
                }
                Err(e) => {
                    let w = self
                        .lexed
                        .toks
                        .iter()
                        .find(|t| t.start == a)
                        .map(|t| self.text(t).to_string())
                        .unwrap_or_default();
                    let ctx = match w.as_str() {
                        "platform" => Some(Ctx::Platform),
                        "program" => Some(Ctx::Program),
                        _ => None,
                    };
                    match (ctx, self.brace(a, b, 0)) {
                        (Some(ctx), Some(br)) => {
                            if let Some(it) = self.container_item(ctx, a, b, br) {
                                out.push(it);
                            }
                        }
                        _ => self.leaf_error(&e, a, b),
                    }
                }
            }
        }
        out
    }

    /// Parse `rule` over `[a, b)`, then build with `f` from the rule's one inner pair.
    fn parse_with<T>(
        &mut self,
        rule: Rule,
        a: usize,
        b: usize,
        f: impl FnOnce(&mut Builder<'_>, Pair<'_, Rule>) -> Option<T>,
    ) -> Result<Option<T>, pest::error::Error<Rule>> {
        let src = self.src;
        let text = src.get(a..b).unwrap_or("");
        let mut pairs = MblParser::parse(rule, text)?;
        let inner = pairs.next().and_then(|p| p.into_inner().next());
        let mut bl = Builder::new(self.file, a, &mut *self.next_id);
        let r = inner.and_then(|p| f(&mut bl, p));
        self.diags.append(&mut bl.diags);
        Ok(r)
    }

    fn container_item(
        &mut self,
        ctx: Ctx,
        a: usize,
        b: usize,
        br: (usize, usize, usize),
    ) -> Option<Item> {
        let (open, close, after) = br;
        let span = Span::new(self.file, a, after);
        self.trailing(after, b, "item");
        if ctx == Ctx::Platform {
            let head = self.parse_with(Rule::platform_head_only, a, open, |bl, p| {
                Some(bl.platform_head(p))
            });
            let members = self.platform_members(open + 1, close, 1);
            match head {
                Ok(Some(name)) => Some(Item::Platform(Platform {
                    name,
                    members,
                    span,
                })),
                Ok(None) => None,
                Err(e) => {
                    self.leaf_error(&e, a, open);
                    None
                }
            }
        } else {
            let head = self.parse_with(Rule::program_head_only, a, open, |bl, p| {
                Some(bl.program_head(p))
            });
            let members = self.program_members(open + 1, close, 1);
            match head {
                Ok(Some((name, platform))) => Some(Item::Program(Program {
                    name,
                    platform,
                    members,
                    span,
                })),
                Ok(None) => None,
                Err(e) => {
                    self.leaf_error(&e, a, open);
                    None
                }
            }
        }
    }

    fn platform_members(&mut self, lo: usize, hi: usize, depth: usize) -> Vec<PlatformMember> {
        let mut out = Vec::new();
        for (a, b) in self.pieces(Ctx::Platform, lo, hi, depth) {
            match self.parse_with(Rule::platform_member_only, a, b, |bl, p| {
                bl.platform_member(p)
            }) {
                Ok(Some(m)) => out.push(m),
                Ok(None) => {}
                Err(e) => self.leaf_error(&e, a, b),
            }
        }
        out
    }

    fn program_members(&mut self, lo: usize, hi: usize, depth: usize) -> Vec<ProgramMember> {
        let mut out = Vec::new();
        for (a, b) in self.pieces(Ctx::Program, lo, hi, depth) {
            match self.parse_with(Rule::program_member_only, a, b, |bl, p| {
                bl.program_member(p)
            }) {
                Ok(Some(m)) => out.push(m),
                Ok(None) => {}
                Err(e) => {
                    let is_state = self
                        .level(a, b, depth)
                        .iter()
                        .take(2)
                        .any(|&k| self.text(&self.lexed.toks[k]) == "state");
                    match self.brace(a, b, depth) {
                        Some(br) if is_state => {
                            if let Some(s) = self.recover_state(a, b, depth, br) {
                                out.push(ProgramMember::State(s));
                            }
                        }
                        _ => self.leaf_error(&e, a, b),
                    }
                }
            }
        }
        out
    }

    fn recover_state(
        &mut self,
        a: usize,
        b: usize,
        depth: usize,
        br: (usize, usize, usize),
    ) -> Option<StateDecl> {
        let (open, close, after) = br;
        self.trailing(after, b, "state");
        let head = self.parse_with(Rule::state_head_only, a, open, |bl, p| {
            Some(bl.state_head(p))
        });
        let mut behaviors = Vec::new();
        for (pa, pb) in self.pieces(Ctx::State, open + 1, close, depth + 1) {
            match self.parse_with(Rule::behavior_only, pa, pb, |bl, p| Some(bl.behavior(p))) {
                Ok(Some(bh)) => behaviors.push(bh),
                Ok(None) => {}
                Err(e) => match self.brace(pa, pb, depth + 1) {
                    Some(bbr) => {
                        if let Some(bh) = self.recover_behavior(pa, pb, depth + 1, bbr) {
                            behaviors.push(bh);
                        }
                    }
                    None => self.leaf_error(&e, pa, pb),
                },
            }
        }
        match head {
            Ok(Some((initial, name))) => Some(StateDecl {
                name,
                initial,
                behaviors,
                span: Span::new(self.file, a, after),
            }),
            Ok(None) => None,
            Err(e) => {
                self.leaf_error(&e, a, open);
                None
            }
        }
    }

    fn recover_behavior(
        &mut self,
        a: usize,
        b: usize,
        depth: usize,
        br: (usize, usize, usize),
    ) -> Option<Behavior> {
        let (open, close, after) = br;
        self.trailing(after, b, "behavior");
        let head = self.parse_with(Rule::behavior_head_only, a, open, |bl, p| {
            Some(bl.behavior_head(p))
        });
        let mut stmts = Vec::new();
        for (sa, sb) in self.pieces(Ctx::Block, open + 1, close, depth + 1) {
            match self.parse_with(Rule::stmt_only, sa, sb, |bl, p| bl.stmt(p)) {
                Ok(Some(s)) => stmts.push(s),
                Ok(None) => {}
                Err(e) => self.leaf_error(&e, sa, sb),
            }
        }
        let body = Block {
            stmts,
            span: Span::new(self.file, open, after),
        };
        match head {
            Ok(Some(h)) => Some(assemble_behavior(h, body)),
            Ok(None) => None,
            Err(e) => {
                self.leaf_error(&e, a, open);
                None
            }
        }
    }
}
