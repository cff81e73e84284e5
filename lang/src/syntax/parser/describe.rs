//! Turning a pest error into an E01xx diagnostic: what was expected (each grammar rule named
//! in words by [`describe`], an exhaustive match so a new rule must be named), what was found,
//! and a hint.

use super::{is_keyword, Rule};
use crate::diag::{Applicability, Code, Diagnostic};
use crate::source::{FileId, Span};
use crate::syntax::lexer::{Lexed, Tok, TokKind};

fn describe(r: Rule) -> Option<&'static str> {
    use Rule::*;
    // Exhaustive on purpose: a rule added to `mbl.pest` must be named here (or said to have no
    // name of its own) before the parser compiles.
    Some(match r {
        ident | word | named_type | ident_list => "a name",
        expr | and_expr | cmp_expr | add_expr | mul_expr | unary | postfix | number | name
        | paren_or_tuple | color | kw_true | kw_false | kw_none | op_unary | kw_not | neg
        | digits => "an expression",
        op_or | op_and | op_cmp | op_add | op_mul | kw_or | kw_and => "an operator",
        method_suffix | field_suffix => "`.`",
        type_expr | option_type | stack_type | kw_option | kw_stack => "a type",
        capacity => "a stack capacity (a whole number)",
        priority => "a priority number",
        string => "a string",
        let_stmt | if_let | if_stmt | loop_stmt | repeat_stmt | lock_stmt | goto_stmt
        | wait_until | wait_stmt | assign | expr_stmt | kw_let | kw_if | kw_loop | kw_repeat
        | kw_lock | kw_goto | kw_wait => "a statement",
        trigger | when_trigger | every_trigger | after_trigger | kw_always | kw_when | kw_every
        | kw_after => "a trigger (`when`, `every`, `after` or `always`)",
        deadline | kw_deadline => "`deadline`",
        preserves | kw_preserves => "`preserves`",
        sensor | actuator | device | param | op | kw_sensor | kw_actuator | kw_device
        | kw_param | kw_op => "a member",
        var | resource | state | state_head | kw_var | kw_resource | kw_state | kw_initial => {
            "a member"
        }
        behavior | behavior_head | kw_behavior => "a behavior",
        import | platform | program | platform_head | program_head | kw_import | kw_platform
        | kw_program => "an item (`import`, `platform` or `program`)",
        protocol | kw_inherit | kw_ceiling => "a lock protocol (`none`, `inherit` or `ceiling`)",
        kw_on => "`on`",
        kw_priority => "`priority`",
        kw_stateful => "`stateful`",
        kw_restore => "`restore`",
        kw_uses => "`uses`",
        kw_takes => "`takes`",
        kw_atomic => "`atomic`",
        kw_else => "`else`",
        kw_until => "`until`",
        kw_for => "`for`",
        op_ret => "`->`",
        op_uses => "`uses`",
        op_takes => "`takes`",
        block => "`{`",
        formals | args => "`(`",
        formal => "a parameter",
        assign_op => "`=`",
        // Parts of a token or of a rule named above, and the entry rules: never the thing a
        // message should ask for.
        keyword | fraction | suffix | string_inner | else_part | file | EOI | expr_only
        | item_only | platform_head_only | program_head_only | platform_member_only
        | program_member_only | state_head_only | behavior_only | behavior_head_only
        | stmt_only => return None,
        // Silent rules (`_{ }`) never reach an error; pest still gives them a variant.
        WHITESPACE | COMMENT | ident_start | ident_char | item | platform_member
        | program_member | clause | stmt | primary => return None,
    })
}

/// The token at or after byte `pos`, and how to name it in a message.
fn found_at(lexed: &Lexed, src: &str, file: FileId, pos: usize) -> (Span, String, Option<String>) {
    let tok: Option<&Tok> = lexed.toks.iter().find(|t| t.end > pos);
    match tok {
        None => (
            Span::new(file, src.len(), src.len()),
            "end of file".to_string(),
            None,
        ),
        Some(t) => {
            let text = src.get(t.start..t.end).unwrap_or("");
            let shown: String = text.chars().take(24).collect();
            let desc = match t.kind {
                TokKind::Word if is_keyword(text) => format!("keyword `{shown}`"),
                TokKind::Str => "a string".to_string(),
                _ => format!("`{shown}`"),
            };
            let kw = (t.kind == TokKind::Word && is_keyword(text)).then(|| text.to_string());
            (Span::new(file, t.start, t.end), desc, kw)
        }
    }
}

/// The last token that ends at or before `pos`.
fn token_before<'l>(lexed: &'l Lexed, src: &'l str, pos: usize) -> Option<&'l str> {
    lexed
        .toks
        .iter()
        .rev()
        .find(|t| t.end <= pos)
        .and_then(|t| src.get(t.start..t.end))
}

