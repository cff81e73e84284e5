//! The diagnostic-code registry ([`Code::ALL`]) against everything that names a code: each code
//! has its explain page, whose failing example gives the code at the code's stage (and not at
//! an earlier one) and whose fixed example compiles without errors and without the code; the
//! code strings in the sources are exactly the registry; and `examples/hazards/*` give the
//! same codes as the pages they illustrate.

use mindart_lang::codes::{Code, Stage};
use mindart_lang::diag::Diagnostic;
use mindart_lang::source::FileId;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// One example of a page: its files (one, or several marked `// NAME.mbl`) and the `--set`
/// overrides its `// mindartc ... --set k=v` line gives.
struct Example {
    files: Vec<(String, String)>,
    overrides: Vec<String>,
}

fn examples(page: &str) -> Vec<Example> {
    page.split("```mbl\n")
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .map(example)
        .collect()
}

fn example(block: &str) -> Example {
    let mut files: Vec<(String, String)> = Vec::new();
    let mut overrides = Vec::new();
    for line in block.lines() {
        let t = line.trim();
        if let Some(name) = t
            .strip_prefix("// ")
            .filter(|n| n.ends_with(".mbl") && !n.contains(' '))
        {
            files.push((name.to_string(), String::new()));
            continue;
        }
        if t.starts_with("// mindartc ") {
            let words: Vec<&str> = t.split_whitespace().collect();
            for w in words.windows(2) {
                if w[0] == "--set" {
                    overrides.push(w[1].to_string());
                }
            }
        }
        if files.is_empty() {
            files.push(("page.mbl".to_string(), String::new()));
        }
        if let Some((_, text)) = files.last_mut() {
            text.push_str(line);
            text.push('\n');
        }
    }
    Example { files, overrides }
}

fn indent(text: &str, by: usize) -> String {
    text.lines().map(|l| format!("{:by$}{l}\n", "")).collect()
}

/// The contexts a page's fragment may be written for: a whole file, the head of a file (its
/// imports), a state's behaviors, a behavior's statements.
fn contexts() -> [fn(&str) -> String; 4] {
    [
        |t| t.to_string(),
        |t| {
            format!(
                "{t}\nprogram P on MinDART {{\n    initial state S {{\n        behavior B priority 1 always {{\n            wait 1s\n        }}\n    }}\n}}\n"
            )
        },
        |t| {
            format!(
                "import \"mindart\"\n\nprogram P on MinDART {{\n    initial state S {{\n{}    }}\n}}\n",
                indent(t, 8)
            )
        },
        |t| {
            format!(
                "import \"mindart\"\n\nprogram P on MinDART {{\n    initial state S {{\n        behavior B priority 1 always {{\n{}        }}\n    }}\n}}\n",
                indent(t, 12)
            )
        },
    ]
}

/// A page's examples may be fragments (a statement, a behavior): both are put in the first
/// context in which the fixed one compiles without errors.
fn in_context(bad: &mut Example, good: &mut Example) {
    let ([(_, b)], [(_, g)]) = (bad.files.as_mut_slice(), good.files.as_mut_slice()) else {
        return;
    };
    for wrap in contexts() {
        let c = mindart_lang::pipeline::compile_str("page.mbl", &wrap(g), &good.overrides);
        if !c.has_errors() {
            *b = wrap(b);
            *g = wrap(g);
            return;
        }
    }
}

fn codes(diags: &[Diagnostic]) -> BTreeSet<&'static str> {
    diags.iter().map(|d| d.code).collect()
}

