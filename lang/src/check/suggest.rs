//! "Did you mean" suggestions for undefined names: edit distance over the names a use could
//! have meant. Knows nothing of symbols or scopes; callers pass the candidates.

/// Edit distance between two names (in characters): insertions, deletions, substitutions
/// and transpositions of neighbours (`angel` for `angle` is one edit), each costing one.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let w = b.len() + 1;
    // Three rows: two back (for transpositions), one back, current.
    let mut rows = vec![vec![0usize; w]; 3];
    for (j, cell) in rows[1].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        let (back2, rest) = rows.split_at_mut(1);
        let (back1, cur) = rest.split_at_mut(1);
        let (back2, back1, cur) = (&back2[0], &back1[0], &mut cur[0]);
        cur[0] = i;
        for j in 1..w {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (back1[j - 1] + cost).min(back1[j] + 1).min(cur[j - 1] + 1);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(back2[j - 2] + 1);
            }
            cur[j] = d;
        }
        rows.rotate_left(1);
    }
    rows[1][b.len()]
}

/// Did-you-mean work allowed in one compilation, in edit-distance cells (a name's length times
/// a candidate's) plus one per candidate looked at. Each undefined name searches every name it
/// could have meant, so thousands of typos among thousands of locals (or a few very long
/// names) were quadratic (issue 18); past the budget a use gets the plain help. A few hundred
/// typical typos among thousands of names fit, taking tens of milliseconds.
pub const SUGGEST_BUDGET: u64 = 20_000_000;

/// The closest candidate within a third of the name's length (at least one edit), ties broken
/// by the candidates' order so the suggestion is stable.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    closest_within(name, candidates, &mut SUGGEST_BUDGET.clone())
}

/// [`closest`], spending `budget` (see [`SUGGEST_BUDGET`]); `None` once it runs out, so a
/// suggestion is always the best one and never depends on where the search stopped.
pub fn closest_within<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    budget: &mut u64,
) -> Option<&'a str> {
    let n = name.chars().count();
    let limit = (n / 3).max(1);
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        let cost = 1 + c.len() as u64;
        if *budget < cost {
            *budget = 0;
            return None;
        }
        *budget -= cost;
        if c == name {
            continue;
        }
        let case_only = c.eq_ignore_ascii_case(name);
        // The distance is at least the difference in length: most candidates stop here.
        if !case_only && c.chars().count().abs_diff(n) > limit {
            continue;
        }
        let cells = (n as u64).saturating_mul(c.len() as u64);
        if *budget < cells {
            *budget = 0;
            return None;
        }
        *budget -= cells;
        let d = edit_distance(name, c);
        if d <= limit || case_only {
            let d = if case_only { 0 } else { d };
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, c));
            }
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_counts_edits() {
        assert_eq!(edit_distance("camera", "camera"), 0);
        assert_eq!(edit_distance("camra", "camera"), 1);
        assert_eq!(edit_distance("ir_frnt", "ir_front"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("angel", "angle"), 1);
        assert_eq!(edit_distance("abc", ""), 3);
    }

    #[test]
    fn closest_respects_the_limit() {
        let c = ["ir_front", "ir_left", "bump_front"];
        assert_eq!(closest("ir_frnt", c), Some("ir_front"));
        assert_eq!(closest("zzz", c), None);
        assert_eq!(closest("IR_FRONT", c), Some("ir_front"));
    }

    #[test]
    fn an_exhausted_budget_gives_no_suggestion_rather_than_a_worse_one() {
        let c = ["ir_left", "ir_front"];
        let mut budget = 40;
        assert_eq!(closest_within("ir_frnt", c, &mut budget), None);
        assert_eq!(budget, 0);
        let mut budget = SUGGEST_BUDGET;
        assert_eq!(closest_within("ir_frnt", c, &mut budget), Some("ir_front"));
        assert!(budget < SUGGEST_BUDGET);
    }
}