pub(super) fn error_diag(
    e: &pest::error::Error<Rule>,
    src: &str,
    file: FileId,
    lexed: &Lexed,
    base: usize,
) -> Diagnostic {
    let pos = base
        + match e.location {
            pest::error::InputLocation::Pos(p) => p,
            pest::error::InputLocation::Span((s, _)) => s,
        };
    let mut expected: Vec<String> = Vec::new();
    let mut push = |s: String| {
        if !expected.contains(&s) {
            expected.push(s);
        }
    };
    let mut at_loc: Vec<String> = Vec::new();
    if let pest::error::ErrorVariant::ParsingError { positives, .. } = &e.variant {
        for r in positives {
            if let Some(d) = describe(*r) {
                if !at_loc.iter().any(|x| x == d) {
                    at_loc.push(d.to_string());
                }
            }
        }
    }
    // Checks that only make sense where pest's rule attempts stopped.
    {
        let (span, found, found_kw) = found_at(lexed, src, file, pos);
        let only = |s: &str| at_loc.len() == 1 && at_loc[0] == s;
        if only("a priority number") {
            return Diagnostic::error(
                Code::E0101,
                "expected a priority number after `priority`",
                span,
                format!("found {found}"),
            )
            .with_help("write a whole number, as in `priority 3`; the higher number wins");
        }
        if let Some(kw) = found_kw {
            if only("a name") {
                return Diagnostic::error(
                    Code::E0104,
                    format!("`{kw}` is a reserved word and cannot be used as a name"),
                    span,
                    "reserved word",
                )
                .with_help(format!("choose another name, such as `{kw}_` or `my_{kw}`"));
            }
        }
    }
    let attempts = e.parse_attempts();
    let loc = pos;
    let att_pos = attempts.as_ref().map(|a| base + a.max_position);
    let pos = att_pos.map_or(loc, |p| p.max(loc));
    if loc == pos {
        for d in at_loc {
            push(d);
        }
    }
    if let Some(att) = attempts.filter(|_| att_pos == Some(pos)) {
        for cs in att.call_stacks() {
            // A rule that stands for a whole construct says less than the token it was
            // missing; a bare token is listed below.
            if let Some(&r) = cs.deepest.get_rule() {
                if let Some(d) = describe(r) {
                    if loc == pos
                        || !matches!(d, "a member" | "a statement" | "a behavior")
                            && !d.starts_with("an item")
                    {
                        push(d.to_string());
                    }
                }
            }
        }
        for t in att.expected_tokens() {
            let token = t.to_string();
            let trimmed = token.trim();
            let skip = trimmed.is_empty()
                || trimmed == "BUILTIN_RULE"
                || (trimmed.len() == 4 && trimmed.contains(".."))
                || trimmed.starts_with("//")
                || trimmed.starts_with("/*")
                || trimmed == ".."
                || trimmed == "\""
                || trimmed == "_"
                || trimmed.chars().all(|c| c.is_ascii_alphabetic());
            if !skip {
                push(format!("`{trimmed}`"));
            }
        }
    }
    // The tokens an expression may start with are already said by "an expression".
    if expected.iter().any(|s| s == "an expression") {
        expected.retain(|s| !matches!(s.as_str(), "`#`" | "`(`" | "`-`"));
    }
    if expected.iter().any(|s| s.starts_with("a lock protocol")) {
        expected.retain(|s| s != "an expression");
    }
    // Operators are always possible after an operand; name them only when nothing else fits.
    if expected.len() > 1 {
        expected.retain(|s| s != "an operator" && s != "`.`");
    }
    let (span, found, _) = found_at(lexed, src, file, pos);
    let before = token_before(lexed, src, pos).unwrap_or("");
    let message = match expected.len() {
        0 => format!("unexpected {found}"),
        _ => format!("expected {}, found {found}", join_or(&expected)),
    };
    let label = if expected.is_empty() {
        "unexpected here".to_string()
    } else {
        format!("expected {}", join_or(&expected))
    };
    let here = src.get(span.range()).unwrap_or("");
    if here == "=" && expected.iter().any(|s| s == "`==`") {
        // `when x = 3`, `if x = 3`: an assignment where only an expression can continue.
        return Diagnostic::error(Code::E0101, message, span, label)
            .with_help("to compare, write `==`")
            .with_suggestion(span, "==", Applicability::MachineApplicable);
    }
    let help = if ["<", "<=", ">", ">=", "==", "!="].contains(&here) && expected.is_empty() {
        "comparisons do not chain: write `a < b and b < c`".to_string()
    } else if before == "priority" {
        "write a whole number, as in `priority 3`".to_string()
    } else if expected.iter().any(|s| s == "a member") {
        "each member starts with its keyword, one per line".to_string()
    } else if expected.iter().any(|s| s == "a statement") {
        "a block holds statements, one per line, and ends with `}`".to_string()
    } else if expected.is_empty() {
        "remove it, or put it on a line of its own if it starts a new statement".to_string()
    } else {
        format!("write {} here", expected[0])
    };
    Diagnostic::error(Code::E0101, message, span, label).with_help(help)
}

fn join_or(xs: &[String]) -> String {
    match xs {
        [] => String::new(),
        [a] => a.clone(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}
