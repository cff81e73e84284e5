//! Rust identifiers for MBL names: snake_case fields and methods, CamelCase types, keywords
//! escaped, collisions resolved. Knows Rust's lexical rules only.

const KEYWORDS: &[&str] = &[
    "as", "async", "await", "box", "break", "const", "continue", "crate", "dyn", "else", "enum",
    "extern", "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "macro", "match",
    "mod", "move", "mut", "pub", "ref", "return", "self", "static", "struct", "super", "trait",
    "true", "try", "type", "typeof", "union", "unsafe", "unsized", "use", "virtual", "where",
    "while", "yield", "abstract", "become", "do", "final", "override", "priv",
];

fn clean(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}

/// `FindTarget` → `find_target`, `ir_front` → `ir_front`; keywords get a trailing `_`.
pub fn snake(name: &str) -> String {
    let name = clean(name);
    let mut out = String::new();
    let chars: Vec<char> = name.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        if c.is_ascii_uppercase() {
            let prev = if i > 0 { Some(chars[i - 1]) } else { None };
            let next_lower = chars.get(i + 1).is_some_and(|n| n.is_ascii_lowercase());
            let boundary = match prev {
                Some(p) => {
                    p.is_ascii_lowercase()
                        || p.is_ascii_digit()
                        || (p.is_ascii_uppercase() && next_lower)
                }
                None => false,
            };
            if boundary && !out.ends_with('_') {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    escape(out)
}

/// `find_target` → `FindTarget`, `FindTarget` → `FindTarget`.
pub fn camel(name: &str) -> String {
    let mut out = String::new();
    let mut up = true;
    for c in clean(name).chars() {
        if c == '_' {
            up = true;
        } else if up {
            out.push(c.to_ascii_uppercase());
            up = false;
        } else {
            out.push(c);
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'X');
    }
    escape(out)
}

fn escape(s: String) -> String {
    if KEYWORDS.contains(&s.as_str()) || s == "Self" {
        format!("{s}_")
    } else {
        s
    }
}

/// Hands out identifiers that are unique within one namespace (a struct, a trait).
#[derive(Default)]
pub struct Namespace {
    used: std::collections::HashSet<String>,
}

impl Namespace {
    pub fn with_reserved(reserved: &[&str]) -> Namespace {
        Namespace {
            used: reserved.iter().map(|s| s.to_string()).collect(),
        }
    }
    /// `base`, or `base_2`, `base_3` ... when taken.
    pub fn fresh(&mut self, base: String) -> String {
        let mut candidate = base.clone();
        let mut n = 2;
        while self.used.contains(&candidate) {
            candidate = format!("{base}_{n}");
            n += 1;
        }
        self.used.insert(candidate.clone());
        candidate
    }
}

/// CamelCase variant names for an enum of `names`, unique within it.
pub fn variants<'a>(names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut ns = Namespace::default();
    names.map(|n| ns.fresh(camel(n))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_and_keywords() {
        assert_eq!(snake("FindTarget"), "find_target");
        assert_eq!(snake("ir_front"), "ir_front");
        assert_eq!(snake("HTTPServer"), "http_server");
        assert_eq!(snake("type"), "type_");
        assert_eq!(camel("find_target"), "FindTarget");
        assert_eq!(camel("FindTarget"), "FindTarget");
        let mut ns = Namespace::with_reserved(&["tick"]);
        assert_eq!(ns.fresh("tick".into()), "tick_2");
        assert_eq!(ns.fresh("a".into()), "a");
        assert_eq!(ns.fresh("a".into()), "a_2");
    }
}
