//! A small line writer with an indent stack (cbindgen style) for the C emitter.

/// Accumulates lines, each prefixed with the current indentation.
#[derive(Debug, Default)]
pub(crate) struct Writer {
    out: String,
    indents: Vec<usize>,
}

impl Writer {
    /// An empty writer at column 0.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// Writes one line at the current indentation (empty lines carry no spaces).
    pub(crate) fn line(&mut self, text: &str) {
        if !text.is_empty() {
            let n: usize = self.indents.iter().sum();
            self.out.extend(std::iter::repeat_n(' ', n));
            self.out.push_str(text);
        }
        self.out.push('\n');
    }

    /// Writes an empty line.
    pub(crate) fn blank(&mut self) {
        self.out.push('\n');
    }

    /// Pushes an indentation level of `n` spaces.
    pub(crate) fn push_indent(&mut self, n: usize) {
        self.indents.push(n);
    }

    /// Pops the innermost indentation level.
    pub(crate) fn pop_indent(&mut self) {
        self.indents.pop();
    }

    /// The text written so far.
    pub(crate) fn finish(self) -> String {
        self.out
    }
}
