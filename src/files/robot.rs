//! Robot TOML: a named 3C chain, three `[[joint]]` lines base to tip.

use super::error::{line_column, read_file, spanned_line, toml_error, FileError, FileErrorKind};
use hmd_runtime::{unit_line_error, Chain3C, ChainError, Line, UNIT_LINE_TOL};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotRaw {
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
    #[serde(default)]
    joint: Vec<Spanned<JointRaw>>,
    /// Only to say that an OPW robot file is not a 3C chain.
    opw: Option<Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointRaw {
    direction: Option<Spanned<Vec<f64>>>,
    moment: Option<Spanned<Vec<f64>>>,
    point: Option<Spanned<Vec<f64>>>,
}

/// A robot: a named 3C chain, three joint lines base to tip at the zero configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// The robot's name.
    pub name: String,
    /// The joint lines, base to tip.
    pub lines: [Line<f64>; 3],
}

impl Robot {
    /// Parses a robot TOML and validates each line, without the Main Theorem's axis
    /// conditions (for `hmd check`, which reports them).
    pub fn parse_lines(text: &str, source_name: &str) -> Result<Robot, FileError> {
        Self::parse(text, source_name).map(|(robot, _)| robot)
    }

    /// [`Robot::parse_lines`], also returning the position of each joint's `direction`
    /// (for errors about the axis conditions), from the one parse.
    fn parse(text: &str, source_name: &str) -> Result<(Robot, [(usize, usize); 3]), FileError> {
        let text = super::error::strip_bom(text);
        let raw: RobotRaw = toml::from_str(text).map_err(|e| toml_error(source_name, text, e))?;
        if let Some(o) = &raw.opw {
            return Err(FileError::quantity(
                source_name,
                "opw",
                "this is an OPW arm ([opw] table), not a 3C chain: this command reads 3C chains \
                 only (OPW arms: hmd solve, fk, check)",
            )
            .at(Some(line_column(text, o.span().start))));
        }
        let name = raw.name.ok_or_else(|| {
            FileError::quantity(source_name, "name", "missing (give name = \"...\")")
                .at(Some((1, 1)))
        })?;
        if raw.joint.len() != 3 {
            let pos = raw
                .joint
                .get(3)
                .map(|j| line_column(text, j.span().start))
                .or(Some((1, 1)));
            return Err(FileError::quantity(
                source_name,
                "joint",
                format!(
                    "a 3C chain needs exactly 3 [[joint]] tables (base to tip), found {}",
                    raw.joint.len()
                ),
            )
            .at(pos));
        }
        let mut lines = [Line::new_unchecked([0.0; 3], [0.0; 3]); 3];
        let mut directions = [(1, 1); 3];
        for (i, j) in raw.joint.iter().enumerate() {
            let r = j.get_ref();
            lines[i] = spanned_line(
                r.direction.as_ref(),
                r.moment.as_ref(),
                r.point.as_ref(),
                j.span().start,
                text,
                &|q, m| FileError::joint(source_name, i + 1, q, m),
            )?;
            // The chain's own unit-line test (absolute |u . m| <= UNIT_LINE_TOL) is
            // stricter than the line's (relative to |m|): apply it here, at the value, so
            // `check` never calls a line valid that the chain then rejects (F9).
            let unit_error = unit_line_error(&lines[i]);
            if unit_error.is_nan() || unit_error > UNIT_LINE_TOL {
                let (quantity, at) = match (&r.moment, &r.point) {
                    (Some(m), _) => ("moment", m.span().start),
                    (_, Some(p)) => ("point", p.span().start),
                    _ => ("direction", j.span().start),
                };
                return Err(FileError::joint(
                    source_name,
                    i + 1,
                    quantity,
                    format!(
                        "not a unit line of a 3C chain: |u . m| = {} exceeds {} (for a \
                         moment this large the line must be given more exactly, or closer to \
                         the origin)",
                        super::error::short_number(unit_error),
                        super::error::short_number(UNIT_LINE_TOL)
                    ),
                )
                .at(Some(line_column(text, at))));
            }
            if let Some(d) = &r.direction {
                directions[i] = line_column(text, d.span().start);
            }
        }
        Ok((Robot { name, lines }, directions))
    }

