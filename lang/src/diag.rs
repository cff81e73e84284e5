//! Diagnostics: the one type every stage reports problems with, and its two renderings
//! (human, through miette; JSON, one object per line for editors and scripts).
//!
//! A stage never prints. It returns `Vec<Diagnostic>`; the CLI decides how to show them.
//! Codes are part of the contract; [`Code`] lists them all, with the stage that reports each
//! and its `explain` page in `lang/explain/CODE.md`.

pub use crate::codes::{Code, Stage};
use crate::source::{SourceMap, Span};
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Warning,
    Error,
}

/// How sure a suggestion is, in rustc's terms: `MachineApplicable` edits are what the
/// programmer meant and `check --fix` applies them; `MaybeIncorrect` ones (a did-you-mean
/// name, a guessed unit) are offered to a person only.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Applicability {
    MachineApplicable,
    MaybeIncorrect,
}

/// One exact edit that carries out a diagnostic's `help:`: replace `span` by `replacement`
/// (an empty span inserts).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Suggestion {
    pub span: Span,
    pub replacement: String,
    pub applicability: Applicability,
}

/// A labelled place in the source.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// `E0101`, `W0401`, ...
    pub code: &'static str,
    pub severity: Severity,
    pub message: String,
    /// The exact place of the problem.
    pub primary: Label,
    /// The other parties: the lower-priority holder, the other lock order, the first definition.
    pub secondary: Vec<Label>,
    /// What to write instead.
    pub help: Option<String>,
    /// The exact edits that carry out `help`, when it has some.
    pub suggestions: Vec<Suggestion>,
    /// Extra facts (a computed bound, a cycle), printed as `note:` lines.
    pub notes: Vec<String>,
    /// How many more errors of the same stage and file were found after this one but not
    /// kept (a stage keeps a bounded number, so a file of garbage cannot flood memory).
    pub omitted: usize,
}

impl Diagnostic {
    /// An error. Its code is a [`Code`], so a code missing from the registry cannot compile.
    pub fn error(
        code: Code,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            code: code.as_str(),
            severity: Severity::Error,
            message: message.into(),
            primary: Label {
                span,
                message: label.into(),
            },
            secondary: Vec::new(),
            help: None,
            suggestions: Vec::new(),
            notes: Vec::new(),
            omitted: 0,
        }
    }
    pub fn warning(
        code: Code,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message, span, label)
        }
    }
    pub fn with_label(mut self, span: Span, message: impl Into<String>) -> Self {
        self.secondary.push(Label {
            span,
            message: message.into(),
        });
        self
    }
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
    /// Attach an exact edit (see [`Suggestion`]).
    pub fn with_suggestion(
        mut self,
        span: Span,
        replacement: impl Into<String>,
        applicability: Applicability,
    ) -> Self {
        self.suggestions.push(Suggestion {
            span,
            replacement: replacement.into(),
            applicability,
        });
        self
    }
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// Sort diagnostics by file and position, errors and warnings interleaved, so output is stable.
pub fn sort(diags: &mut [Diagnostic]) {
    diags.sort_by(|a, b| {
        (a.primary.span.file, a.primary.span.start, a.code).cmp(&(
            b.primary.span.file,
            b.primary.span.start,
            b.code,
        ))
    });
}

/// Where a span is, as every JSON position is written.
#[derive(Serialize)]
struct JsonPos<'a> {
    file: &'a str,
    line: usize,
    column: usize,
    end_line: usize,
    end_column: usize,
    start: u32,
    end: u32,
}

fn json_pos(span: Span, sources: &SourceMap) -> JsonPos<'_> {
    let f = sources.get(span.file);
    let (line, column) = f.line_col(span.start as usize);
    let (end_line, end_column) = f.line_col(span.end as usize);
    JsonPos {
        file: &f.name,
        line,
        column,
        end_line,
        end_column,
        start: span.start,
        end: span.end,
    }
}

