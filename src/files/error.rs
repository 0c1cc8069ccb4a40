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
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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

pub(crate) fn read_file(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(|e| {
        FileError::new(
            &path.display().to_string(),
            None,
            FileErrorKind::Io(e.to_string()),
        )
    })
}

pub(crate) fn toml_error(file: &str, text: &str, e: toml::de::Error) -> FileError {
    let position = e.span().map(|s| line_column(text, s.start));
    FileError::new(
        file,
        position,
        FileErrorKind::Syntax {
            format: "TOML",
            message: e.message().trim().to_string(),
        },
    )
}

pub(crate) fn json_error(file: &str, e: serde_json::Error) -> FileError {
    let position = (e.line() > 0).then(|| (e.line(), e.column()));
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full).to_string();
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
    let pos = Some(line_column(text, v.span().start));
    let x = v.get_ref();
    if x.len() != 3 {
        return Err(make(format!("needs 3 components, found {}", x.len())).at(pos));
    }
    if let Some(i) = x.iter().position(|c| !c.is_finite()) {
        return Err(make(format!("component {} is {} (not finite)", i + 1, x[i])).at(pos));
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
    let table_pos = Some(line_column(text, table_start));
    let direction = direction.ok_or_else(|| {
        make(
            "direction",
            "missing (give direction = [x, y, z])".to_string(),
        )
        .at(table_pos)
    })?;
    let u = vec3(direction, text, &|m| make("direction", m))?;
    let dir_pos = Some(line_column(text, direction.span().start));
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
            .at(table_pos))
        }
        (Some(m), None) => {
            let mv = vec3(m, text, &|msg| make("moment", msg))?;
            let pos = Some(line_column(text, m.span().start));
            (Line::new(u, mv), "moment", pos)
        }
        (None, Some(p)) => {
            let pv = vec3(p, text, &|msg| make("point", msg))?;
            let pos = Some(line_column(text, p.span().start));
            (Line::through_point(u, pv), "point", pos)
        }
    };
    line.map_err(|e| match e {
        LineError::ZeroDirection { .. } => make("direction", e.to_string()).at(dir_pos),
        LineError::NotFinite { .. } if quantity == "point" => make(
            "point",
            "the moment point x direction is not finite (values too large)".to_string(),
        )
        .at(pos),
        LineError::NotFinite { quantity } => make(quantity, e.to_string()).at(pos),
        LineError::NotOrthogonal { .. } => make(quantity, e.to_string()).at(pos),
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
}
