//! The file formats of DESIGN.md ("Robot and target files"): robot TOML, HMD numbers,
//! targets and joints in JSON; and the trajectory path TOML ([`path`]).
//!
//! Every loader returns a [`FileError`] whose `Display` names the file and, for TOML
//! (all errors) and JSON syntax errors, the line and column; for a wrong quantity it
//! names the joint (1-based) or the quantity (`target[1][2].du`, `pose_derivatives[0]`).

use hmd_runtime::nalgebra::Matrix4;
use hmd_runtime::{Chain3C, ChainError, DualTensor, Hmd, HyperState, Line, LineError, MAX_ORDER};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;
use toml::Spanned;

pub mod path;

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
    fn new(file: &str, position: Option<(usize, usize)>, kind: FileErrorKind) -> Self {
        FileError {
            file: file.to_string(),
            position,
            kind,
        }
    }

    fn quantity(file: &str, quantity: impl Into<String>, message: impl Into<String>) -> Self {
        Self::new(
            file,
            None,
            FileErrorKind::Quantity {
                quantity: quantity.into(),
                message: message.into(),
            },
        )
    }

    fn joint(file: &str, joint: usize, quantity: &str, message: impl Into<String>) -> Self {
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

    fn at(mut self, position: Option<(usize, usize)>) -> Self {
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

fn json_error(file: &str, e: serde_json::Error) -> FileError {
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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotRaw {
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
    #[serde(default)]
    joint: Vec<Spanned<JointRaw>>,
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
        let raw: RobotRaw = toml::from_str(text).map_err(|e| toml_error(source_name, text, e))?;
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
        }
        Ok(Robot { name, lines })
    }

    /// Parses and validates a robot TOML: each line, and the Main Theorem's axis
    /// conditions `u2 x u1 != 0`, `u2 x u3 != 0` (via [`Chain3C::new`]).
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Robot, FileError> {
        let robot = Self::parse_lines(text, source_name)?;
        if let Err(e) = Chain3C::new(robot.lines) {
            // Point at the direction of the second joint named by the error.
            let pos = match &e {
                ChainError::ParallelAxes { first, second, .. } => {
                    let _ = first;
                    direction_position(text, *second)
                }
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

/// Position of the `direction` of joint `j` (1-based), for chain errors.
fn direction_position(text: &str, j: usize) -> Option<(usize, usize)> {
    let raw: RobotRaw = toml::from_str(text).ok()?;
    let d = raw.joint.get(j - 1)?.get_ref().direction.as_ref()?;
    Some(line_column(text, d.span().start))
}

/// An HMD number in JSON: `{"re": [c0, c1, ...], "du": [c0, c1, ...]}`, Taylor
/// coefficients; the order is the length minus one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HmdJson {
    /// Coefficients of the real part (for a joint: the angle alpha).
    pub re: Vec<f64>,
    /// Coefficients of the dual part (for a joint: the translation d).
    pub du: Vec<f64>,
}

impl HmdJson {
    /// From an HMD number.
    pub fn from_hmd<const K: usize>(h: &Hmd<f64, K>) -> Self {
        HmdJson {
            re: h.re.c.to_vec(),
            du: h.du.c.to_vec(),
        }
    }

    /// The HMD number, if it has exactly K coefficients in each part.
    pub fn to_hmd<const K: usize>(&self) -> Option<Hmd<f64, K>> {
        let re: [f64; K] = self.re.as_slice().try_into().ok()?;
        let du: [f64; K] = self.du.as_slice().try_into().ok()?;
        Some(Hmd::from_coefficients(re, du))
    }

    /// The order, after checking equal, non-empty lengths and finite coefficients.
    pub fn order(&self) -> Result<usize, String> {
        if self.re.is_empty() {
            return Err("re is empty: an HMD number needs at least one coefficient".into());
        }
        if self.re.len() != self.du.len() {
            return Err(format!(
                "re has {} coefficients but du has {} (both lengths are the order plus one)",
                self.re.len(),
                self.du.len()
            ));
        }
        for (part, v) in [("re", &self.re), ("du", &self.du)] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("{part}[{k}] is not finite"));
            }
        }
        let order = self.re.len() - 1;
        if order > MAX_ORDER {
            return Err(format!(
                "order {order} ({} coefficients) is not supported: at most order {MAX_ORDER}",
                order + 1
            ));
        }
        Ok(order)
    }
}

/// The largest coefficient magnitude a target may have (beyond it the orthogonality test
/// of `HyperState::from_tensor` cannot be evaluated in `f64`).
pub const MAX_TARGET_COEFFICIENT: f64 = 1e100;

/// The two forms of a target file.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetData {
    /// `{"target": [[h, h, h], [h, h, h], [h, h, h]]}`: the HMD tensor, row major.
    Tensor(Box<[[HmdJson; 3]; 3]>),
    /// `{"pose_derivatives": [g, g', ...]}`: 4 x 4 homogeneous matrices.
    PoseDerivatives(Vec<Matrix4<f64>>),
}

