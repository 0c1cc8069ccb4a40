//! Robot TOML for OPW arms (6R, ortho-parallel basis, spherical wrist): an `[opw]` table
//! with the seven lengths, a unit, joint offsets and sign corrections, and optional
//! joint `[limits]`.
//!
//! ```toml
//! name = "kuka_kr6_r700_sixx"
//! [opw]
//! unit = "mm"                 # "mm" or "m"; lengths are stored in metres
//! a1 = 25
//! a2 = -35
//! b = 0
//! c1 = 400
//! c2 = 315
//! c3 = 365
//! c4 = 80
//! offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0, 0.0]   # rad, optional (default 0)
//! sign_corrections = [-1, 1, 1, -1, 1, -1]                   # optional (default +1)
//! [limits]                    # optional, each key optional; joint values in rad, time in s
//!                             # (inf for no limit; finite values at most 1e100, as elsewhere)
//! position = [[-2.97, 2.97], ...]   # [lower, upper] x 6
//! velocity = [6.28, ...]            # |joint'| <= v, x 6
//! acceleration = [...]              # |joint''| x 6
//! jerk = [...]                      # |joint'''| x 6
//! ```

use super::error::{
    line_column, magnitude_problem, read_file, short_number, toml_error, FileError, MAX_MAGNITUDE,
};
use super::robot::Robot;
use hmd_runtime::{OpwArm, OpwError, OpwParameter, OpwParameters};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OpwRobotRaw {
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
    opw: Option<Spanned<OpwRaw>>,
    limits: Option<Spanned<LimitsRaw>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OpwRaw {
    unit: Option<Spanned<String>>,
    a1: Option<Spanned<f64>>,
    a2: Option<Spanned<f64>>,
    b: Option<Spanned<f64>>,
    c1: Option<Spanned<f64>>,
    c2: Option<Spanned<f64>>,
    c3: Option<Spanned<f64>>,
    c4: Option<Spanned<f64>>,
    offsets: Option<Spanned<Vec<f64>>>,
    sign_corrections: Option<Spanned<Vec<f64>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsRaw {
    position: Option<Spanned<Vec<Vec<f64>>>>,
    velocity: Option<Spanned<Vec<f64>>>,
    acceleration: Option<Spanned<Vec<f64>>>,
    jerk: Option<Spanned<Vec<f64>>>,
}

/// Joint limits of a 6R arm, in joint values (rad) and seconds; each one optional.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointLimits {
    /// `[lower, upper]` per joint (`lower <= upper`; infinite for no bound, else at most
    /// [`MAX_MAGNITUDE`] in magnitude, as every number of a robot file).
    pub position: Option<[[f64; 2]; 6]>,
    /// Largest `|joint'|` per joint (positive; infinite for no limit, else at most
    /// [`MAX_MAGNITUDE`]).
    pub velocity: Option<[f64; 6]>,
    /// Largest `|joint''|` per joint.
    pub acceleration: Option<[f64; 6]>,
    /// Largest `|joint'''|` per joint.
    pub jerk: Option<[f64; 6]>,
}

impl JointLimits {
    /// True when no limit is given.
    pub fn is_empty(&self) -> bool {
        self.position.is_none()
            && self.velocity.is_none()
            && self.acceleration.is_none()
            && self.jerk.is_none()
    }

    /// The bound on derivative `k` (1 velocity, 2 acceleration, 3 jerk), if given.
    pub fn derivative(&self, k: usize) -> Option<&[f64; 6]> {
        match k {
            1 => self.velocity.as_ref(),
            2 => self.acceleration.as_ref(),
            3 => self.jerk.as_ref(),
            _ => None,
        }
    }

    /// The allowed interval of derivative `k` of each joint (0 the position), if given:
    /// `[-bound, bound]` for the derivatives.
    pub fn bounds(&self, k: usize) -> Option<[[f64; 2]; 6]> {
        match k {
            0 => self.position,
            _ => self.derivative(k).map(|b| b.map(|x| [-x, x])),
        }
    }

    /// Which joints derivative `k` (0 the position) is checked for: a limit given with a
    /// finite end (all false where none is given, or every one is infinite).
    pub fn finite(&self, k: usize) -> [bool; 6] {
        let b = self.bounds(k);
        core::array::from_fn(|j| b.is_some_and(|b| b[j].iter().any(|x| x.is_finite())))
    }
}

/// An OPW robot: name, the seven lengths in metres, offsets, sign corrections, limits.
#[derive(Clone, Debug, PartialEq)]
pub struct OpwRobot {
    /// The robot's name.
    pub name: String,
    /// The seven lengths, in metres.
    pub parameters: OpwParameters<f64>,
    /// Joint offsets in rad (`q = sign * joint - offset`, as in [`OpwArm`]).
    pub offsets: [f64; 6],
    /// Sign corrections, +1 or -1.
    pub sign_corrections: [i8; 6],
    /// Joint limits (empty when the file has no `[limits]`).
    pub limits: JointLimits,
}

/// A robot file of either kind: a 3C chain (`[[joint]]` tables) or an OPW arm (`[opw]`).
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // one value per command run: no need to box
pub enum RobotFile {
    /// A 3C chain (three `[[joint]]` lines).
    Chain3C(Robot),
    /// A 6R OPW arm (an `[opw]` table).
    Opw(OpwRobot),
}

impl RobotFile {
    /// Parses a robot TOML of either kind: an `[opw]` table makes it an OPW arm,
    /// otherwise it is a 3C chain ([`Robot::from_toml_str`]).
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<RobotFile, FileError> {
        if Self::is_opw_toml(text, source_name)? {
            OpwRobot::from_toml_str(text, source_name).map(RobotFile::Opw)
        } else {
            Robot::from_toml_str(text, source_name).map(RobotFile::Chain3C)
        }
    }

    /// Reads a robot TOML file of either kind.
    pub fn from_file(path: impl AsRef<Path>) -> Result<RobotFile, FileError> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Whether a robot TOML has a top-level `[opw]` table (TOML syntax errors reported).
    pub fn is_opw_toml(text: &str, source_name: &str) -> Result<bool, FileError> {
        let text = super::error::strip_bom(text);
        let table: toml::Table =
            toml::from_str(text).map_err(|e| toml_error(source_name, text, e))?;
        Ok(table.contains_key("opw"))
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        match self {
            RobotFile::Chain3C(r) => &r.name,
            RobotFile::Opw(r) => &r.name,
        }
    }
}

fn fmt_f64(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else if x.is_nan() {
        "nan".to_string()
    } else if x > 0.0 {
        "inf".to_string()
    } else {
        "-inf".to_string()
    }
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| fmt_f64(*x)).collect();
    format!("[{}]", items.join(", "))
}

