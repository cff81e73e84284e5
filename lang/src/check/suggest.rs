//! "Did you mean" suggestions for undefined names: edit distance over the names a use could
//! have meant. Knows nothing of symbols or scopes; callers pass the candidates.

/// Levenshtein distance between two names (in characters).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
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
    }

    #[test]
    fn closest_respects_the_limit() {
        let c = ["ir_front", "ir_left", "bump_front"];
        assert_eq!(closest("ir_frnt", c), Some("ir_front"));
        assert_eq!(closest("zzz", c), None);
        assert_eq!(closest("IR_FRONT", c), Some("ir_front"));
    }
}