/// A target file: the hyper-state to reach, of order `order`.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetFile {
    /// The file's name.
    pub file: String,
    /// The order n (K = n + 1 coefficients).
    pub order: usize,
    /// The data as read.
    pub data: TargetData,
}

#[derive(Deserialize)]
struct TargetRaw {
    order: Option<usize>,
    target: Option<Vec<Vec<HmdJson>>>,
    pose_derivatives: Option<Vec<Vec<Vec<f64>>>>,
}

impl TargetFile {
    /// Parses a target JSON (either form of DESIGN.md); the order is read from the lengths.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<TargetFile, FileError> {
        let file = source_name;
        let raw: TargetRaw = serde_json::from_str(text).map_err(|e| json_error(file, e))?;
        let (order, data) = match (raw.target, raw.pose_derivatives) {
            (Some(_), Some(_)) => {
                return Err(FileError::quantity(
                    file,
                    "target/pose_derivatives",
                    "give either \"target\" or \"pose_derivatives\", not both",
                ))
            }
            (None, None) => {
                return Err(FileError::quantity(
                    file,
                    "target",
                    "missing: give {\"target\": [[h, h, h], [h, h, h], [h, h, h]]} \
                     or {\"pose_derivatives\": [g, g', ...]}",
                ))
            }
            (Some(t), None) => {
                if t.len() != 3 {
                    return Err(FileError::quantity(
                        file,
                        "target",
                        format!("needs 3 rows of 3 HMD numbers, found {} rows", t.len()),
                    ));
                }
                let mut order: Option<usize> = None;
                for (i, row) in t.iter().enumerate() {
                    if row.len() != 3 {
                        return Err(FileError::quantity(
                            file,
                            format!("target[{i}]"),
                            format!("needs 3 HMD numbers, found {}", row.len()),
                        ));
                    }
                    for (j, h) in row.iter().enumerate() {
                        let q = format!("target[{i}][{j}]");
                        let n = h.order().map_err(|m| FileError::quantity(file, &q, m))?;
                        match order {
                            None => order = Some(n),
                            Some(o) if o != n => {
                                return Err(FileError::quantity(
                                    file,
                                    q,
                                    format!(
                                        "has order {n} ({} coefficients) but target[0][0] has \
                                         order {o}: all entries need the same length",
                                        n + 1
                                    ),
                                ))
                            }
                            _ => {}
                        }
                    }
                }
                let mut rows = t.into_iter().map(|r| {
                    let mut r = r.into_iter();
                    [(); 3].map(|_| {
                        r.next().unwrap_or(HmdJson {
                            re: vec![],
                            du: vec![],
                        })
                    })
                });
                let tensor = [(); 3].map(|_| {
                    rows.next().unwrap_or_else(|| {
                        [(); 3].map(|_| HmdJson {
                            re: vec![],
                            du: vec![],
                        })
                    })
                });
                (order.unwrap_or(0), TargetData::Tensor(Box::new(tensor)))
            }
            (None, Some(g)) => {
                if g.is_empty() {
                    return Err(FileError::quantity(
                        file,
                        "pose_derivatives",
                        "is empty: give at least the pose g (order 0)",
                    ));
                }
                if g.len() > MAX_ORDER + 1 {
                    return Err(FileError::quantity(
                        file,
                        "pose_derivatives",
                        format!(
                            "{} matrices means order {}: at most order {MAX_ORDER} is supported",
                            g.len(),
                            g.len() - 1
                        ),
                    ));
                }
                let mut mats = Vec::with_capacity(g.len());
                for (k, m) in g.iter().enumerate() {
                    let q = format!("pose_derivatives[{k}]");
                    if m.len() != 4 || m.iter().any(|r| r.len() != 4) {
                        return Err(FileError::quantity(
                            file,
                            q,
                            "needs a 4 x 4 matrix given as 4 rows of 4 numbers",
                        ));
                    }
                    if m.iter().flatten().any(|x| !x.is_finite()) {
                        return Err(FileError::quantity(
                            file,
                            q,
                            "has a value that is not finite",
                        ));
                    }
                    mats.push(Matrix4::from_fn(|i, j| m[i][j]));
                }
                (g.len() - 1, TargetData::PoseDerivatives(mats))
            }
        };
        if let Some(declared) = raw.order {
            if declared != order {
                return Err(FileError::quantity(
                    file,
                    "order",
                    format!("is {declared}, but the coefficients give order {order}"),
                ));
            }
        }
        Ok(TargetFile {
            file: file.to_string(),
            order,
            data,
        })
    }

    /// Reads a target JSON file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<TargetFile, FileError> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_json_str(&text, &path.display().to_string())
    }

    /// The validated hyper-state (orthogonal, proper); `K` must be `order + 1`.
    pub fn hyper_state<const K: usize>(&self) -> Result<HyperState<K>, FileError> {
        if K != self.order + 1 {
            return Err(FileError::quantity(
                &self.file,
                "order",
                format!("is {}, expected {}", self.order, K - 1),
            ));
        }
        let q = match self.data {
            TargetData::Tensor(_) => "target",
            TargetData::PoseDerivatives(_) => "pose_derivatives",
        };
        // HyperState's orthogonality tolerance scales with the largest coefficient squared,
        // which overflows beyond ~1e154: refuse such targets here instead.
        let largest = match &self.data {
            TargetData::Tensor(t) => t
                .iter()
                .flatten()
                .flat_map(|h| h.re.iter().chain(&h.du))
                .fold(0.0f64, |m, x| m.max(x.abs())),
            TargetData::PoseDerivatives(g) => g
                .iter()
                .flat_map(|m| m.iter())
                .fold(0.0f64, |m, x| m.max(x.abs())),
        };
        if largest > MAX_TARGET_COEFFICIENT {
            return Err(FileError::quantity(
                &self.file,
                q,
                format!(
                    "a coefficient of magnitude {largest:e} exceeds {MAX_TARGET_COEFFICIENT:e}: \
                     not a pose of a rigid body"
                ),
            ));
        }
        let result = match &self.data {
            TargetData::Tensor(t) => {
                let mut tensor = DualTensor::<f64, K>::zero();
                for (i, (out, row)) in tensor.0.iter_mut().zip(t.iter()).enumerate() {
                    for (j, (o, h)) in out.iter_mut().zip(row).enumerate() {
                        *o = h.to_hmd::<K>().ok_or_else(|| {
                            FileError::quantity(
                                &self.file,
                                format!("target[{i}][{j}]"),
                                format!(
                                    "has order {}, expected {}",
                                    h.re.len().saturating_sub(1),
                                    K - 1
                                ),
                            )
                        })?;
                    }
                }
                HyperState::from_tensor(tensor)
            }
            TargetData::PoseDerivatives(g) => HyperState::from_pose_derivatives(g),
        };
        result.map_err(|e| FileError::quantity(&self.file, q, e.to_string()))
    }
}