/// A spanned list of 6 numbers, checked for length and each value with `check`.
fn six(
    v: &Spanned<Vec<f64>>,
    text: &str,
    file: &str,
    quantity: &str,
    check: &dyn Fn(f64) -> Option<String>,
) -> Result<[f64; 6], FileError> {
    let pos = Some(line_column(text, v.span().start));
    let x = v.get_ref();
    if x.len() != 6 {
        return Err(FileError::quantity(
            file,
            quantity,
            format!("needs 6 values (joints 1 to 6), found {}", x.len()),
        )
        .at(pos));
    }
    for (i, &c) in x.iter().enumerate() {
        if let Some(m) = check(c) {
            return Err(
                FileError::quantity(file, quantity, format!("joint {}: {m}", i + 1)).at(pos),
            );
        }
    }
    Ok([x[0], x[1], x[2], x[3], x[4], x[5]])
}

impl OpwRobot {
    /// Parses and validates an OPW robot TOML (the `[opw]` table is required; the lengths
    /// are checked with [`OpwArm::new`], errors point at the value concerned).
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<OpwRobot, FileError> {
        let text = super::error::strip_bom(text);
        let file = source_name;
        let raw: OpwRobotRaw = toml::from_str(text).map_err(|e| toml_error(file, text, e))?;
        let at = |offset: usize| Some(line_column(text, offset));
        let name = raw.name.ok_or_else(|| {
            FileError::quantity(file, "name", "missing (give name = \"...\")").at(Some((1, 1)))
        })?;
        let opw = raw.opw.ok_or_else(|| {
            FileError::quantity(
                file,
                "opw",
                "missing: an OPW robot needs an [opw] table (unit, a1, a2, b, c1, c2, c3, c4)",
            )
            .at(Some((1, 1)))
        })?;
        let table_pos = at(opw.span().start);
        let o = opw.get_ref();
        let unit = o.unit.as_ref().ok_or_else(|| {
            FileError::quantity(
                file,
                "opw.unit",
                "missing: give the length unit, unit = \"mm\" or unit = \"m\"",
            )
            .at(table_pos)
        })?;
        let scale = match unit.get_ref().as_str() {
            "mm" => 1e-3,
            "m" => 1.0,
            u => {
                return Err(FileError::quantity(
                    file,
                    "opw.unit",
                    format!("unknown unit {u:?}: give \"mm\" or \"m\""),
                )
                .at(at(unit.span().start)))
            }
        };
        let fields = [
            ("a1", &o.a1),
            ("a2", &o.a2),
            ("b", &o.b),
            ("c1", &o.c1),
            ("c2", &o.c2),
            ("c3", &o.c3),
            ("c4", &o.c4),
        ];
        let mut len = [0.0; 7];
        let mut pos = [table_pos; 7];
        for (i, (key, v)) in fields.iter().enumerate() {
            let v = v.as_ref().ok_or_else(|| {
                FileError::quantity(
                    file,
                    format!("opw.{key}"),
                    format!("missing (give {key} = <length in {}>)", unit.get_ref()),
                )
                .at(table_pos)
            })?;
            pos[i] = at(v.span().start);
            if let Some(m) = magnitude_problem(*v.get_ref()) {
                return Err(FileError::quantity(file, format!("opw.{key}"), m).at(pos[i]));
            }
            len[i] = v.get_ref() * scale;
        }
        let offsets = match &o.offsets {
            None => [0.0; 6],
            Some(v) => six(v, text, file, "opw.offsets", &|x| {
                magnitude_problem(x).map(|m| format!("{m} (offsets are in rad)"))
            })?,
        };
        let signs = match &o.sign_corrections {
            None => [1.0; 6],
            Some(v) => six(v, text, file, "opw.sign_corrections", &|x| {
                (x != 1.0 && x != -1.0).then(|| format!("{} must be 1 or -1", short_number(x)))
            })?,
        };
        let sign_corrections = signs.map(|s| if s > 0.0 { 1i8 } else { -1 });
        let parameters = OpwParameters {
            a1: len[0],
            a2: len[1],
            b: len[2],
            c1: len[3],
            c2: len[4],
            c3: len[5],
            c4: len[6],
        };
        // The structural checks of the runtime, reported at the value concerned.
        if let Err(e) = OpwArm::new(parameters, offsets, sign_corrections) {
            let (quantity, p) = match &e {
                OpwError::NonPositiveC2 { .. } => ("opw.c2", pos[4]),
                OpwError::ZeroForearm { .. } => ("opw.a2/c3", pos[1].min(pos[5])),
                OpwError::NotFinite {
                    parameter: OpwParameter::Offset(_),
                } => ("opw.offsets", table_pos),
                OpwError::BadSignCorrection { .. } => ("opw.sign_corrections", table_pos),
                OpwError::NotFinite { .. } | OpwError::TooLong { .. } => ("opw", table_pos),
            };
            let message = match &e {
                OpwError::NonPositiveC2 { c2, min } => format!(
                    "c2 = {} {} ({c2:e} m) must be positive (at least {min:e} m): it is the \
                     length from joint 2 to joint 3",
                    c2 / scale,
                    unit.get_ref()
                ),
                OpwError::TooLong { total, max } => format!(
                    "the lengths' magnitudes sum to {:e} {} ({total:e} m), beyond {max:e} m, \
                     where the inverse's squares of squares of lengths would overflow: is the \
                     unit right?",
                    total / scale,
                    unit.get_ref()
                ),
                _ => e.to_string(),
            };
            return Err(FileError::quantity(file, quantity, message).at(p));
        }
        let limits = match &raw.limits {
            None => JointLimits::default(),
            Some(l) => parse_limits(l.get_ref(), text, file)?,
        };
        Ok(OpwRobot {
            name,
            parameters,
            offsets,
            sign_corrections,
            limits,
        })
    }

