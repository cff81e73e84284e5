//! The documents agree with the code: every rule id the sources cite (`D-3`, `H-block`,
//! `D-sim-2`, ...) is defined in `docs/spec.md`; the spec's grammar appendix is `mbl.pest`
//! verbatim; and no source or document points at a design document or a spec file that is
//! not in the repository.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn files(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let rd = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, exts, out);
        } else if p.extension().is_some_and(|x| exts.iter().any(|e| x == *e)) {
            out.push(p);
        }
    }
}

/// The families of rule ids in `docs/spec.md`.
const FAMILIES: &[&str] = &["S", "T", "W", "H", "D", "F", "V", "TEAM", "EXP", "CLI"];

/// The rule ids a text cites: a family, `-`, then lower-case words or numbers joined by `-`
/// (`D-3`, `H-block-start`, `D-sim-3a`).
fn cited(text: &str) -> BTreeSet<String> {
    let b = text.as_bytes();
    let mut out = BTreeSet::new();
    for fam in FAMILIES {
        let mut from = 0;
        while let Some(k) = text[from..].find(&format!("{fam}-")) {
            let at = from + k;
            from = at + fam.len() + 1;
            if at > 0
                && (b[at - 1].is_ascii_alphanumeric() || b[at - 1] == b'_' || b[at - 1] == b'-')
            {
                continue;
            }
            let mut end = from;
            while end < b.len()
                && (b[end].is_ascii_lowercase()
                    || b[end].is_ascii_digit()
                    || (b[end] == b'-'
                        && b.get(end + 1)
                            .is_some_and(|c| c.is_ascii_lowercase() || c.is_ascii_digit())))
            {
                end += 1;
            }
            if end == from || (end < b.len() && (b[end].is_ascii_uppercase() || b[end] == b'_')) {
                continue;
            }
            let id = &text[at..end];
            // `D-n`, `D-sim-n`: a family of rules, not one rule.
            if !id.ends_with("-n") {
                out.insert(id.to_string());
            }
        }
    }
    out
}

/// The rule ids `docs/spec.md` defines: each opens a bold run, `**D-3 (ready).**`,
/// `**H-resume:**`.
fn defined(spec: &str) -> BTreeSet<String> {
    spec.split("**")
        .skip(1)
        .step_by(2)
        .filter_map(|bold| {
            cited(bold)
                .into_iter()
                .find(|id| bold.starts_with(id.as_str()))
        })
        .collect()
}

#[test]
fn every_cited_rule_is_defined_in_the_spec() {
    let root = repo();
    let spec = read(&root.join("docs/spec.md"));
    let defs = defined(&spec);
    assert!(defs.contains("D-3") && defs.contains("H-block") && defs.contains("D-sim-2"));
    let mut missing = Vec::new();
    for dir in ["lang/src", "runtime/src", "src"] {
        let mut fs = Vec::new();
        files(&root.join(dir), &["rs", "pest", "in"], &mut fs);
        for f in fs {
            for id in cited(&read(&f)) {
                if !defs.contains(&id) {
                    missing.push(format!("{}: {id}", f.display()));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "rule ids cited but not defined in docs/spec.md:\n{}",
        missing.join("\n")
    );
}

/// The spec quotes the grammar whole: its appendix's `pest` block is `mbl.pest`.
#[test]
fn the_spec_grammar_appendix_is_mbl_pest() {
    let root = repo();
    let spec = read(&root.join("docs/spec.md"));
    let grammar = read(&root.join("lang/src/syntax/mbl.pest"));
    let appendix = spec
        .split("## Appendix. The grammar")
        .nth(1)
        .and_then(|a| a.split("```pest\n").nth(1))
        .and_then(|b| b.split("\n```").next())
        .unwrap_or_else(|| panic!("docs/spec.md has no ```pest block in its grammar appendix"));
    assert!(
        appendix.trim_end() == grammar.trim_end(),
        "docs/spec.md's grammar appendix differs from lang/src/syntax/mbl.pest; copy the file in"
    );
}

/// No source or document refers to a design document outside the repository, or to spec
/// files other than `docs/spec.md`.
#[test]
fn no_dangling_document_references() {
    let root = repo();
    let mut fs = Vec::new();
    for dir in [
        "lang/src",
        "lang/tests",
        "runtime",
        "src",
        "docs",
        "firmware-tests",
        "lsp/src",
    ] {
        files(
            &root.join(dir),
            &["rs", "md", "pest", "in", "toml"],
            &mut fs,
        );
    }
    let here = Path::new(file!())
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let mut bad = Vec::new();
    for f in fs {
        if f.components().any(|c| c.as_os_str() == "target") || f.ends_with(&here) {
            continue;
        }
        let text = read(&f);
        for needle in ["DESIGN §", "docs/spec/"] {
            if text.contains(needle) {
                bad.push(format!("{}: `{needle}`", f.display()));
            }
        }
    }
    assert!(bad.is_empty(), "dangling references:\n{}", bad.join("\n"));
}