/// A joints file `{"joints": [h, h, h]}`: joint hyper-states base to tip.
#[derive(Clone, Debug, PartialEq)]
pub struct JointsFile {
    /// The file's name.
    pub file: String,
    /// The order n.
    pub order: usize,
    /// The three joints as read (`re` angle, `du` translation).
    pub joints: [HmdJson; 3],
}

#[derive(Deserialize)]
struct JointsRaw {
    joints: Option<Vec<HmdJson>>,
}

impl JointsFile {
    /// Parses a joints JSON; the order is read from the lengths.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<JointsFile, FileError> {
        let file = source_name;
        let raw: JointsRaw = serde_json::from_str(text).map_err(|e| json_error(file, e))?;
        let joints = raw.joints.ok_or_else(|| {
            FileError::quantity(file, "joints", "missing: give {\"joints\": [h, h, h]}")
        })?;
        if joints.len() != 3 {
            return Err(FileError::quantity(
                file,
                "joints",
                format!("needs 3 HMD numbers (base to tip), found {}", joints.len()),
            ));
        }
        let mut order = 0;
        for (i, h) in joints.iter().enumerate() {
            let n = h
                .order()
                .map_err(|m| FileError::joint(file, i + 1, "re/du", m))?;
            if i == 0 {
                order = n;
            } else if n != order {
                return Err(FileError::joint(
                    file,
                    i + 1,
                    "re/du",
                    format!("has order {n} but joint 1 has order {order}: all joints need the same length"),
                ));
            }
        }
        let mut it = joints.into_iter();
        let joints = [(); 3].map(|_| {
            it.next().unwrap_or(HmdJson {
                re: vec![],
                du: vec![],
            })
        });
        Ok(JointsFile {
            file: file.to_string(),
            order,
            joints,
        })
    }

    /// Reads a joints JSON file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<JointsFile, FileError> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_json_str(&text, &path.display().to_string())
    }

    /// The joints as HMD numbers; `K` must be `order + 1`.
    pub fn hmd<const K: usize>(&self) -> Result<[Hmd<f64, K>; 3], FileError> {
        let mut out = [Hmd::zero(); 3];
        for (i, j) in self.joints.iter().enumerate() {
            out[i] = j.to_hmd::<K>().ok_or_else(|| {
                FileError::joint(
                    &self.file,
                    i + 1,
                    "re/du",
                    format!(
                        "has order {}, expected {}",
                        j.re.len().saturating_sub(1),
                        K - 1
                    ),
                )
            })?;
        }
        Ok(out)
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
    fn missing_file() {
        let e = Robot::from_file("/nonexistent/robot.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("/nonexistent/robot.toml: cannot read the file"),
            "{e}"
        );
    }

    const TARGET: &str = r#"{"target": [
  [{"re": [1, 0], "du": [0, 0]}, {"re": [0, 0], "du": [0, 0]}, {"re": [0, 0], "du": [0, 0]}],
  [{"re": [0, 0], "du": [0, 0]}, {"re": [1, 0], "du": [0, 0]}, {"re": [0, 0], "du": [0, 0]}],
  [{"re": [0, 0], "du": [0, 0]}, {"re": [0, 0], "du": [0, 0]}, {"re": [1, 0], "du": [0, 0]}]
]}"#;

    fn terr(text: &str) -> String {
        TargetFile::from_json_str(text, "t.json")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn reads_a_tensor_target() {
        let t = TargetFile::from_json_str(TARGET, "t.json").unwrap();
        assert_eq!(t.order, 1);
        let h = t.hyper_state::<2>().unwrap();
        assert_eq!(h.tensor(), &DualTensor::identity());
        assert!(t
            .hyper_state::<3>()
            .unwrap_err()
            .to_string()
            .contains("order"));
    }

    #[test]
    fn target_errors() {
        let e = terr(&TARGET.replacen("[1, 0], \"du\": [0, 0]", "[1, 0], \"du\": [0]", 1));
        assert!(
            e.contains("t.json: target[0][0]: re has 2 coefficients but du has 1"),
            "{e}"
        );
        let e = terr(&TARGET.replacen(
            "{\"re\": [0, 0], \"du\": [0, 0]}",
            "{\"re\": [0], \"du\": [0]}",
            1,
        ));
        assert!(e.contains("target[0][1]: has order 0"), "{e}");
        let e = terr(&TARGET.replacen("[1, 0], \"du\"", "[1, 0,], \"du\"", 1));
        assert!(
            e.starts_with("t.json:2:") && e.contains("JSON syntax error"),
            "{e}"
        );
        let e = terr("{\"target\": [[]]}");
        assert!(e.contains("target: needs 3 rows"), "{e}");
        let e = terr(&TARGET.replacen("{\"target\"", "{\"order\": 2, \"target\"", 1));
        assert!(
            e.contains("t.json: order: is 2, but the coefficients give order 1"),
            "{e}"
        );
        let e = terr("{}");
        assert!(e.contains("t.json: target: missing"), "{e}");
        let e = terr("{\"target\": [], \"pose_derivatives\": []}");
        assert!(e.contains("not both"), "{e}");
        let t = TargetFile::from_json_str(
            &TARGET.replacen("[1, 0], \"du\": [0, 0]", "[2, 0], \"du\": [0, 0]", 1),
            "t.json",
        )
        .unwrap();
        let e2 = t.hyper_state::<2>().unwrap_err().to_string();
        assert!(
            e2.contains("t.json: target: target is not orthogonal"),
            "{e2}"
        );
        let huge = TargetFile::from_json_str(
            &TARGET.replacen("[1, 0], \"du\"", "[1e300, 0], \"du\"", 1),
            "t.json",
        )
        .unwrap();
        let e2 = huge.hyper_state::<2>().unwrap_err().to_string();
        assert!(
            e2.contains("t.json: target: a coefficient of magnitude 1e300"),
            "{e2}"
        );
        let e = terr(&TARGET.replacen("\"re\": [1, 0]", "\"re\": [1, 0], \"rx\": 1", 1));
        assert!(e.contains("rx"), "{e}");
        let long = format!(
            "{{\"target\": [[{{\"re\": {:?}, \"du\": {:?}}}]]}}",
            [0.0; 12], [0.0; 12]
        );
        assert!(terr(&long).contains("target: needs 3 rows"));
    }

    #[test]
    fn pose_derivatives() {
        let g0 = "[[1,0,0,1],[0,1,0,2],[0,0,1,3],[0,0,0,1]]";
        let g1 = "[[0,-1,0,0],[1,0,0,0],[0,0,0,0.5],[0,0,0,0]]";
        let t =
            TargetFile::from_json_str(&format!("{{\"pose_derivatives\": [{g0}, {g1}]}}"), "p.json")
                .unwrap();
        assert_eq!(t.order, 1);
        let h = t.hyper_state::<2>().unwrap();
        let g = h.pose_derivatives();
        assert!((g[1][(1, 0)] - 1.0).abs() < 1e-12 && (g[1][(2, 3)] - 0.5).abs() < 1e-12);
        let bad = format!("{{\"pose_derivatives\": [{g0}, [[0,0,0]]]}}");
        assert!(TargetFile::from_json_str(&bad, "p.json")
            .unwrap_err()
            .to_string()
            .contains("p.json: pose_derivatives[1]: needs a 4 x 4 matrix"));
        let nh = "[[1,0,0,1],[0,1,0,2],[0,0,1,3],[0,0,1,1]]";
        let t = TargetFile::from_json_str(&format!("{{\"pose_derivatives\": [{nh}]}}"), "p.json")
            .unwrap();
        let e = t.hyper_state::<1>().unwrap_err().to_string();
        assert!(
            e.contains("p.json: pose_derivatives: pose derivative 0"),
            "{e}"
        );
        assert!(TargetFile::from_json_str("{\"pose_derivatives\": []}", "p.json").is_err());
    }

    #[test]
    fn joints_files() {
        let j = JointsFile::from_json_str(
            r#"{"joints": [{"re": [1, 2], "du": [3, 4]}, {"re": [0, 0], "du": [0, 0]}, {"re": [0, 1], "du": [0, 0]}]}"#,
            "j.json",
        )
        .unwrap();
        assert_eq!(j.order, 1);
        let h = j.hmd::<2>().unwrap();
        assert_eq!(h[0].du.c, [3.0, 4.0]);
        assert!(j.hmd::<3>().is_err());
        let e = JointsFile::from_json_str(
            r#"{"joints": [{"re": [1, 2], "du": [3, 4]}, {"re": [0], "du": [0]}, {"re": [0, 1], "du": [0, 0]}]}"#,
            "j.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("j.json: joint 2: re/du: has order 0"), "{e}");
        let e = JointsFile::from_json_str(r#"{"joints": [{"re": [1], "du": [3]}]}"#, "j.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("joints: needs 3"), "{e}");
        let e = JointsFile::from_json_str(r#"{"joints": [{"re": [], "du": []}, 1, 2]}"#, "j.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("j.json:1:") && e.contains("JSON syntax error"),
            "{e}"
        );
        let e = JointsFile::from_json_str(
            r#"{"joints": [{"re": [], "du": []}, {"re": [], "du": []}, {"re": [], "du": []}]}"#,
            "j.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("joint 1: re/du: re is empty"), "{e}");
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 0), (1, 1));
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(line_column("ab", 99), (1, 3));
    }
}