    /// Reads and validates an OPW robot TOML file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<OpwRobot, FileError> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The arm (re-checked, so a hand-built `OpwRobot` is safe too).
    pub fn arm(&self) -> Result<OpwArm<f64>, OpwError> {
        OpwArm::new(self.parameters, self.offsets, self.sign_corrections)
    }

    /// The robot as TOML in this module's format (lengths in metres, full precision).
    pub fn to_toml(&self) -> String {
        let p = &self.parameters;
        let mut s = format!(
            "name = {}\n\n[opw]\nunit = \"m\"\n",
            toml::Value::String(self.name.clone())
        );
        for (k, v) in [
            ("a1", p.a1),
            ("a2", p.a2),
            ("b", p.b),
            ("c1", p.c1),
            ("c2", p.c2),
            ("c3", p.c3),
            ("c4", p.c4),
        ] {
            s.push_str(&format!("{k} = {}\n", fmt_f64(v)));
        }
        s.push_str(&format!("offsets = {}\n", list(&self.offsets)));
        let signs: Vec<String> = self
            .sign_corrections
            .iter()
            .map(|x| x.to_string())
            .collect();
        s.push_str(&format!("sign_corrections = [{}]\n", signs.join(", ")));
        let l = &self.limits;
        if !l.is_empty() {
            s.push_str("\n[limits]\n");
            if let Some(pl) = &l.position {
                let items: Vec<String> = pl.iter().map(|r| list(r)).collect();
                s.push_str(&format!("position = [{}]\n", items.join(", ")));
            }
            for (k, v) in [
                ("velocity", &l.velocity),
                ("acceleration", &l.acceleration),
                ("jerk", &l.jerk),
            ] {
                if let Some(v) = v {
                    s.push_str(&format!("{k} = {}\n", list(v)));
                }
            }
        }
        s
    }
}