/// The diagnostics of an example when the pipeline runs up to and including `stage`.
fn run(ex: &Example, stage: Stage) -> Vec<Diagnostic> {
    if let [(name, text)] = ex.files.as_slice() {
        return match stage {
            Stage::Syntax => {
                let mut id = 0;
                mindart_lang::syntax::parser::parse_file(text, FileId(0), &mut id).1
            }
            Stage::Check => mindart_lang::check::check_str(name, text).diagnostics,
            Stage::Overrides | Stage::Analysis => {
                mindart_lang::pipeline::compile_str(name, text, &ex.overrides).diagnostics
            }
        };
    }
    // Several files: written out, the root being the one no other file imports.
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("tempdir: {e}"));
    for (name, text) in &ex.files {
        std::fs::write(dir.path().join(name), text).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let imported = |n: &str| {
        ex.files
            .iter()
            .any(|(_, t)| t.contains(&format!("import \"{n}\"")))
    };
    let root = ex
        .files
        .iter()
        .find(|(n, _)| !imported(n))
        .unwrap_or(&ex.files[0]);
    let path = dir.path().join(&root.0);
    let c = match stage {
        Stage::Syntax => Ok(ex
            .files
            .iter()
            .flat_map(|(_, text)| {
                let mut id = 0;
                mindart_lang::syntax::parser::parse_file(text, FileId(0), &mut id).1
            })
            .collect()),
        Stage::Check => mindart_lang::check::check_path(&path).map(|c| c.diagnostics),
        Stage::Overrides | Stage::Analysis => {
            mindart_lang::pipeline::compile_path(&path, &ex.overrides).map(|c| c.diagnostics)
        }
    };
    c.unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn earlier(stage: Stage) -> Option<Stage> {
    match stage {
        Stage::Syntax => None,
        Stage::Check => Some(Stage::Syntax),
        Stage::Overrides | Stage::Analysis => Some(Stage::Check),
    }
}

fn shown(diags: &[Diagnostic]) -> String {
    diags
        .iter()
        .map(|d| format!("{} {}", d.code, d.message))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every code's page: a title, a failing example that gives the code at its stage and not
/// before, and a fixed example with no error and without the code.
#[test]
fn every_code_has_a_page_whose_examples_run_at_its_stage() {
    let mut wrong = Vec::new();
    for &code in Code::ALL {
        let Some(page) = code.explain_page() else {
            wrong.push(format!("{code}: no page lang/explain/{code}.md"));
            continue;
        };
        if !page.starts_with(&format!("# {code}: ")) {
            wrong.push(format!(
                "{code}: the page does not open with `# {code}: TITLE`"
            ));
        }
        let mut exs = examples(page);
        let [bad, good] = exs.as_mut_slice() else {
            wrong.push(format!("{code}: a page has an example and a fixed example"));
            continue;
        };
        in_context(bad, good);
        let (bad, good) = (&*bad, &*good);
        let got = run(bad, code.stage());
        if !codes(&got).contains(code.as_str()) {
            wrong.push(format!(
                "{code}: the example does not give its code at stage {:?}:\n{}",
                code.stage(),
                shown(&got)
            ));
        }
        if let Some(before) = earlier(code.stage()) {
            if codes(&run(bad, before)).contains(code.as_str()) {
                wrong.push(format!(
                    "{code}: given already at stage {before:?}, before its stage {:?}",
                    code.stage()
                ));
            }
        }
        let fixed = run(good, Stage::Analysis);
        if fixed.iter().any(|d| d.is_error() || d.code == code) {
            wrong.push(format!(
                "{code}: the fixed example still fails:\n{}",
                shown(&fixed)
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n\n"));
}

/// Every explain page is a code of the registry (a page without a code is dead text).
#[test]
fn every_page_is_a_code() {
    for c in mindart_lang::explain::codes() {
        assert!(Code::parse(c).is_some(), "page {c}.md names no code");
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let rd = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The codes a source names: `"E0101"` strings and `Code::E0101` paths.
fn named_codes(text: &str) -> BTreeSet<String> {
    let b = text.as_bytes();
    let mut out = BTreeSet::new();
    for i in 0..b.len() {
        let is_code = |j: usize| {
            j + 5 <= b.len()
                && (b[j] == b'E' || b[j] == b'W')
                && b[j + 1] == b'0'
                && b[j + 2..j + 5].iter().all(u8::is_ascii_digit)
                && !b.get(j + 5).is_some_and(|c| c.is_ascii_alphanumeric())
        };
        let quoted = b[i] == b'"' && is_code(i + 1) && b.get(i + 6) == Some(&b'"');
        let path = b[i..].starts_with(b"Code::") && is_code(i + 6);
        // The bytes matched are ASCII, so the slices below are whole characters.
        if quoted {
            out.insert(String::from_utf8_lossy(&b[i + 1..i + 6]).into_owned());
        } else if path {
            out.insert(String::from_utf8_lossy(&b[i + 6..i + 11]).into_owned());
        }
    }
    out
}

/// Each code string used in `lang/src` is in the registry and each registered code is used
/// there; the runtime and the CLI name only registered codes.
#[test]
fn the_sources_use_exactly_the_registered_codes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let registered: BTreeSet<String> = Code::ALL.iter().map(|c| c.to_string()).collect();
    let mut used = BTreeSet::new();
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    for f in &files {
        if f.ends_with("codes.rs") {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        for c in named_codes(&text) {
            assert!(
                registered.contains(&c),
                "{}: {c} is not in Code::ALL",
                f.display()
            );
            used.insert(c);
        }
    }
    let unused: Vec<&String> = registered.difference(&used).collect();
    assert!(
        unused.is_empty(),
        "registered but never reported: {unused:?}"
    );
    for dir in ["../runtime/src", "../src"] {
        let mut files = Vec::new();
        rust_files(&root.join(dir), &mut files);
        for f in &files {
            let text =
                std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            for c in named_codes(&text) {
                assert!(
                    registered.contains(&c),
                    "{}: {c} is not in Code::ALL",
                    f.display()
                );
            }
        }
    }
}

/// `examples/hazards/eNNNN_fail.mbl` and `_fixed.mbl` give the same codes as the failing and
/// fixed examples of page ENNNN.
#[test]
fn hazard_examples_agree_with_the_pages() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/hazards");
    let mut seen = 0;
    for e in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = e.map(|e| e.path()).unwrap_or_default();
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        let Some((code, which)) = stem.split_once('_') else {
            continue;
        };
        let Some(code) = Code::parse(code) else {
            continue;
        };
        let page = code.explain_page().unwrap_or_default();
        let exs = examples(page);
        let ex = match which {
            "fail" => &exs[0],
            "fixed" => &exs[1],
            other => panic!("{}: `_{other}`, expected _fail or _fixed", path.display()),
        };
        let file = mindart_lang::pipeline::compile_path(&path, &[])
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let from_page = run(ex, Stage::Analysis);
        assert_eq!(
            codes(&file.diagnostics),
            codes(&from_page),
            "{}: codes differ from page {code}'s {which} example",
            path.display()
        );
        seen += 1;
    }
    assert!(seen >= 12, "only {seen} hazard examples");
}
