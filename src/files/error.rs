//! The error type shared by every file format, and the span helpers that turn TOML and
//! JSON positions into 1-based lines and columns.

use hmd_runtime::{ChainError, Line, LineError};
use std::fmt;
use std::path::Path;
use toml::Spanned;

/// What is wrong in a file.
#[derive(Clone, Debug, PartialEq)]
pub enum FileErrorKind {
    /// The file could not be read.
    Io(String),
    /// A TOML or JSON syntax or type error.
    Syntax {
        /// `"TOML"` or `"JSON"`.
        format: &'static str,
        /// The parser's message.
        message: String,
    },
    /// A joint's quantity is missing or wrong.
    Joint {
        /// Joint, 1-based, base to tip.
        joint: usize,
        /// `"direction"`, `"moment"`, `"point"`, `"re"`, `"du"`, ...
        quantity: String,
        /// What is wrong.
        message: String,
    },
    /// The three axes violate the Main Theorem's conditions (names the joints).
    Chain(ChainError),
    /// Another quantity is missing or wrong (`name`, `target[0][1].du`, `screw 1: angle`).
    Quantity {
        /// Which quantity.
        quantity: String,
        /// What is wrong.
        message: String,
    },
}

/// An error in a robot, target, joints or path file: the file, the 1-based line and
/// column where known, and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct FileError {
    /// The file's path or source name.
    pub file: String,
    /// 1-based line and column, where known.
    pub position: Option<(usize, usize)>,
    /// What is wrong.
    pub kind: FileErrorKind,
}

impl fmt::Display for FileError {
    /// The file, position and message, with control characters escaped (a message from
    /// a parser may quote them raw).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = String::new();
        self.write_raw(&mut s)?;
        f.write_str(&escape_control(&s))
    }
}

impl FileError {
    fn write_raw(&self, f: &mut String) -> fmt::Result {
        use std::fmt::Write as _;
        write!(f, "{}", self.file)?;
        if let Some((line, column)) = self.position {
            write!(f, ":{line}:{column}")?;
        }
        match &self.kind {
            FileErrorKind::Io(m) => write!(f, ": cannot read the file: {m}"),
            FileErrorKind::Syntax { format, message } => {
                write!(f, ": {format} syntax error: {message}")
            }
            FileErrorKind::Joint {
                joint,
                quantity,
                message,
            } => write!(f, ": joint {joint}: {quantity}: {message}"),
            FileErrorKind::Chain(e) => write!(f, ": {e}"),
            FileErrorKind::Quantity { quantity, message } => write!(f, ": {quantity}: {message}"),
        }
    }
}

impl std::error::Error for FileError {}

impl FileError {
    pub(crate) fn new(file: &str, position: Option<(usize, usize)>, kind: FileErrorKind) -> Self {
        FileError {
            file: file.to_string(),
            position,
            kind,
        }
    }

    pub(crate) fn quantity(
        file: &str,
        quantity: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self::new(
            file,
            None,
            FileErrorKind::Quantity {
                quantity: quantity.into(),
                message: message.into(),
            },
        )
    }

    pub(crate) fn joint(
        file: &str,
        joint: usize,
        quantity: &str,
        message: impl Into<String>,
    ) -> Self {
        Self::new(
            file,
            None,
            FileErrorKind::Joint {
                joint,
                quantity: quantity.to_string(),
                message: message.into(),
            },
        )
    }