/// A limit beyond [`MAX_MAGNITUDE`] (the rule of every number in hmd's files: squares
/// and ratios of such values overflow): `inf` is allowed, it is no limit.
fn limit_magnitude_problem(x: f64) -> Option<String> {
    (x.is_finite() && x.abs() > MAX_MAGNITUDE).then(|| {
        format!(
            "{} (give inf for no limit)",
            magnitude_problem(x).unwrap_or_default()
        )
    })
}

fn parse_limits(l: &LimitsRaw, text: &str, file: &str) -> Result<JointLimits, FileError> {
    let position = match &l.position {
        None => None,
        Some(v) => {
            let pos = Some(line_column(text, v.span().start));
            let x = v.get_ref();
            if x.len() != 6 {
                return Err(FileError::quantity(
                    file,
                    "limits.position",
                    format!(
                        "needs 6 [lower, upper] pairs (joints 1 to 6), found {}",
                        x.len()
                    ),
                )
                .at(pos));
            }
            let mut out = [[0.0; 2]; 6];
            for (i, r) in x.iter().enumerate() {
                let bad = |m: String| {
                    Err(FileError::quantity(
                        file,
                        "limits.position",
                        format!("joint {}: {m}", i + 1),
                    )
                    .at(pos))
                };
                if r.len() != 2 {
                    return bad(format!("needs [lower, upper], found {} values", r.len()));
                }
                for (end, x) in [("lower", r[0]), ("upper", r[1])] {
                    if let Some(m) = limit_magnitude_problem(x) {
                        return bad(format!("{end} {m}"));
                    }
                }
                if r[0].is_nan()
                    || r[1].is_nan()
                    || r[0] > r[1]
                    || r[0] == f64::INFINITY
                    || r[1] == f64::NEG_INFINITY
                {
                    return bad(format!(
                        "[{}, {}] is not an interval (lower <= upper, rad)",
                        short_number(r[0]),
                        short_number(r[1])
                    ));
                }
                out[i] = [r[0], r[1]];
            }
            Some(out)
        }
    };
    let bound = |v: &Option<Spanned<Vec<f64>>>, q: &str| -> Result<Option<[f64; 6]>, FileError> {
        v.as_ref()
            .map(|v| {
                six(v, text, file, q, &|x| {
                    if x.is_nan() || x <= 0.0 {
                        Some(format!("{} must be positive", short_number(x)))
                    } else {
                        limit_magnitude_problem(x)
                    }
                })
            })
            .transpose()
    };
    Ok(JointLimits {
        position,
        velocity: bound(&l.velocity, "limits.velocity")?,
        acceleration: bound(&l.acceleration, "limits.acceleration")?,
        jerk: bound(&l.jerk, "limits.jerk")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const KUKA: &str = r#"name = "kr6"
[opw]
unit = "mm"
a1 = 25
a2 = -35
b = 0
c1 = 400
c2 = 315
c3 = 365
c4 = 80
offsets = [0, -1.5707963267948966, 0, 0, 0, 0]
sign_corrections = [-1, 1, 1, -1, 1, -1]

[limits]
position = [[-2.9, 2.9], [-3.3, 0.7], [-2.0, 2.7], [-3.2, 3.2], [-2.0, 2.0], [-6.1, 6.1]]
velocity = [6.2, 5.2, 6.2, 6.6, 6.7, 10.7]
"#;

    fn err(text: &str) -> String {
        OpwRobot::from_toml_str(text, "arm.toml")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn reads_mm_and_converts_to_metres() {
        let r = OpwRobot::from_toml_str(KUKA, "arm.toml").unwrap();
        assert_eq!(r.name, "kr6");
        let p = r.parameters;
        assert_eq!((p.a1, p.a2, p.b, p.c1), (0.025, -0.035, 0.0, 0.4));
        assert_eq!((p.c2, p.c3, p.c4), (0.315, 0.365, 0.08));
        assert_eq!(r.sign_corrections, [-1, 1, 1, -1, 1, -1]);
        assert_eq!(r.offsets[1], -std::f64::consts::FRAC_PI_2);
        assert_eq!(r.limits.velocity.unwrap()[5], 10.7);
        assert_eq!(r.limits.position.unwrap()[1], [-3.3, 0.7]);
        assert!(r.limits.acceleration.is_none());
        assert!(r.arm().is_ok());
        // Round trip through to_toml (metres), exactly.
        let again = OpwRobot::from_toml_str(&r.to_toml(), "x").unwrap();
        assert_eq!(again, r);
        // RobotFile picks the kind.
        assert!(matches!(
            RobotFile::from_toml_str(KUKA, "arm.toml").unwrap(),
            RobotFile::Opw(_)
        ));
    }

    #[test]
    fn metres_and_defaults() {
        let t = "name = \"x\"\n[opw]\nunit = \"m\"\na1 = 0.1\na2 = -0.135\nb = 0.0\nc1 = 0.615\nc2 = 0.705\nc3 = 0.755\nc4 = 0.085\n";
        let r = OpwRobot::from_toml_str(t, "x.toml").unwrap();
        assert_eq!(r.parameters.c3, 0.755);
        assert_eq!(r.offsets, [0.0; 6]);
        assert_eq!(r.sign_corrections, [1; 6]);
        assert!(r.limits.is_empty());
        assert_eq!(OpwRobot::from_toml_str(&r.to_toml(), "x").unwrap(), r);
    }

    #[test]
    fn missing_and_unknown_keys() {
        let e = err(&KUKA.replacen("unit = \"mm\"\n", "", 1));
        assert!(e.starts_with("arm.toml:2:1: opw.unit: missing"), "{e}");
        let e = err(&KUKA.replacen("unit = \"mm\"", "unit = \"inch\"", 1));
        assert!(
            e.starts_with("arm.toml:3:8: opw.unit: unknown unit \"inch\""),
            "{e}"
        );
        let e = err(&KUKA.replacen("c3 = 365\n", "", 1));
        assert!(e.starts_with("arm.toml:2:1: opw.c3: missing"), "{e}");
        let e = err(&KUKA.replacen("c3 = 365", "c33 = 365", 1));
        assert!(e.starts_with("arm.toml:9:1:") && e.contains("c33"), "{e}");
        let e = err(&KUKA.replacen("name = \"kr6\"\n", "", 1));
        assert!(e.starts_with("arm.toml:1:1: name: missing"), "{e}");
        let e = err("name = \"x\"\n");
        assert!(e.contains("opw: missing"), "{e}");
    }

    #[test]
    fn bad_values_name_the_quantity_and_position() {
        let e = err(&KUKA.replacen("c2 = 315", "c2 = -315", 1));
        assert!(e.starts_with("arm.toml:8:6: opw.c2: c2 = -315 mm"), "{e}");
        let e = err(&KUKA
            .replacen("a2 = -35", "a2 = 0", 1)
            .replacen("c3 = 365", "c3 = 0", 1));
        assert!(e.starts_with("arm.toml:5:6: opw.a2/c3:"), "{e}");
        let e = err(&KUKA.replacen("c1 = 400", "c1 = nan", 1));
        assert!(
            e.starts_with("arm.toml:7:6: opw.c1: is NaN (not finite)"),
            "{e}"
        );
        let e = err(&KUKA.replacen("a1 = 25", "a1 = \"25\"", 1));
        assert!(
            e.starts_with("arm.toml:4:") && e.contains("TOML syntax error"),
            "{e}"
        );
        let e = err(&KUKA.replacen("[-1, 1, 1, -1, 1, -1]", "[-1, 1, 1, -1, 1]", 1));
        assert!(
            e.starts_with("arm.toml:12:20: opw.sign_corrections: needs 6 values"),
            "{e}"
        );
        let e = err(&KUKA.replacen("[-1, 1, 1, -1, 1, -1]", "[-1, 1, 2, -1, 1, 1]", 1));
        assert!(
            e.contains("opw.sign_corrections: joint 3: 2 must be 1 or -1"),
            "{e}"
        );
        let e = err(&KUKA.replacen("-1.5707963267948966, 0, 0, 0, 0]", "inf, 0, 0, 0, 0]", 1));
        assert!(
            e.starts_with(
                "arm.toml:11:11: opw.offsets: joint 2: is inf (not finite) (offsets are in rad)"
            ),
            "{e}"
        );
    }

    #[test]
    fn bad_limits() {
        let e = err(&KUKA.replacen("[-3.3, 0.7]", "[0.7, -3.3]", 1));
        assert!(
            e.starts_with(
                "arm.toml:15:12: limits.position: joint 2: [0.7, -3.3] is not an interval"
            ),
            "{e}"
        );
        let e = err(&KUKA.replacen("[-3.3, 0.7]", "[-3.3]", 1));
        assert!(
            e.contains("limits.position: joint 2: needs [lower, upper]"),
            "{e}"
        );
        let e = err(&KUKA.replacen("6.7, 10.7]", "0, 10.7]", 1));
        assert!(
            e.starts_with("arm.toml:16:12: limits.velocity: joint 5: 0 must be positive"),
            "{e}"
        );
        let e = err(&KUKA.replacen("velocity", "speed", 1));
        assert!(e.starts_with("arm.toml:16:") && e.contains("speed"), "{e}");
        let t = format!("{KUKA}jerk = [1, 2, 3]\n");
        assert!(err(&t).contains("limits.jerk: needs 6 values"));
    }

    #[test]
    fn a_3c_file_is_a_chain() {
        let t = "name = \"c\"\n[[joint]]\ndirection = [1.0, 0.0, 0.0]\nmoment = [0.0, 0.0, 1.0]\n\
                 [[joint]]\ndirection = [0.0, 1.0, 0.0]\nmoment = [0.0, 0.0, 0.0]\n\
                 [[joint]]\ndirection = [0.0, 0.0, 1.0]\nmoment = [1.0, 0.0, 0.0]\n";
        assert!(matches!(
            RobotFile::from_toml_str(t, "c.toml").unwrap(),
            RobotFile::Chain3C(_)
        ));
        let e = RobotFile::from_toml_str("name = [", "c.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("c.toml:1:") && e.contains("TOML syntax error"),
            "{e}"
        );
    }
}