#[derive(Serialize)]
struct JsonLabel<'a> {
    message: &'a str,
    #[serde(flatten)]
    pos: JsonPos<'a>,
}

#[derive(Serialize)]
struct JsonSuggestion<'a> {
    #[serde(flatten)]
    pos: JsonPos<'a>,
    replacement: &'a str,
    applicability: Applicability,
}

#[derive(Serialize)]
struct JsonDiagnostic<'a> {
    code: &'a str,
    severity: Severity,
    message: &'a str,
    #[serde(flatten)]
    pos: JsonPos<'a>,
    labels: Vec<JsonLabel<'a>>,
    help: Option<&'a str>,
    suggestions: Vec<JsonSuggestion<'a>>,
    notes: &'a [String],
}

/// One JSON object (no trailing newline). Lines and columns are 1-based (columns count
/// characters; `end_line`/`end_column` is the position just past the span); `start`/`end`
/// are bytes.
pub fn to_json<'a>(diag: &'a Diagnostic, sources: &'a SourceMap) -> String {
    let label = |l: &'a Label| JsonLabel {
        message: &l.message,
        pos: json_pos(l.span, sources),
    };
    let j = JsonDiagnostic {
        code: diag.code,
        severity: diag.severity,
        message: &diag.message,
        pos: json_pos(diag.primary.span, sources),
        labels: std::iter::once(&diag.primary)
            .chain(diag.secondary.iter())
            .map(label)
            .collect(),
        help: diag.help.as_deref(),
        suggestions: diag
            .suggestions
            .iter()
            .map(|s| JsonSuggestion {
                pos: json_pos(s.span, sources),
                replacement: &s.replacement,
                applicability: s.applicability,
            })
            .collect(),
        notes: &diag.notes,
    };
    serde_json::to_string(&j).unwrap_or_default()
}

/// Longest source line (in bytes) drawn in a snippet. A label on a longer line is shown as
/// `file:line:col` only: drawing it would repeat the whole line (a flood) and miette cannot
/// pad past column 65,535.
pub const MAX_SNIPPET_LINE: usize = 512;

/// The lines of a file a snippet needs, so a rendering costs the size of the snippet and not
/// of the file. Offsets and line numbers are the file's.
struct Window<'a> {
    name: &'a str,
    text: &'a str,
    base: usize,
    base_line: usize,
}

impl miette::SourceCode for Window<'_> {
    fn read_span<'b>(
        &'b self,
        span: &miette::SourceSpan,
        before: usize,
        after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'b> + 'b>, miette::MietteError> {
        let off = span
            .offset()
            .checked_sub(self.base)
            .ok_or(miette::MietteError::OutOfBounds)?;
        let local = miette::SourceSpan::new(off.into(), span.len());
        let c = self.text.read_span(&local, before, after)?;
        let global =
            miette::SourceSpan::new((c.span().offset() + self.base).into(), c.span().len());
        Ok(Box::new(miette::MietteSpanContents::new_named(
            self.name.to_string(),
            c.data(),
            global,
            c.line() + self.base_line,
            c.column(),
            c.line_count(),
        )))
    }
}

struct MietteView<'a> {
    code: &'static str,
    severity: Severity,
    message: String,
    help: Option<String>,
    source: Option<Window<'a>>,
    labels: Vec<miette::LabeledSpan>,
}

impl std::fmt::Debug for MietteView<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}
impl std::fmt::Display for MietteView<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}
impl std::error::Error for MietteView<'_> {}
impl miette::Diagnostic for MietteView<'_> {
    fn code<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        Some(Box::new(self.code))
    }
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }
    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn std::fmt::Display>)
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        self.source.as_ref().map(|w| w as &dyn miette::SourceCode)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        self.source.as_ref()?;
        Some(Box::new(self.labels.iter().cloned()))
    }
}

