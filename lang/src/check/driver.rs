//! The checker's entry points: load the root file, follow its imports (stdlib names and
//! relative `.mbl` paths), parse every file once, pick the program and its platform, and run
//! the checker (rules W-13 to W-16: imports, cycles, one program per compilation). Knows the
//! file system, the parser and the stdlib; not the IR.

use super::checker::{duplicate, Checker, Tables};
use super::CheckedProgram;
use crate::codes::Code;
use crate::diag::{self, Diagnostic};
use crate::source::{FileId, SourceMap, Span};
use crate::stdlib;
use crate::syntax::{ast, parser};
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Node ids of standard library modules start here, apart from the user's files (which cannot
/// reach it: a file is at most `MAX_SOURCE_BYTES`, fewer nodes than bytes), so a module's parse
/// is the same whatever was loaded before it and can be reused.
pub(super) const STDLIB_IDS: u32 = 1 << 31;

/// A file's tree and its syntax diagnostics.
type Parsed = (ast::File, Vec<Diagnostic>);

thread_local! {
    /// Parsed standard library modules by (module file, file id). The stdlib is the same text
    /// every time, and parsing it (mostly doc comments) was most of a small `check` (issue 18:
    /// the fuzzing campaign).
    static STDLIB_AST: RefCell<HashMap<(&'static str, FileId), Parsed>> =
        RefCell::new(HashMap::new());
}

/// The parse of stdlib module `file` (the `index`th) as file `id`, from the cache.
fn parse_stdlib(
    index: usize,
    file: &'static str,
    src: &str,
    id: FileId,
) -> (ast::File, Vec<Diagnostic>) {
    if let Some(hit) = STDLIB_AST.with(|c| c.borrow().get(&(file, id)).cloned()) {
        return hit;
    }
    let mut next = STDLIB_IDS.saturating_add((index as u32).saturating_mul(1 << 24));
    let parsed = parser::parse_file(src, id, &mut next);
    STDLIB_AST.with(|c| c.borrow_mut().insert((file, id), parsed.clone()));
    parsed
}

/// Everything one `check` produced.
#[derive(Debug)]
pub struct Compilation {
    pub sources: SourceMap,
    /// Index == `FileId.0`.
    pub files: Vec<ast::File>,
    /// `Some` iff there are no errors.
    pub checked: Option<CheckedProgram>,
    /// Errors and warnings, sorted ([`diag::sort`]).
    pub diagnostics: Vec<Diagnostic>,
}

impl Compilation {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Load the root file from disk, follow imports, check. `Err` only for an I/O error on the root.
pub fn check_path(path: &Path) -> std::io::Result<Compilation> {
    let text = crate::source::read_text(path)?;
    Ok(check_source(path.display().to_string(), text, path))
}

/// Check source text; imports of files resolve relative to `name`'s directory.
pub fn check_str(name: &str, src: &str) -> Compilation {
    check_source(name.to_string(), src.to_string(), Path::new(name))
}

/// Check already-parsed files (the first is the root) without loading or parsing anything,
/// returning the checker's diagnostics: the checker's own cost, for benchmarks.
#[doc(hidden)]
pub fn check_parsed(files: &[ast::File]) -> Vec<Diagnostic> {
    let mut tables = Tables::default();
    let _ = check_files(files, &mut tables);
    tables.diags
}

fn key_of(path: &Path) -> String {
    std::fs::canonicalize(path)
        .unwrap_or_else(|_| path.to_path_buf())
        .display()
        .to_string()
}

fn check_source(name: String, text: String, path: &Path) -> Compilation {
    let mut l = Loader::default();
    let dir = path.parent().map(Path::to_path_buf);
    l.load(name, text, dir, key_of(path), None);
    let Loader {
        sources,
        files,
        mut diags,
        ..
    } = l;
    let mut tables = Tables::default();
    let checked = check_files(&files, &mut tables);
    diags.append(&mut tables.diags);
    diag::sort(&mut diags);
    let ok = !diags.iter().any(Diagnostic::is_error);
    Compilation {
        sources,
        checked: if ok {
            checked.map(|(platform, program)| CheckedProgram {
                platform: platform.clone(),
                program: program.cloned(),
                types: std::mem::take(&mut tables.types),
                names: std::mem::take(&mut tables.names),
                behaviors: std::mem::take(&mut tables.behaviors),
            })
        } else {
            None
        },
        files,
        diagnostics: diags,
    }
}

#[derive(Default)]
struct Loader {
    sources: SourceMap,
    files: Vec<ast::File>,
    diags: Vec<Diagnostic>,
    next_id: u32,
    by_key: HashMap<String, FileId>,
    /// Per file: whether it is still being loaded (its imports are being followed).
    loading: Vec<bool>,
    /// Per file: the import it is following right now, for the cycle's secondary label.
    following: Vec<Option<Span>>,
}

impl Loader {
    /// Load a file; `stdlib` is `Some((index, module file))` for a standard library module.
    fn load(
        &mut self,
        name: String,
        text: String,
        dir: Option<PathBuf>,
        key: String,
        stdlib: Option<(usize, &'static str)>,
    ) -> FileId {
        let id = self.sources.add(name, text);
        self.by_key.insert(key, id);
        let src = &self.sources.get(id).text;
        let (file, ds) = match stdlib {
            Some((index, module)) => parse_stdlib(index, module, src, id),
            None => parser::parse_file(src, id, &mut self.next_id),
        };
        self.diags.extend(ds);
        let imports: Vec<(String, Span)> = file
            .items
            .iter()
            .filter_map(|i| match i {
                ast::Item::Import(im) => Some((im.path.clone(), im.path_span)),
                _ => None,
            })
            .collect();
        self.files.push(file);
        self.loading.push(true);
        self.following.push(None);
        for (path, span) in imports {
            self.following[id.0 as usize] = Some(span);
            self.import(id, &path, span, dir.as_deref());
        }
        self.following[id.0 as usize] = None;
        self.loading[id.0 as usize] = false;
        id
    }

    fn import(&mut self, from: FileId, path: &str, span: Span, dir: Option<&Path>) {
        let (key, resolved) = if path.ends_with(".mbl") {
            let Some(dir) = dir else {
                self.diags.push(
                    Diagnostic::error(
                        Code::E0201,
                        format!("cannot import `{path}` from the standard library"),
                        span,
                        "the standard library imports only standard library names",
                    )
                    .with_help("import files from your own program, not from the stdlib"),
                );
                return;
            };
            let joined = dir.join(path);
            (key_of(&joined), Resolved::File(joined))
        } else {
            match stdlib::lookup(path) {
                Some((file, src)) => (file.to_string(), Resolved::Stdlib(file, src)),
                None => {
                    let names = stdlib::STDLIB.iter().map(|(n, _, _)| *n);
                    let help = match super::suggest::closest(path, names) {
                        Some(s) => format!("did you mean `import \"{s}\"`?"),
                        None => format!(
                            "the standard library has {}; a file import ends in `.mbl`",
                            stdlib::STDLIB
                                .iter()
                                .map(|(n, _, _)| format!("\"{n}\""))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    };
                    self.diags.push(
                        Diagnostic::error(
                            Code::E0201,
                            format!("no standard library module named `{path}`"),
                            span,
                            "not in the standard library",
                        )
                        .with_help(help),
                    );
                    return;
                }
            }
        };
        if let Some(&target) = self.by_key.get(&key) {
            if self
                .loading
                .get(target.0 as usize)
                .copied()
                .unwrap_or(false)
            {
                let target_name = self.sources.get(target).name.clone();
                let mut d = Diagnostic::error(
                    Code::E0202,
                    format!("import cycle: `{target_name}` imports itself"),
                    span,
                    format!("imports `{target_name}`, which is still being imported"),
                )
                .with_help("remove one of the imports: put what both files need in a third file");
                if let Some(Some(back)) = self.following.get(target.0 as usize) {
                    if target != from {
                        d = d.with_label(*back, "the cycle starts with this import");
                    }
                }
                self.diags.push(d);
            }
            return;
        }
        match resolved {
            Resolved::Stdlib(file, src) => {
                let index = stdlib::STDLIB
                    .iter()
                    .position(|(_, f, _)| *f == file)
                    .unwrap_or(0);
                self.load(
                    file.to_string(),
                    src.to_string(),
                    None,
                    key,
                    Some((index, file)),
                );
            }
            Resolved::File(p) => match crate::source::read_text(&p) {
                Ok(text) => {
                    let dir = p.parent().map(Path::to_path_buf);
                    self.load(p.display().to_string(), text, dir, key, None);
                }
                Err(e) => {
                    self.diags.push(
                        Diagnostic::error(
                            Code::E0201,
                            format!("cannot read imported file `{path}`"),
                            span,
                            format!("tried `{}`: {e}", p.display()),
                        )
                        .with_help(
                            "a file import is relative to the directory of the importing file",
                        ),
                    );
                }
            },
        }
    }
}

enum Resolved {
    Stdlib(&'static str, &'static str),
    File(PathBuf),
}

/// Check every platform of the loaded files, and the root file's program on its platform.
/// Returns the platform and program the compilation is about (if it could tell).
fn check_files<'a>(
    files: &'a [ast::File],
    tables: &mut Tables,
) -> Option<(&'a ast::Platform, Option<&'a ast::Program>)> {
    let mut platforms: Vec<&'a ast::Platform> = Vec::new();
    let mut by_name: HashMap<&str, usize> = HashMap::new();
    for f in files {
        for it in &f.items {
            if let ast::Item::Platform(p) = it {
                if let Some(&first) = by_name.get(p.name.name.as_str()) {
                    let at = platforms[first].name.span;
                    tables
                        .diags
                        .push(duplicate(&p.name, "platform", at, "platform"));
                    continue;
                }
                by_name.insert(&p.name.name, platforms.len());
                platforms.push(p);
            }
        }
    }
    let mut program: Option<&'a ast::Program> = None;
    for (fi, f) in files.iter().enumerate() {
        for it in &f.items {
            let ast::Item::Program(p) = it else { continue };
            if fi != 0 {
                tables.diags.push(
                    Diagnostic::error(
                        Code::E0224,
                        format!("imported file declares program `{}`", p.name.name),
                        p.name.span,
                        "a program in an imported file",
                    )
                    .with_help("one program per compilation: import only platforms, and check this program on its own"),
                );
            } else if let Some(first) = program {
                tables.diags.push(
                    Diagnostic::error(
                        Code::E0224,
                        format!("a second program `{}` in one compilation", p.name.name),
                        p.name.span,
                        "a second program",
                    )
                    .with_label(first.name.span, "the first program")
                    .with_help("one program per compilation: move each program to its own file"),
                );
            } else {
                program = Some(p);
            }
        }
    }
    let target: Option<usize> = match program {
        Some(p) => match by_name.get(p.platform.name.as_str()) {
            Some(&i) => Some(i),
            None => {
                let help = match super::suggest::closest(&p.platform.name, by_name.keys().copied())
                {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => match stdlib::STDLIB
                        .iter()
                        .find(|(_, _, src)| src.contains(&format!("platform {} ", p.platform.name)))
                    {
                        Some((n, _, _)) => {
                            format!("the standard library declares it: add `import \"{n}\"`")
                        }
                        None => "declare the platform, or import the file that declares it".into(),
                    },
                };
                tables.diags.push(
                    Diagnostic::error(
                        Code::E0204,
                        format!("cannot find platform `{}`", p.platform.name),
                        p.platform.span,
                        "no platform of this name is declared or imported",
                    )
                    .with_help(help),
                );
                None
            }
        },
        None => {
            let root: Vec<usize> = files
                .first()
                .map(|f| {
                    f.items
                        .iter()
                        .filter_map(|it| match it {
                            ast::Item::Platform(p) => by_name.get(p.name.name.as_str()).copied(),
                            _ => None,
                        })
                        .collect()
                })
                .unwrap_or_default();
            match root.as_slice() {
                [one] => Some(*one),
                _ => {
                    let span = files.first().map(|f| f.span).unwrap_or_default();
                    let span = Span {
                        end: span.start,
                        ..span
                    };
                    tables.diags.push(
                        Diagnostic::error(
                            Code::E0225,
                            if root.is_empty() {
                                "nothing to check: no program and no platform".to_string()
                            } else {
                                "a file without a program must declare exactly one platform".to_string()
                            },
                            span,
                            "in this file",
                        )
                        .with_help("add `program NAME on PLATFORM { ... }`, or check each platform in its own file"),
                    );
                    None
                }
            }
        }
    };
    for (i, p) in platforms.iter().enumerate() {
        let mut c = Checker::new(tables, p);
        c.check_platform();
        if Some(i) == target {
            if let Some(prog) = program {
                c.check_program(prog);
            }
        }
    }
    target.and_then(|i| platforms.get(i)).map(|p| (*p, program))
}
