//! `mindartc explain CODE`: one page per diagnostic code, each with a failing and a fixed
//! example. Pages are the files `lang/explain/CODE.md`, embedded at build time.

include!(concat!(env!("OUT_DIR"), "/explain_table.rs"));

/// The page for a code (case-insensitive), if there is one.
pub fn page(code: &str) -> Option<&'static str> {
    let code = code.trim().to_ascii_uppercase();
    PAGES.iter().find(|(c, _)| *c == code).map(|(_, p)| *p)
}

/// Every code that has a page, sorted.
pub fn codes() -> impl Iterator<Item = &'static str> {
    PAGES.iter().map(|(c, _)| *c)
}
