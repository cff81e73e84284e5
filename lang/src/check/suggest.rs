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

/// The closest candidate within a third of the name's length (at least one edit), ties broken
/// by the candidates' order so the suggestion is stable.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        let d = edit_distance(name, c);
        let case_only = c.eq_ignore_ascii_case(name);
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
}
