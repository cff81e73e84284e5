//! The emitter's pretty printer: indentation-aware line output, so emitted crates read as if
//! formatted by hand without depending on `rustfmt` being installed.
//!
//! Knows only text layout (indentation, blank lines); must not know Rust semantics or the IR.

/// Lines of code with a current indentation depth (four spaces per level).
#[derive(Default)]
pub struct Writer {
    out: String,
    depth: usize,
}

impl Writer {
    pub fn new() -> Writer {
        Writer::default()
    }

    /// One line at the current depth. Embedded newlines start new lines at the same depth.
    pub fn line(&mut self, text: impl AsRef<str>) {
        for l in text.as_ref().split('\n') {
            if l.is_empty() {
                self.out.push('\n');
                continue;
            }
            for _ in 0..self.depth {
                self.out.push_str("    ");
            }
            self.out.push_str(l);
            self.out.push('\n');
        }
    }

    /// A line that opens a block (`... {`): following lines are indented one level deeper.
    pub fn open(&mut self, text: impl AsRef<str>) {
        self.line(text);
        self.depth += 1;
    }

    /// Close the innermost block with `text` (normally `}` or `},`).
    pub fn close(&mut self, text: impl AsRef<str>) {
        self.depth = self.depth.saturating_sub(1);
        self.line(text);
    }

    /// One empty line, never two in a row.
    pub fn blank(&mut self) {
        if !self.out.ends_with("\n\n") && !self.out.is_empty() {
            self.out.push('\n');
        }
    }

    /// Text copied as is (already formatted), e.g. the verbatim `mathf` module.
    pub fn raw(&mut self, text: &str) {
        self.out.push_str(text);
    }

    pub fn finish(self) -> String {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_indent_and_blank_lines_do_not_stack() {
        let mut w = Writer::new();
        w.open("fn f() {");
        w.line("a();\nb();");
        w.blank();
        w.blank();
        w.close("}");
        assert_eq!(w.finish(), "fn f() {\n    a();\n    b();\n\n}\n");
    }
}
