//! Locating scenario errors: a byte offset into the TOML as a 1-based line and column and as
//! a dotted key path, serde's messages turned into hints, and the parsed text ([`Src`]) that
//! builds located [`ScenarioError`]s.

use super::super::units::{parse_quantity, Dim, UnitError};
use super::raw::{Pair, RawScenario, Q};
use super::ScenarioError;

/// A parsed TOML text with its name, for locating errors.
pub(super) struct Src<'a> {
    pub(super) name: &'a str,
    pub(super) text: &'a str,
    pub(super) raw: RawScenario,
}

pub(super) fn line_col(text: &str, offset: usize) -> (u32, u32) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before, |i| &before[i + 1..])
        .chars()
        .count()
        + 1;
    (
        u32::try_from(line).unwrap_or(u32::MAX),
        u32::try_from(col).unwrap_or(u32::MAX),
    )
}

/// The dotted key path at a byte offset: the enclosing `[table]` header, the first key of the
/// offset's line and, inside an inline table, the nearest key before the offset. Best effort
/// (used for errors the TOML crate reports by span only).
fn key_path_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let mut header = String::new();
    let mut line_start = 0;
    for (i, line) in text.split_inclusive('\n').scan(0usize, |pos, l| {
        let start = *pos;
        *pos += l.len();
        Some((start, l))
    }) {
        if i > offset {
            break;
        }
        line_start = i;
        let t = line.trim();
        if t.starts_with('[') {
            header = t
                .trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .to_string();
        }
    }
    let line_end = text[line_start..]
        .find('\n')
        .map_or(text.len(), |e| line_start + e);
    let line = &text[line_start..line_end];
    if line.trim_start().starts_with('[') {
        return header;
    }
    let upto = &line[..(offset - line_start).min(line.len())];
    let is_key = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    let word_at_offset: String = line[upto.len()..]
        .chars()
        .take_while(|&c| is_key(c))
        .collect();
    let mut keys: Vec<String> = Vec::new();
    // Keys are the words directly followed by '='.
    let mut rest = upto;
    while let Some(eq) = rest.find('=') {
        let k: String = rest[..eq]
            .trim_end()
            .chars()
            .rev()
            .take_while(|&c| is_key(c))
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        if !k.is_empty() {
            keys.push(k);
        }
        rest = &rest[eq + 1..];
    }
    let mut path: Vec<String> = Vec::new();
    if !header.is_empty() {
        path.push(header);
    }
    match keys.len() {
        0 => {
            if !word_at_offset.is_empty() {
                path.push(word_at_offset);
            }
        }
        1 => {
            path.push(keys[0].clone());
            // The offset sits on a nested key not yet followed by '=' in `upto`.
            if line[upto.len()..]
                .trim_start_matches(is_key)
                .trim_start()
                .starts_with('=')
                && !word_at_offset.is_empty()
                && word_at_offset != keys[0]
            {
                path.push(word_at_offset);
            }
        }
        _ => {
            path.push(keys[0].clone());
            let inner = if line[upto.len()..]
                .trim_start_matches(is_key)
                .trim_start()
                .starts_with('=')
                && !word_at_offset.is_empty()
            {
                word_at_offset
            } else {
                keys[keys.len() - 1].clone()
            };
            path.push(inner);
        }
    }
    path.join(".")
}

fn hint_for_serde(message: &str) -> Option<String> {
    if message.contains("unknown field") {
        if let Some(i) = message.find("expected one of") {
            return Some(message[i..].to_string());
        }
        if let Some(i) = message.find("expected") {
            return Some(message[i..].to_string());
        }
        Some("remove the key; docs/spec.md lists every key".into())
    } else if message.contains("expected a string") {
        Some("write quantities as strings with a unit, e.g. \"0.7m\", \"5s\", \"90deg\"".into())
    } else if message.contains("invalid length") || message.contains("expected an array") {
        Some("write a position as [\"x\", \"y\"] with units, e.g. [\"1.5m\", \"0m\"]".into())
    } else if message.contains("invalid type") {
        Some("see docs/spec.md for the key's type".into())
    } else {
        None
    }
}

