//! Applying the diagnostics' suggestions to source text: the edit arithmetic `check --fix`
//! and the language server's code actions share. Knows nothing of what an edit means; a
//! diagnostic's builder decides its [`Applicability`].

use crate::diag::{Applicability, Diagnostic, Suggestion};
use crate::pipeline::compile_str;
use crate::source::FileId;

/// Most rounds of check-then-apply in [`fix_source`]: a fix can uncover another (a renamed
/// name then has a unit error), but every round must apply something, so this only bounds a
/// pathological ping-pong.
pub const MAX_FIX_ROUNDS: usize = 8;

/// Replace each `(start..end, text)` of `edits` in `src`. Edits are applied in order of
/// position; one that overlaps an earlier one, falls outside the text or splits a character
/// is skipped (as rustfix does), so the result never interleaves two edits. So is a second
/// edit at the point where an insertion was made or that is one: two diagnostics of one
/// cause suggest the same declaration, and two `preserves` clauses inserted at one place
/// would be a repeated clause; the next round of [`fix_source`] sees what is still needed.
/// Returns the new text and how many edits were applied.
pub fn apply_edits(src: &str, edits: &[(std::ops::Range<usize>, &str)]) -> (String, usize) {
    let mut sorted: Vec<&(std::ops::Range<usize>, &str)> = edits.iter().collect();
    sorted.sort_by_key(|(r, _)| (r.start, r.end));
    let mut out = String::with_capacity(src.len());
    let mut at = 0usize;
    let mut applied = 0usize;
    let mut prev: Option<&std::ops::Range<usize>> = None;
    for (r, text) in sorted {
        let ok = r.start >= at
            && r.start <= r.end
            && r.end <= src.len()
            && src.is_char_boundary(r.start)
            && src.is_char_boundary(r.end);
        let touches_insertion =
            prev.is_some_and(|p| r.start == p.end && (p.is_empty() || r.is_empty()));
        if !ok || touches_insertion {
            continue;
        }
        prev = Some(r);
        out.push_str(&src[at..r.start]);
        out.push_str(text);
        at = r.end;
        applied += 1;
    }
    out.push_str(&src[at..]);
    (out, applied)
}

/// The machine-applicable suggestions of `diags` that edit `file`.
pub fn machine_applicable(diags: &[Diagnostic], file: FileId) -> Vec<&Suggestion> {
    diags
        .iter()
        .flat_map(|d| d.suggestions.iter())
        .filter(|s| s.applicability == Applicability::MachineApplicable && s.span.file == file)
        .collect()
}

/// What [`fix_source`] did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fixed {
    pub text: String,
    /// Edits applied over all rounds.
    pub applied: usize,
}

/// Check `src` (named `name`, imports relative to it), apply every machine-applicable
/// suggestion into the root file, and repeat until none is left (at most
/// [`MAX_FIX_ROUNDS`]), so running it again on its output changes nothing.
pub fn fix_source(name: &str, src: &str, overrides: &[String]) -> Fixed {
    let mut text = src.to_string();
    let mut applied = 0usize;
    for _ in 0..MAX_FIX_ROUNDS {
        let c = compile_str(name, &text, overrides);
        // The root file is the first one loaded.
        let edits: Vec<(std::ops::Range<usize>, &str)> =
            machine_applicable(&c.diagnostics, FileId(0))
                .into_iter()
                .map(|s| (s.span.range(), s.replacement.as_str()))
                .collect();
        let (next, n) = apply_edits(&text, &edits);
        if n == 0 || next == text {
            break;
        }
        applied += n;
        text = next;
    }
    Fixed { text, applied }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_apply_in_order_and_overlaps_are_skipped() {
        let (s, n) = apply_edits("a = b", &[(2..3, "=="), (0..1, "x"), (2..4, "?")]);
        assert_eq!((s.as_str(), n), ("x == b", 2));
        let (s, n) = apply_edits("é", &[(1..2, "x"), (5..6, "y")]);
        assert_eq!((s.as_str(), n), ("é", 0));
        let (s, n) = apply_edits("ab", &[(1..1, "-")]);
        assert_eq!((s.as_str(), n), ("a-b", 1));
        // Two insertions at one point: the first only (the next round decides the second).
        let (s, n) = apply_edits("ab", &[(1..1, "-"), (1..1, "-"), (1..1, "+")]);
        assert_eq!((s.as_str(), n), ("a-b", 1));
        // Adjacent replacements both apply.
        let (s, n) = apply_edits("abc", &[(0..1, "x"), (1..2, "y")]);
        assert_eq!((s.as_str(), n), ("xyc", 2));
    }
}
