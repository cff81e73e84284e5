//! Positions: the one place that converts between the compiler's byte offsets and LSP's
//! line/UTF-16-column positions, and applies the client's incremental edits to a text.

use lsp_types::{Position, Range, TextDocumentContentChangeEvent};

/// Line starts of one text, for offset ↔ position conversion.
#[derive(Clone, Debug)]
pub struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    pub fn new(text: &str) -> LineIndex {
        let mut starts = vec![0];
        starts.extend(
            text.bytes()
                .enumerate()
                .filter(|(_, b)| *b == b'\n')
                .map(|(i, _)| i + 1),
        );
        LineIndex { starts }
    }

    /// The position of byte `offset` (clamped to the text, and back to a character boundary).
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = match self.starts.binary_search(&offset) {
            Ok(l) => l,
            Err(l) => l.saturating_sub(1),
        };
        let start = self.starts.get(line).copied().unwrap_or(0);
        let col: usize = text
            .get(start..offset)
            .map_or(0, |s| s.chars().map(char::len_utf16).sum());
        Position::new(line as u32, col as u32)
    }

    /// The byte offset of a position; a line past the end is the end of the text, a column
    /// past the end of its line is the line's end (as the protocol asks).
    pub fn offset(&self, text: &str, pos: Position) -> usize {
        let Some(&start) = self.starts.get(pos.line as usize) else {
            return text.len();
        };
        let end = self
            .starts
            .get(pos.line as usize + 1)
            .map_or(text.len(), |&n| n.saturating_sub(1));
        let line = text.get(start..end.max(start)).unwrap_or("");
        let mut units = 0usize;
        for (i, c) in line.char_indices() {
            if units >= pos.character as usize {
                return start + i;
            }
            units += c.len_utf16();
        }
        start + line.len()
    }

    pub fn range(&self, text: &str, start: usize, end: usize) -> Range {
        Range::new(self.position(text, start), self.position(text, end))
    }
}

/// Apply the client's changes in order (a change without a range replaces the whole text).
pub fn apply_changes(text: &mut String, changes: Vec<TextDocumentContentChangeEvent>) {
    for ch in changes {
        match ch.range {
            None => *text = ch.text,
            Some(r) => {
                let idx = LineIndex::new(text);
                let a = idx.offset(text, r.start);
                let b = idx.offset(text, r.end).max(a);
                text.replace_range(a..b, &ch.text);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_columns_round_trip() {
        let t = "ab\nπ𝕏c\n";
        let idx = LineIndex::new(t);
        let off = t.find('c').unwrap_or(0);
        let p = idx.position(t, off);
        assert_eq!(p, Position::new(1, 3));
        assert_eq!(idx.offset(t, p), off);
        assert_eq!(idx.offset(t, Position::new(9, 0)), t.len());
        assert_eq!(idx.offset(t, Position::new(0, 99)), 2);
    }

    #[test]
    fn incremental_changes_apply_in_order() {
        let mut t = "let x = 1\n".to_string();
        let change = |l1, c1, l2, c2, s: &str| TextDocumentContentChangeEvent {
            range: Some(Range::new(Position::new(l1, c1), Position::new(l2, c2))),
            range_length: None,
            text: s.to_string(),
        };
        apply_changes(
            &mut t,
            vec![change(0, 8, 0, 9, "22"), change(0, 4, 0, 5, "y")],
        );
        assert_eq!(t, "let y = 22\n");
    }
}