    /// Parses and validates a robot TOML: each line, and the Main Theorem's axis
    /// conditions `u2 x u1 != 0`, `u2 x u3 != 0` (via [`Chain3C::new`]).
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Robot, FileError> {
        let (robot, directions) = Self::parse(text, source_name)?;
        if let Err(e) = Chain3C::new(robot.lines) {
            // Point at the direction of the second joint named by the error.
            let pos = match &e {
                ChainError::ParallelAxes { second, .. } => directions.get(second - 1).copied(),
                _ => None,
            };
            return Err(FileError::new(source_name, pos, FileErrorKind::Chain(e)));
        }
        Ok(robot)
    }

    /// Reads and validates a robot TOML file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Robot, FileError> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The chain (re-checks the axis conditions, so a hand-built `Robot` is safe too).
    pub fn chain(&self) -> Result<Chain3C<f64>, ChainError> {
        Chain3C::new(self.lines)
    }

    /// The robot as TOML in DESIGN.md's format (direction and moment of each line).
    pub fn to_toml(&self) -> String {
        let mut s = format!("name = {}\n", toml::Value::String(self.name.clone()));
        for l in &self.lines {
            let v = |x: [f64; 3]| format!("[{:?}, {:?}, {:?}]", x[0], x[1], x[2]);
            s.push_str(&format!(
                "\n[[joint]]\ndirection = {}\nmoment = {}\n",
                v(l.direction()),
                v(l.moment())
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARM: &str = r#"name = "paper_arm"
[[joint]]
direction = [1.0, 0.0, 0.0]
moment = [0.0, 0.0, 1.0]
[[joint]]
direction = [0.707106781186548, 0.0, 0.707106781186548]
moment = [0.353553390593274, 0.0, -0.353553390593274]
[[joint]]
direction = [-0.707106781186548, -0.707106781186548, 0.0]
moment = [1.0, -1.0, 0.0]
"#;

    fn err(text: &str) -> String {
        Robot::from_toml_str(text, "arm.toml")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn reads_the_paper_arm() {
        let r = Robot::from_toml_str(ARM, "arm.toml").unwrap();
        assert_eq!(r.name, "paper_arm");
        let m = r.lines[2].moment();
        assert!((m[0] - 1.0).abs() < 1e-12 && (m[1] + 1.0).abs() < 1e-12 && m[2] == 0.0);
        assert!(r.chain().is_ok());
        // Round trip through to_toml.
        let again = Robot::from_toml_str(&r.to_toml(), "x").unwrap();
        for (a, b) in again.lines.iter().zip(&r.lines) {
            for i in 0..3 {
                assert!((a.direction()[i] - b.direction()[i]).abs() < 1e-15);
                assert!((a.moment()[i] - b.moment()[i]).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn point_gives_moment_p_cross_u() {
        let t = ARM.replacen("moment = [0.0, 0.0, 1.0]", "point = [0.0, 1.0, 0.0]", 1);
        let r = Robot::from_toml_str(&t, "arm.toml").unwrap();
        // (0,1,0) x (1,0,0) = (0,0,-1)
        assert_eq!(r.lines[0].moment(), [0.0, 0.0, -1.0]);
    }

    #[test]
    fn syntax_error_names_file_line_column() {
        let t = ARM.replacen("moment = [0.0, 0.0, 1.0]", "moment = [0.0, 0.0 1.0]", 1);
        let e = err(&t);
        assert!(e.starts_with("arm.toml:4:"), "{e}");
        assert!(e.contains("TOML syntax error"), "{e}");
        let t = ARM.replacen("[1.0, 0.0, 0.0]", "\"x\"", 1);
        let e = err(&t);
        assert!(e.starts_with("arm.toml:3:"), "{e}");
    }

    #[test]
    fn unknown_key_is_an_error() {
        let t = ARM.replacen("moment = [0.0, 0.0, 1.0]", "moments = [0.0, 0.0, 1.0]", 1);
        let e = err(&t);
        assert!(e.contains("arm.toml:4:") && e.contains("moments"), "{e}");
    }

    #[test]
    fn missing_direction_names_joint() {
        let t = ARM.replacen("direction = [1.0, 0.0, 0.0]\n", "", 1);
        let e = err(&t);
        assert!(
            e.contains("arm.toml:") && e.contains("joint 1: direction: missing"),
            "{e}"
        );
    }

    #[test]
    fn both_or_neither_moment_and_point() {
        let t = ARM.replacen(
            "moment = [1.0, -1.0, 0.0]",
            "moment = [1.0, -1.0, 0.0]\npoint = [0.0, 0.0, 0.0]",
            1,
        );
        let e = err(&t);
        assert!(e.contains("joint 3: moment/point: give either"), "{e}");
        assert!(e.starts_with("arm.toml:11:"), "{e}");
        let t = ARM.replacen("moment = [1.0, -1.0, 0.0]\n", "", 1);
        let e = err(&t);
        assert!(e.contains("joint 3: moment/point: missing"), "{e}");
        assert!(e.starts_with("arm.toml:8:"), "{e}");
    }

    #[test]
    fn wrong_length_names_joint_and_quantity() {
        let t = ARM.replacen("[0.0, 0.0, 1.0]", "[0.0, 1.0]", 1);
        let e = err(&t);
        assert!(e.starts_with("arm.toml:4:10"), "{e}");
        assert!(
            e.contains("joint 1: moment: needs 3 components, found 2"),
            "{e}"
        );
        let t = ARM.replacen(
            "[-0.707106781186548, -0.707106781186548, 0.0]",
            "[1, 2, 3, 4]",
            1,
        );
        assert!(err(&t).contains("joint 3: direction: needs 3 components, found 4"));
    }

    #[test]
    fn non_finite_value() {
        let t = ARM.replacen("[0.0, 0.0, 1.0]", "[0.0, nan, 1.0]", 1);
        let e = err(&t);
        assert!(
            e.contains("joint 1: moment: component 2 is NaN (not finite)"),
            "{e}"
        );
        let t = ARM.replacen("[1.0, 0.0, 0.0]", "[inf, 0.0, 0.0]", 1);
        assert!(err(&t).contains("joint 1: direction: component 1 is inf"));
    }

    #[test]
    fn zero_direction() {
        let t = ARM.replacen("[1.0, 0.0, 0.0]", "[0.0, 0.0, 0.0]", 1);
        let e = err(&t);
        assert!(
            e.contains("arm.toml:3:")
                && e.contains("joint 1: direction: direction has zero length"),
            "{e}"
        );
    }

    #[test]
    fn non_orthogonal_moment_is_the_papers_erratum() {
        // ERRATA 1: the printed moment of u2.
        let t = ARM.replacen(
            "[0.353553390593274, 0.0, -0.353553390593274]",
            "[0.353553390593274, 0.0, 0.353553390593274]",
            1,
        );
        let e = err(&t);
        assert!(e.starts_with("arm.toml:7:"), "{e}");
        assert!(
            e.contains("joint 2: moment: moment is not orthogonal"),
            "{e}"
        );
    }

    #[test]
    fn parallel_axes() {
        let t = ARM
            .replacen(
                "[0.707106781186548, 0.0, 0.707106781186548]",
                "[2.0, 0.0, 0.0]",
                1,
            )
            .replacen(
                "[0.353553390593274, 0.0, -0.353553390593274]",
                "[0.0, 1.0, 0.0]",
                1,
            );
        let e = err(&t);
        assert!(e.contains("joint 2 is parallel to joint 1"), "{e}");
        assert!(e.starts_with("arm.toml:6:"), "{e}");
        // parse_lines accepts it (for `hmd check`).
        assert!(Robot::parse_lines(&t, "arm.toml").is_ok());
    }

    #[test]
    fn joint_count_and_name() {
        let two: String = ARM
            .split("[[joint]]")
            .take(3)
            .collect::<Vec<_>>()
            .join("[[joint]]");
        assert!(err(&two).contains("joint: a 3C chain needs exactly 3 [[joint]] tables"));
        let t = ARM.replacen("name = \"paper_arm\"\n", "", 1);
        assert!(err(&t).contains("arm.toml:1:1: name: missing"));
    }

    #[test]
    fn an_opw_file_is_not_a_chain() {
        let e = err("name = \"x\"\n\n[opw]\nunit = \"m\"\n");
        assert!(
            e.starts_with("arm.toml:3:1: opw: this is an OPW arm ([opw] table), not a 3C chain"),
            "{e}"
        );
    }

    #[test]
    fn missing_file() {
        let e = Robot::from_file("/nonexistent/robot.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("/nonexistent/robot.toml: cannot read the file"),
            "{e}"
        );
    }
}