pub(super) fn parse_raw<'a>(name: &'a str, text: &'a str) -> Result<Src<'a>, ScenarioError> {
    match toml::from_str::<RawScenario>(text) {
        Ok(raw) => Ok(Src { name, text, raw }),
        Err(e) => {
            let message = e.message().trim().to_string();
            let (line, column, key) = match e.span() {
                Some(span) => {
                    let (l, c) = line_col(text, span.start);
                    (Some(l), Some(c), key_path_at(text, span.start))
                }
                None => (None, None, String::new()),
            };
            let hint = hint_for_serde(&message);
            let message = match message.find(", expected") {
                Some(i) if message.contains("unknown field") => message[..i].to_string(),
                _ => message,
            };
            Err(ScenarioError {
                file: name.to_string(),
                message,
                line,
                column,
                key,
                hint,
            })
        }
    }
}

impl Src<'_> {
    pub(super) fn error(
        &self,
        span: std::ops::Range<usize>,
        key: &str,
        message: String,
        hint: Option<String>,
    ) -> ScenarioError {
        let (l, c) = line_col(self.text, span.start);
        ScenarioError {
            file: self.name.to_string(),
            message,
            line: Some(l),
            column: Some(c),
            key: key.to_string(),
            hint,
        }
    }

    pub(super) fn quantity(&self, q: &Q, key: &str, dim: Dim) -> Result<f64, ScenarioError> {
        parse_quantity(q.get_ref(), dim).map_err(|e| {
            let hint = match &e {
                UnitError::UnknownUnit(_) | UnitError::MissingUnit => Some(dim.hint()),
                _ => Some(format!("write a {} like {}", dim.name(), dim.example())),
            };
            self.error(q.span(), key, e.to_string(), hint)
        })
    }

    pub(super) fn pair(&self, p: &Pair, key: &str) -> Result<(f64, f64), ScenarioError> {
        let [x, y] = p.get_ref().as_slice() else {
            return Err(self.error(
                p.span(),
                key,
                format!("a position has 2 coordinates, got {}", p.get_ref().len()),
                Some("write [\"x\", \"y\"] with units, e.g. [\"1.5m\", \"0m\"]".into()),
            ));
        };
        Ok((
            self.quantity(x, key, Dim::Length)?,
            self.quantity(y, key, Dim::Length)?,
        ))
    }
}

/// A key missing from the `index`-th entry (at `span`) of an array of tables.
pub(super) fn missing_in(
    src: &Src,
    array: &str,
    index: usize,
    key: &str,
    span: std::ops::Range<usize>,
) -> ScenarioError {
    src.error(
        span,
        &format!("{array}[{index}].{key}"),
        "missing key".into(),
        Some("docs/spec.md lists every key".into()),
    )
}

/// Where `section.key` is written in a text (for cross-key errors), if it is.
pub(super) fn find_key_line(text: &str, key: &str) -> Option<(u32, u32)> {
    let (sec, k) = key.split_once('.')?;
    let mut in_sec = false;
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim();
        if t.starts_with('[') {
            in_sec = t.trim_matches(|c| c == '[' || c == ']').trim() == sec;
        } else if in_sec {
            if let Some(rest) = t.strip_prefix(k) {
                if rest.trim_start().starts_with('=') {
                    let col = line.len() - line.trim_start().len();
                    return Some(line_col(text, offset + col));
                }
            }
        }
        offset += line.len();
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_path_of_inline_and_plain_keys() {
        let text = "[arena]\nwidth = 8\nobstacles = [ { center = [\"1m\", \"1m\"], sise = 1 } ]\n";
        let w = text.find("8").unwrap_or(0);
        assert_eq!(key_path_at(text, w), "arena.width");
        let s = text.find("sise").unwrap_or(0);
        assert_eq!(key_path_at(text, s), "arena.obstacles.sise");
        let h = text.find("arena").unwrap_or(0);
        assert_eq!(key_path_at(text, h), "arena");
    }

    #[test]
    fn line_col_is_one_based() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }
}