    pub(crate) fn at(mut self, position: Option<(usize, usize)>) -> Self {
        self.position = position;
        self
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let mut start = offset;
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let before = &text[..start];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// The largest input file read, in bytes (16 MiB): `/dev/zero` or a huge file fails fast
/// with a clear error instead of filling the memory.
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// The largest magnitude of any number in hmd's input files (robot, OPW, target, joints,
/// path): beyond it products of two values (moments, orthogonality tests, forward
/// kinematics) could overflow `f64`.
pub const MAX_MAGNITUDE: f64 = 1e100;

/// Reads a text input file of at most [`MAX_FILE_BYTES`] bytes (`take(limit + 1)`, so a
/// device or pipe without end is never read past the limit), UTF-8, a leading byte-order
/// mark skipped.
pub fn read_file(path: &Path) -> Result<String, FileError> {
    use std::io::Read;
    let name = path.display().to_string();
    let io = |m: String| FileError::new(&name, None, FileErrorKind::Io(m));
    let f = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
    let mut bytes = Vec::new();
    f.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| io(e.to_string()))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(io(format!(
            "larger than {} MiB, the limit for input files",
            MAX_FILE_BYTES >> 20
        )));
    }
    if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
        return Err(io(
            "UTF-16 text (it begins with a UTF-16 byte-order mark): save it as UTF-8".to_string(),
        ));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        io(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// The text without a leading UTF-8 byte-order mark (which some Windows editors write):
/// JSON parsers refuse it, and TOML positions on line 1 would count it as a column.
pub(crate) fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// A number for a message: the shortest round-trip form, in exponent form when very
/// large or small (never a 300-digit decimal).
pub fn short_number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `Some(message)` when `x` is not finite or beyond [`MAX_MAGNITUDE`].
pub(crate) fn magnitude_problem(x: f64) -> Option<String> {
    if !x.is_finite() {
        Some(format!("is {} (not finite)", short_number(x)))
    } else if x.abs() > MAX_MAGNITUDE {
        Some(format!(
            "is {}, beyond the limit {} on the magnitude of every number in hmd's files",
            short_number(x),
            short_number(MAX_MAGNITUDE)
        ))
    } else {
        None
    }
}

/// Escapes control characters (`\n`, `\u{1b}`, ...) so a message never carries them raw.
pub fn escape_control(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A parser message without the names of this crate's internal types: serde's
/// `expected struct TargetRaw` becomes `expected a table` (TOML) or `an object` (JSON).
fn public_message(message: &str, format: &str) -> String {
    let noun = if format == "TOML" {
        "a table"
    } else {
        "an object"
    };
    let mut out = String::new();
    let mut rest = message;
    while let Some(i) = rest.find("struct ") {
        out.push_str(&rest[..i]);
        let after = &rest[i + "struct ".len()..];
        let end = after
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(after.len());
        if end == 0 {
            out.push_str("struct ");
        } else {
            out.push_str(noun);
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    for internal in ["Spanned", "HmdJson"] {
        out = out.replace(internal, "value");
    }
    escape_control(&out)
}

pub(crate) fn toml_error(file: &str, text: &str, e: toml::de::Error) -> FileError {
    let position = e.span().map(|s| line_column(text, s.start));
    FileError::new(
        file,
        position,
        FileErrorKind::Syntax {
            format: "TOML",
            message: public_message(e.message().trim(), "TOML"),
        },
    )
}

pub(crate) fn json_error(file: &str, e: serde_json::Error) -> FileError {
    let position = (e.line() > 0).then(|| (e.line(), e.column()));
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let message = public_message(full.strip_suffix(&suffix).unwrap_or(&full), "JSON");
    FileError::new(
        file,
        position,
        FileErrorKind::Syntax {
            format: "JSON",
            message,
        },
    )
}

/// A spanned 3-vector of a TOML file, checked for length and finiteness.
pub(crate) fn vec3(
    v: &Spanned<Vec<f64>>,
    text: &str,
    make: &dyn Fn(String) -> FileError,
) -> Result<[f64; 3], FileError> {
    let pos = || Some(line_column(text, v.span().start));
    let x = v.get_ref();
    if x.len() != 3 {
        return Err(make(format!("needs 3 components, found {}", x.len())).at(pos()));
    }
    for (i, c) in x.iter().enumerate() {
        if let Some(m) = magnitude_problem(*c) {
            return Err(make(format!("component {} {m}", i + 1)).at(pos()));
        }
    }
    Ok([x[0], x[1], x[2]])
}

/// A line from a spanned `direction` and one of `moment` or `point`, errors named by `make`
/// (which receives the quantity and the message).
pub(crate) fn spanned_line(
    direction: Option<&Spanned<Vec<f64>>>,
    moment: Option<&Spanned<Vec<f64>>>,
    point: Option<&Spanned<Vec<f64>>>,
    table_start: usize,
    text: &str,
    make: &dyn Fn(&str, String) -> FileError,
) -> Result<Line<f64>, FileError> {
    // Positions are computed only for an error: each costs a scan of the text, and a
    // file with many tables would otherwise be read quadratically (F2).
    let table_pos = || Some(line_column(text, table_start));
    let direction = direction.ok_or_else(|| {
        make(
            "direction",
            "missing (give direction = [x, y, z])".to_string(),
        )
        .at(table_pos())
    })?;
    let u = vec3(direction, text, &|m| make("direction", m))?;
    let dir_pos = || Some(line_column(text, direction.span().start));
    let (line, quantity, pos) = match (moment, point) {
        (Some(_), Some(p)) => {
            return Err(make(
                "moment/point",
                "give either moment or point, not both".to_string(),
            )
            .at(Some(line_column(text, p.span().start))))
        }
        (None, None) => {
            return Err(make(
                "moment/point",
                "missing (give moment = [x, y, z] or point = [x, y, z], a point on the line)"
                    .to_string(),
            )
            .at(table_pos()))
        }
        (Some(m), None) => {
            let mv = vec3(m, text, &|msg| make("moment", msg))?;
            (Line::new(u, mv), "moment", m.span().start)
        }
        (None, Some(p)) => {
            let pv = vec3(p, text, &|msg| make("point", msg))?;
            (Line::through_point(u, pv), "point", p.span().start)
        }
    };
    let offset = pos;
    line.map_err(|e| {
        let pos = Some(line_column(text, offset));
        match e {
            LineError::ZeroDirection { .. } => make("direction", e.to_string()).at(dir_pos()),
            LineError::NotFinite { .. } if quantity == "point" => make(
                "point",
                "the moment point x direction is not finite (values too large)".to_string(),
            )
            .at(pos),
            LineError::NotFinite { quantity } => make(quantity, e.to_string()).at(pos),
            LineError::NotOrthogonal { .. } => make(quantity, e.to_string()).at(pos),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 0), (1, 1));
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(line_column("ab", 99), (1, 3));
    }

    #[test]
    fn messages_are_short_public_and_escaped() {
        assert_eq!(short_number(1.5e300), "1.5e300");
        assert_eq!(short_number(0.25), "0.25");
        assert_eq!(short_number(f64::NAN), "NaN");
        assert_eq!(
            public_message("invalid type: map, expected struct TargetRaw", "JSON"),
            "invalid type: map, expected an object"
        );
        assert_eq!(
            public_message("expected struct HmdJson\u{1b}", "TOML"),
            "expected a table\\u{1b}"
        );
        assert_eq!(escape_control("a\nb\u{7}"), "a\\nb\\u{7}");
        assert!(magnitude_problem(1e100).is_none());
        assert!(magnitude_problem(1.0000001e100)
            .unwrap()
            .contains("beyond the limit 1e100"));
        let e = FileError::quantity("f\u{0}.toml", "URDF", "bad \u{0} token");
        assert_eq!(e.to_string(), "f\\u{0}.toml: URDF: bad \\u{0} token");
    }
}