/// Human rendering in the style of rustc. `color` selects ANSI colors (use it only on a tty).
///
/// Labels in the primary label's file are drawn on its snippet; labels in other files (the
/// stdlib, an imported platform) and notes follow as `note:` lines with `file:line:col`.
/// When a labelled line is longer than [`MAX_SNIPPET_LINE`], no snippet is drawn and every
/// label is an `at file:line:col` line instead.
pub fn render(diag: &Diagnostic, sources: &SourceMap, color: bool) -> String {
    let file = sources.get(diag.primary.span.file);
    let text_len = file.text.len();
    let mut labels = Vec::new();
    let mut here: Vec<&Label> = Vec::new();
    let mut foreign = Vec::new();
    let mk = |l: &Label, primary: bool| {
        let start = (l.span.start as usize).min(text_len);
        let len = (l.span.end as usize).min(text_len).saturating_sub(start);
        let span = miette::SourceSpan::new(start.into(), len);
        if primary {
            miette::LabeledSpan::new_primary_with_span(Some(l.message.clone()), span)
        } else {
            miette::LabeledSpan::new_with_span(Some(l.message.clone()), span)
        }
    };
    labels.push(mk(&diag.primary, true));
    here.push(&diag.primary);
    for l in &diag.secondary {
        if l.span.file == diag.primary.span.file {
            labels.push(mk(l, false));
            here.push(l);
        } else {
            let f = sources.get(l.span.file);
            let (line, col) = f.line_col(l.span.start as usize);
            foreign.push(format!("{}: {}:{}:{}", l.message, f.name, line, col));
        }
    }
    // The lines the labels touch, one line of context either side unless it is too long.
    let lo = here
        .iter()
        .map(|l| file.line_index(l.span.start as usize))
        .min()
        .unwrap_or(0);
    let hi = here
        .iter()
        .map(|l| file.line_index(l.span.end as usize))
        .max()
        .unwrap_or(0)
        .max(lo);
    let long = |i: usize| file.line_range(i).len() > MAX_SNIPPET_LINE;
    let labelled_long = here.iter().any(|l| {
        let a = file.line_index(l.span.start as usize);
        let b = file.line_index(l.span.end as usize);
        long(a) || long(b)
    });
    let source = if labelled_long {
        None
    } else {
        let first = if lo > 0 && !long(lo - 1) { lo - 1 } else { lo };
        let last = if hi + 1 < file.line_count() && !long(hi + 1) {
            hi + 1
        } else {
            hi
        };
        let base = file.line_range(first).start;
        let end = file.line_range(last).end;
        file.text.get(base..end).map(|text| Window {
            name: &file.name,
            text,
            base,
            base_line: first,
        })
    };
    let plain = source.is_none();
    let view = MietteView {
        code: diag.code,
        severity: diag.severity,
        message: diag.message.clone(),
        help: diag.help.clone(),
        source,
        labels,
    };
    let theme = if color {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    let handler = miette::GraphicalReportHandler::new_themed(theme)
        .with_width(100)
        .with_links(false);
    let mut out = String::new();
    if handler.render_report(&mut out, &view).is_err() {
        out = format!(
            "{}[{}]: {}\n",
            sev_word(diag.severity),
            diag.code,
            diag.message
        );
    }
    if plain {
        for l in &here {
            let (line, col) = file.line_col(l.span.start as usize);
            out.push_str(&format!(
                "  at {}:{}:{}: {}\n",
                file.name, line, col, l.message
            ));
        }
    }
    for f in foreign {
        out.push_str(&format!("  note: {f}\n"));
    }
    for n in &diag.notes {
        out.push_str(&format!("  note: {n}\n"));
    }
    out
}

fn sev_word(s: Severity) -> &'static str {
    match s {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

/// Counts of errors and warnings, for the closing summary line (omitted ones included).
pub fn counts(diags: &[Diagnostic]) -> (usize, usize) {
    let e = diags
        .iter()
        .filter(|d| d.is_error())
        .map(|d| 1 + d.omitted)
        .sum();
    let w = diags
        .iter()
        .filter(|d| !d.is_error())
        .map(|d| 1 + d.omitted)
        .sum();
    (e, w)
}
