//! Properties of the position arithmetic: any sequence of incremental edits, in UTF-16
//! positions over text with multi-byte characters, gives the text a reference splice of
//! character ranges gives; positions and offsets round-trip; and the analysis of any edited
//! example answers every request without panicking.

use lsp_types::{Position, Range, TextDocumentContentChangeEvent, Uri};
use mindart_lsp::text::{apply_changes, LineIndex};
use proptest::prelude::*;
use std::str::FromStr;

/// The position of char index `c` in `chars`, counted as LSP does (UTF-16 units per line).
fn pos_of(chars: &[char], c: usize) -> Position {
    let (mut line, mut col) = (0u32, 0u32);
    for ch in &chars[..c] {
        if *ch == '\n' {
            line += 1;
            col = 0;
        } else {
            col += ch.len_utf16() as u32;
        }
    }
    Position::new(line, col)
}

fn text_strategy() -> impl Strategy<Value = String> {
    prop::collection::vec(
        prop::sample::select(vec!['a', 'é', '𝕏', '\n', ' ', '{', '}']),
        0..60,
    )
    .prop_map(|v| v.into_iter().collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn incremental_edits_match_a_reference_splice(
        start in text_strategy(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>(), text_strategy()), 1..6),
    ) {
        let mut text = start.clone();
        let mut reference: Vec<char> = start.chars().collect();
        for (a, b, ins) in edits {
            let n = reference.len() + 1;
            let (a, b) = (a.index(n), b.index(n));
            let (a, b) = (a.min(b), a.max(b));
            let change = TextDocumentContentChangeEvent {
                range: Some(Range::new(pos_of(&reference, a), pos_of(&reference, b))),
                range_length: None,
                text: ins.clone(),
            };
            apply_changes(&mut text, vec![change]);
            reference.splice(a..b, ins.chars());
            prop_assert_eq!(&text, &reference.iter().collect::<String>());
        }
    }

    #[test]
    fn positions_round_trip(text in text_strategy(), at in any::<prop::sample::Index>()) {
        let idx = LineIndex::new(&text);
        let bounds: Vec<usize> = text.char_indices().map(|(i, _)| i).chain([text.len()]).collect();
        let off = bounds[at.index(bounds.len())];
        let p = idx.position(&text, off);
        prop_assert_eq!(idx.offset(&text, p), off);
    }

    #[test]
    fn requests_on_an_edited_example_never_panic(
        cut in any::<prop::sample::Index>(),
        len in 0usize..40,
        ins in text_strategy(),
        line in 0u32..120,
        character in 0u32..80,
    ) {
        let src = include_str!("../../examples/forager.mbl");
        let bounds: Vec<usize> = src.char_indices().map(|(i, _)| i).chain([src.len()]).collect();
        let a = bounds[cut.index(bounds.len())];
        let b = bounds.iter().copied().find(|&x| x >= a + len).unwrap_or(src.len());
        let text = format!("{}{}{}", &src[..a], ins, &src[b..]);
        let uri = Uri::from_str("untitled:edited.mbl").unwrap_or_else(|e| panic!("{e}"));
        let s = mindart_lsp::analysis::analyze(uri, 1, text);
        let off = s.offset(Position::new(line, character));
        let _ = s.diagnostics();
        let _ = s.hover(off);
        let _ = s.definition(off);
        let _ = s.references(off, true);
        let _ = s.document_symbols();
        let _ = s.semantic_tokens();
        let _ = s.code_actions(Range::new(Position::new(0, 0), Position::new(999, 0)));
    }
}
