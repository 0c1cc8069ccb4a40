//! Trajectory path files (TOML): a smooth end-effector motion for `hmd trajectory`.
//!
//! ```toml
//! description = "optional text"
//! duration = 2.0                 # seconds, > 0
//! time_law = "minimum_jerk"      # linear | cubic | quintic (= minimum_jerk) | septic
//! [start]                        # optional; default: the home pose (identity)
//! joints = [[0.3, 0.0], [-1.2, 0.1], [0.8, 0.0]]   # [alpha, d] per joint: g0 = FK
//! # or, for an OPW arm: joints = [q1, q2, q3, q4, q5, q6] (rad, joint values as `hmd fk`)
//! # or: position = [x, y, z] and rotation = [[..], [..], [..]] (rows) or
//! #     axis_angle = [x, y, z, angle]; each optional (zero, identity)
//! [[screw]]                      # one or more, applied together
//! direction = [0.0, 0.0, 1.0]    # the screw axis, a line of the base frame
//! point = [0.2, 0.0, 0.0]        # or moment = [..]
//! angle = 0.6                    # total rotation about the axis [rad]
//! distance = 0.1                 # total translation along the axis
//! ```
//!
//! The pose at time t in `[0, duration]` is `g(t) = S1(s) S2(s) ... Sm(s) g0`, where
//! `Si(s) = exp(s (angle_i + eps0 distance_i) Li)` is the screw motion about line `Li`
//! (the same exponential as a cylindrical joint, Eq. 17) and `s = s(t / duration)` the
//! time law, rising from 0 to 1. Poses are displacements from the robot's home
//! configuration, in the base frame, as for the targets of `hmd solve`.

use super::error::{
    line_column, magnitude_problem, read_file, short_number, spanned_line, toml_error, vec3,
    FileError, FileErrorKind,
};
use hmd_runtime::nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use hmd_runtime::{Chain3C, DualTensor, Hmd, HyperState, Line, Multidual, OpwArm, TargetError};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// The largest number of `[[screw]]` tables of a path file (each sample of a trajectory
/// multiplies all of them).
pub const MAX_SCREWS: usize = 1000;

/// The time law `s(tau)`, `tau = t / duration`, rising from `s(0) = 0` to `s(1) = 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeLaw {
    /// `s = tau` (constant speed; jumps in velocity at the ends).
    Linear,
    /// `s = 3 tau^2 - 2 tau^3` (rest to rest in velocity).
    Cubic,
    /// `s = 10 tau^3 - 15 tau^4 + 6 tau^5`, the minimum-jerk rest-to-rest profile.
    Quintic,
    /// `s = 35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7` (rest to rest up to jerk).
    Septic,
}

impl TimeLaw {
    /// Polynomial coefficients of `s(tau)`, constant term first.
    pub fn coefficients(self) -> &'static [f64] {
        match self {
            TimeLaw::Linear => &[0.0, 1.0],
            TimeLaw::Cubic => &[0.0, 0.0, 3.0, -2.0],
            TimeLaw::Quintic => &[0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
            TimeLaw::Septic => &[0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0],
        }
    }

    /// `s(tau)` in HMD arithmetic (Horner's scheme), so its time derivatives come with it.
    pub fn eval<const K: usize>(self, tau: &Hmd<f64, K>) -> Hmd<f64, K> {
        let c = self.coefficients();
        let mut acc = Hmd::constant(c[c.len() - 1]);
        for &ci in c.iter().rev().skip(1) {
            acc = acc.mul_hmd(tau) + Hmd::constant(ci);
        }
        acc
    }

    fn parse(name: &str) -> Option<TimeLaw> {
        Some(match name {
            "linear" => TimeLaw::Linear,
            "cubic" => TimeLaw::Cubic,
            "quintic" | "minimum_jerk" => TimeLaw::Quintic,
            "septic" => TimeLaw::Septic,
            _ => return None,
        })
    }
}

/// Where the path starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StartPose {
    /// The forward kinematics of these joint values `[alpha, d]`, base to tip (3C chain).
    Joints([[f64; 2]; 3]),
    /// The forward kinematics of these six joint angles (an OPW arm; rad, joint values
    /// with sign corrections and offsets as in `hmd fk`).
    Angles([f64; 6]),
    /// An explicit pose: rotation (rows) and position.
    Pose {
        /// Rotation matrix, rows.
        rotation: [[f64; 3]; 3],
        /// Position.
        position: [f64; 3],
    },
}

/// One screw motion of a path: `angle` about and `distance` along `line` at `s = 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Screw {
    /// The screw axis in the base frame.
    pub line: Line<f64>,
    /// Total rotation, in rad.
    pub angle: f64,
    /// Total translation along the axis.
    pub distance: f64,
}

/// A path file.
#[derive(Clone, Debug, PartialEq)]
pub struct PathSpec {
    /// Duration, in s.
    pub duration: f64,
    /// The time law.
    pub time_law: TimeLaw,
    /// The start pose.
    pub start: StartPose,
    /// The screw motions, applied together (`S1 S2 ... Sm g0`).
    pub screws: Vec<Screw>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PathRaw {
    #[allow(dead_code)]
    description: Option<String>,
    duration: Option<Spanned<f64>>,
    time_law: Option<Spanned<String>>,
    start: Option<Spanned<StartRaw>>,
    #[serde(default)]
    screw: Vec<Spanned<ScrewRaw>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StartRaw {
    joints: Option<Spanned<toml::Value>>,
    position: Option<Spanned<Vec<f64>>>,
    rotation: Option<Spanned<Vec<Vec<f64>>>>,
    axis_angle: Option<Spanned<Vec<f64>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScrewRaw {
    direction: Option<Spanned<Vec<f64>>>,
    moment: Option<Spanned<Vec<f64>>>,
    point: Option<Spanned<Vec<f64>>>,
    angle: Option<Spanned<f64>>,
    distance: Option<Spanned<f64>>,
}

fn q(file: &str, text: &str, at: usize, quantity: &str, message: impl Into<String>) -> FileError {
    FileError {
        file: file.to_string(),
        position: Some(line_column(text, at)),
        kind: FileErrorKind::Quantity {
            quantity: quantity.to_string(),
            message: message.into(),
        },
    }
}

impl PathSpec {
    /// Parses and validates a path TOML.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<PathSpec, FileError> {
        let text = super::error::strip_bom(text);
        let file = source_name;
        let raw: PathRaw = toml::from_str(text).map_err(|e| toml_error(file, text, e))?;
        let duration = raw.duration.ok_or_else(|| {
            q(
                file,
                text,
                0,
                "duration",
                "missing (give duration = seconds)",
            )
        })?;
        let d = *duration.get_ref();
        if !(d.is_finite() && d > 0.0) || magnitude_problem(d).is_some() {
            return Err(q(
                file,
                text,
                duration.span().start,
                "duration",
                format!(
                    "must be a positive finite number of seconds (at most {}), found {}",
                    short_number(super::error::MAX_MAGNITUDE),
                    short_number(d)
                ),
            ));
        }
        let time_law = match &raw.time_law {
            None => TimeLaw::Quintic,
            Some(s) => TimeLaw::parse(s.get_ref()).ok_or_else(|| {
                q(
                    file,
                    text,
                    s.span().start,
                    "time_law",
                    format!(
                        "unknown time law {:?}: use linear, cubic, quintic (= minimum_jerk) or septic",
                        s.get_ref()
                    ),
                )
            })?,
        };
        let start = match &raw.start {
            None => StartPose::Pose {
                rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                position: [0.0; 3],
            },
            Some(s) => parse_start(s, text, file)?,
        };
        if raw.screw.is_empty() {
            return Err(q(
                file,
                text,
                text.len(),
                "screw",
                "missing: give at least one [[screw]] table (direction, point or moment, angle, distance)",
            ));
        }
        if raw.screw.len() > MAX_SCREWS {
            return Err(q(
                file,
                text,
                raw.screw[MAX_SCREWS].span().start,
                "screw",
                format!(
                    "{} [[screw]] tables: at most {MAX_SCREWS} are accepted",
                    raw.screw.len()
                ),
            ));
        }
        let mut screws = Vec::with_capacity(raw.screw.len());
        for (i, s) in raw.screw.iter().enumerate() {
            let r = s.get_ref();
            let name = format!("screw {}", i + 1);
            let line = spanned_line(
                r.direction.as_ref(),
                r.moment.as_ref(),
                r.point.as_ref(),
                s.span().start,
                text,
                &|quantity, m| FileError {
                    file: file.to_string(),
                    position: None,
                    kind: FileErrorKind::Quantity {
                        quantity: format!("{name}: {quantity}"),
                        message: m,
                    },
                },
            )?;
            let scalar = |v: &Option<Spanned<f64>>, what: &str| match v {
                None => Ok(0.0),
                Some(x) => match magnitude_problem(*x.get_ref()) {
                    None => Ok(*x.get_ref()),
                    Some(m) => Err(q(file, text, x.span().start, &format!("{name}: {what}"), m)),
                },
            };
            let angle = scalar(&r.angle, "angle")?;
            let distance = scalar(&r.distance, "distance")?;
            screws.push(Screw {
                line,
                angle,
                distance,
            });
        }
        Ok(PathSpec {
            duration: d,
            time_law,
            start,
            screws,
        })
    }

    /// Reads a path TOML file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<PathSpec, FileError> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// `Err(message)` when the start joints do not fit `robot` (3 pairs for a 3C chain,
    /// 6 angles for an OPW arm); a start pose fits every robot.
    pub fn check_start<R: StartKinematics>(&self, _robot: &R) -> Result<(), String> {
        match (self.start, R::START_JOINTS) {
            (StartPose::Pose { .. }, _) | (StartPose::Joints(_), 3) | (StartPose::Angles(_), 6) => {
                Ok(())
            }
            (StartPose::Joints(_), _) => Err(format!(
                "start: joints: 3 pairs [alpha, d] are for a 3C chain; this robot needs {} \
                 joint angles [q1, ..] (rad)",
                R::START_JOINTS
            )),
            (StartPose::Angles(_), _) => Err(
                "start: joints: 6 angles are for an OPW arm; this robot (a 3C chain) needs 3 \
                 pairs [alpha, d]"
                    .to_string(),
            ),
        }
    }

    /// The constant start pose `g0` as an HMD tensor of order `K - 1`; NaN where the
    /// start joints do not fit the robot (see [`PathSpec::check_start`]), so that the
    /// hyper-state is refused as not finite.
    pub fn start_tensor<const K: usize, R: StartKinematics>(
        &self,
        robot: &R,
    ) -> DualTensor<f64, K> {
        match self.start {
            StartPose::Pose { rotation, position } => DualTensor::from_rotation_translation(
                &rotation.map(|row| row.map(Multidual::constant)),
                &position.map(Multidual::constant),
            ),
            start => robot.start_tensor(&start).unwrap_or_else(|| {
                DualTensor::from_rotation_translation(
                    &[[Multidual::constant(f64::NAN); 3]; 3],
                    &[Multidual::constant(f64::NAN); 3],
                )
            }),
        }
    }

    /// The pose `g(t)` as an HMD tensor, `t` written in HMD arithmetic (`t0 + eps`).
    pub fn pose_tensor<const K: usize>(
        &self,
        robot: &impl StartKinematics,
        t: Hmd<f64, K>,
    ) -> DualTensor<f64, K> {
        let tau = t.scale(1.0 / self.duration);
        let s = self.time_law.eval(&tau);
        let mut g = DualTensor::identity();
        for sc in &self.screws {
            g = g.mul_tensor(&sc.line.screw(&s.mul_dual(sc.angle, sc.distance)));
        }
        g.mul_tensor(&self.start_tensor(robot))
    }

    /// The hyper-state at time `t0` by automatic differentiation (the differential
    /// transform of [`HyperState::from_time_function`]).
    ///
    /// Errors: a time derivative of the pose beyond 1e100 (`MAX_MAGNITUDE`) or not finite where
    /// the pose itself is finite (coefficient k grows as `1 / duration^k`, so a duration
    /// too short for the path's screws: said with the duration), and the target checks of
    /// [`HyperState::from_tensor`] (a start pose that does not fit the robot is not finite).
    pub fn hyper_state<const K: usize>(
        &self,
        robot: &impl StartKinematics,
        t0: f64,
    ) -> Result<HyperState<K>, String> {
        let g = self.pose_tensor(robot, Hmd::variable(t0));
        let entries = || g.0.iter().flatten();
        let pose_ok = entries().all(|h| magnitude_problem(h.re.c[0]).is_none())
            && entries().all(|h| magnitude_problem(h.du.c[0]).is_none());
        if pose_ok {
            for k in 1..K {
                let worst = entries()
                    .flat_map(|h| [h.re.c[k], h.du.c[k]])
                    .fold(0.0f64, |m, x| if x.is_nan() { x } else { m.max(x.abs()) });
                if let Some(problem) = magnitude_problem(worst) {
                    return Err(format!(
                        "the pose's Taylor coefficient of order {k} {problem}: \
                         duration = {} s is too short for the path's screws at order {} \
                         (coefficient k grows as 1 / duration^k)",
                        short_number(self.duration),
                        K - 1
                    ));
                }
            }
        }
        HyperState::from_tensor(g).map_err(|e: TargetError| e.to_string())
    }
}

/// A robot whose forward kinematics places a path's start joints ([`StartPose`]).
pub trait StartKinematics {
    /// How many joints a start needs: 3 (`[alpha, d]` pairs) or 6 (angles).
    const START_JOINTS: usize;
    /// The forward kinematics of the start joints, constant (order `K - 1`); `None` when
    /// the start is not of this robot's kind.
    fn start_tensor<const K: usize>(&self, start: &StartPose) -> Option<DualTensor<f64, K>>;
}

impl StartKinematics for Chain3C<f64> {
    const START_JOINTS: usize = 3;
    fn start_tensor<const K: usize>(&self, start: &StartPose) -> Option<DualTensor<f64, K>> {
        match start {
            StartPose::Joints(j) => {
                Some(self.forward_tensor(&j.map(|[a, d]| Hmd::from_dual(a, d))))
            }
            _ => None,
        }
    }
}

impl StartKinematics for OpwArm<f64> {
    const START_JOINTS: usize = 6;
    fn start_tensor<const K: usize>(&self, start: &StartPose) -> Option<DualTensor<f64, K>> {
        match start {
            StartPose::Angles(q) => Some(self.forward_tensor(&q.map(|a| Hmd::from_dual(a, 0.0)))),
            _ => None,
        }
    }
}

/// A TOML number (integer or float) as `f64`.
fn toml_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// `joints = [[alpha, d] x3]` (3C) or `[q x6]` (OPW).
fn parse_start_joints(v: &toml::Value) -> Option<StartPose> {
    let a = v.as_array()?;
    if a.len() == 6 {
        let q: Vec<f64> = a.iter().map(toml_number).collect::<Option<_>>()?;
        return Some(StartPose::Angles([q[0], q[1], q[2], q[3], q[4], q[5]]));
    }
    if a.len() != 3 {
        return None;
    }
    let mut pairs = [[0.0; 2]; 3];
    for (p, x) in pairs.iter_mut().zip(a) {
        let pair = x.as_array()?;
        if pair.len() != 2 {
            return None;
        }
        for (c, y) in p.iter_mut().zip(pair) {
            *c = toml_number(y)?;
        }
    }
    Some(StartPose::Joints(pairs))
}

fn parse_start(s: &Spanned<StartRaw>, text: &str, file: &str) -> Result<StartPose, FileError> {
    let r = s.get_ref();
    let at = s.span().start;
    if let Some(j) = &r.joints {
        if r.position.is_some() || r.rotation.is_some() || r.axis_angle.is_some() {
            return Err(q(
                file,
                text,
                j.span().start,
                "start",
                "give either joints or a pose (position, rotation or axis_angle), not both",
            ));
        }
        let Some(start) = parse_start_joints(j.get_ref()) else {
            return Err(q(
                file,
                text,
                j.span().start,
                "start: joints",
                "needs 3 pairs [alpha, d], base to tip (a 3C chain), or 6 numbers, the joint \
                 angles in rad (an OPW arm)",
            ));
        };
        let values: Vec<f64> = match start {
            StartPose::Joints(p) => p.iter().flatten().copied().collect(),
            StartPose::Angles(a) => a.to_vec(),
            StartPose::Pose { .. } => vec![],
        };
        if let Some(m) = values.iter().find_map(|x| magnitude_problem(*x)) {
            return Err(q(
                file,
                text,
                j.span().start,
                "start: joints",
                format!("a value {m}"),
            ));
        }
        return Ok(start);
    }
    let position = match &r.position {
        None => [0.0; 3],
        Some(p) => vec3(p, text, &|m| q(file, text, at, "start: position", m))?,
    };
    let rotation = match (&r.rotation, &r.axis_angle) {
        (Some(x), Some(_)) => {
            return Err(q(
                file,
                text,
                x.span().start,
                "start",
                "give either rotation or axis_angle, not both",
            ))
        }
        (None, None) => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        (Some(rm), None) => {
            let v = rm.get_ref();
            let pos = rm.span().start;
            if v.len() != 3 || v.iter().any(|row| row.len() != 3) {
                return Err(q(
                    file,
                    text,
                    pos,
                    "start: rotation",
                    "needs 3 rows of 3 numbers",
                ));
            }
            let m = Matrix3::from_fn(|i, j| v[i][j]);
            if m.iter().any(|x| !x.is_finite()) {
                return Err(q(
                    file,
                    text,
                    pos,
                    "start: rotation",
                    "has a value that is not finite",
                ));
            }
            let err = (m * m.transpose() - Matrix3::identity()).abs().max();
            if err > 1e-9 || m.determinant() < 0.0 {
                return Err(q(
                    file,
                    text,
                    pos,
                    "start: rotation",
                    format!(
                        "is not a rotation matrix: |R R^T - I| = {}, det R = {}",
                        short_number(err),
                        short_number(m.determinant())
                    ),
                ));
            }
            [0, 1, 2].map(|i| [v[i][0], v[i][1], v[i][2]])
        }
        (None, Some(aa)) => {
            let v = aa.get_ref();
            let pos = aa.span().start;
            if v.len() != 4 || v.iter().any(|x| magnitude_problem(*x).is_some()) {
                return Err(q(
                    file,
                    text,
                    pos,
                    "start: axis_angle",
                    format!(
                        "needs 4 finite numbers [x, y, z, angle] of magnitude at most {}",
                        short_number(super::error::MAX_MAGNITUDE)
                    ),
                ));
            }
            let axis = Vector3::new(v[0], v[1], v[2]);
            if axis.norm() < 1e-12 {
                return Err(q(
                    file,
                    text,
                    pos,
                    "start: axis_angle",
                    "the axis has zero length",
                ));
            }
            let rot = Rotation3::from_axis_angle(&Unit::new_normalize(axis), v[3]);
            let m = rot.matrix();
            [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]])
        }
    };
    Ok(StartPose::Pose { rotation, position })
}

#[cfg(test)]
mod tests {
    use super::*;

    const PATH: &str = r#"duration = 2
time_law = "minimum_jerk"
[start]
position = [0.1, 0.2, 0.3]
axis_angle = [0.0, 0.0, 1.0, 0.5]
[[screw]]
direction = [0.0, 0.0, 1.0]
point = [1.0, 0.0, 0.0]
angle = 0.6
distance = 0.25
"#;

    fn chain() -> Chain3C<f64> {
        let p = hmd_test_kit::paper::example();
        Chain3C::new(core::array::from_fn(|i| {
            Line::new(p.directions[i], p.moments[i]).unwrap()
        }))
        .unwrap()
    }

    #[test]
    fn time_laws_rise_from_zero_to_one_at_rest() {
        for law in [TimeLaw::Cubic, TimeLaw::Quintic, TimeLaw::Septic] {
            let at0 = law.eval(&Hmd::<f64, 3>::variable(0.0));
            let at1 = law.eval(&Hmd::<f64, 3>::variable(1.0));
            assert!(at0.re.c[0].abs() < 1e-12 && at0.re.c[1].abs() < 1e-12);
            assert!((at1.re.c[0] - 1.0).abs() < 1e-12 && at1.re.c[1].abs() < 1e-12);
        }
        // Quintic: s'(1/2) = 30 tau^2 (1 - tau)^2 = 1.875.
        let m = TimeLaw::Quintic.eval(&Hmd::<f64, 2>::variable(0.5));
        assert!((m.re.c[1] - 1.875).abs() < 1e-12);
    }

    #[test]
    fn screw_path_matches_rotation_about_the_axis() {
        let p = PathSpec::from_toml_str(PATH, "p.toml").unwrap();
        assert_eq!(p.time_law, TimeLaw::Quintic);
        let c = chain();
        // At t = duration, s = 1: rotation 0.6 about z through (1, 0, 0), 0.25 along z.
        let h = p.hyper_state::<2>(&c, 2.0).unwrap();
        let g = h.pose_derivatives()[0];
        let (a0, a) = (0.5f64, 0.6f64);
        let x0 = [0.1, 0.2, 0.3];
        let (sn, cs) = a.sin_cos();
        let rel = [x0[0] - 1.0, x0[1]];
        let expect = [
            1.0 + cs * rel[0] - sn * rel[1],
            sn * rel[0] + cs * rel[1],
            0.3 + 0.25,
        ];
        for i in 0..3 {
            assert!((g[(i, 3)] - expect[i]).abs() < 1e-12, "{g}");
        }
        assert!((g[(0, 0)] - (a0 + a).cos()).abs() < 1e-12);
        // At rest at the end (minimum jerk): velocity zero.
        assert!(h.pose_derivatives()[1].abs().max() < 1e-12);
    }

    #[test]
    fn six_start_angles_are_an_opw_start() {
        let t = PATH.replace(
            "position = [0.1, 0.2, 0.3]\naxis_angle = [0.0, 0.0, 1.0, 0.5]",
            "joints = [0.3, -1.2, 0.7, 0, 1, -1.1]",
        );
        let p = PathSpec::from_toml_str(&t, "p.toml").unwrap();
        assert_eq!(p.start, StartPose::Angles([0.3, -1.2, 0.7, 0.0, 1.0, -1.1]));
        let c = chain();
        assert!(p
            .check_start(&c)
            .unwrap_err()
            .contains("6 angles are for an OPW arm"));
        // On a chain the start is not finite, so the hyper-state is refused, not wrong.
        assert!(p.hyper_state::<2>(&c, 0.5).is_err());
        let arm = OpwArm::new(
            hmd_runtime::OpwParameters {
                a1: 0.025,
                a2: -0.035,
                b: 0.0,
                c1: 0.4,
                c2: 0.315,
                c3: 0.365,
                c4: 0.08,
            },
            [0.0; 6],
            [1; 6],
        )
        .unwrap();
        assert!(p.check_start(&arm).is_ok());
        // At t = 0 the pose is the arm's forward kinematics of the start angles.
        let h = p.hyper_state::<1>(&arm, 0.0).unwrap();
        let q = [0.3, -1.2, 0.7, 0.0, 1.0, -1.1].map(Hmd::<f64, 1>::constant);
        let g = arm.forward(&q).pose_derivatives()[0];
        assert!((h.pose_derivatives()[0] - g).abs().max() < 1e-15);
        // Three pairs do not fit an OPW arm.
        let p3 = PathSpec::from_toml_str(
            &PATH.replace(
                "position = [0.1, 0.2, 0.3]\naxis_angle = [0.0, 0.0, 1.0, 0.5]",
                "joints = [[0, 0], [0, 0], [0, 0]]",
            ),
            "p.toml",
        )
        .unwrap();
        assert!(p3.check_start(&arm).unwrap_err().contains("3 pairs"));
        assert!(p3.check_start(&c).is_ok());
    }

    #[test]
    fn a_duration_too_short_for_the_order_is_named() {
        let c = chain();
        // Coefficient k grows as 1 / duration^k: at 1e-40 s the jerk's is ~1e120.
        let p = PathSpec::from_toml_str(&PATH.replace("duration = 2", "duration = 1e-40"), "p")
            .unwrap();
        assert!(p.hyper_state::<2>(&c, 0.0).is_ok());
        let e = p.hyper_state::<4>(&c, 0.0).unwrap_err();
        assert!(
            e.contains("Taylor coefficient of order 3")
                && e.contains("beyond the limit 1e100")
                && e.contains("duration = 1e-40 s is too short"),
            "{e}"
        );
        // Overflow to NaN is said the same way.
        let p = PathSpec::from_toml_str(&PATH.replace("duration = 2", "duration = 1e-103"), "p")
            .unwrap();
        let e = p.hyper_state::<4>(&c, 0.0).unwrap_err();
        assert!(
            e.contains("not finite") && e.contains("duration = 1e-103 s"),
            "{e}"
        );
    }

    #[test]
    fn path_errors_name_quantity_and_line() {
        let e = |t: &str| {
            PathSpec::from_toml_str(t, "p.toml")
                .unwrap_err()
                .to_string()
        };
        let s = e(&PATH.replace("duration = 2", "duration = -1"));
        assert!(
            s.starts_with("p.toml:1:") && s.contains("duration: must be a positive"),
            "{s}"
        );
        let s = e(&PATH.replace("minimum_jerk", "bang_bang"));
        assert!(
            s.starts_with("p.toml:2:") && s.contains("unknown time law"),
            "{s}"
        );
        let s = e(&PATH.replace("point = [1.0, 0.0, 0.0]\n", ""));
        assert!(s.contains("screw 1: moment/point: missing"), "{s}");
        let s = e(&PATH.replace("[0.0, 0.0, 1.0, 0.5]", "[0.0, 0.0, 0.0, 0.5]"));
        assert!(
            s.starts_with("p.toml:5:") && s.contains("start: axis_angle: the axis has zero length"),
            "{s}"
        );
        let s = e(&PATH.replace(
            "axis_angle = [0.0, 0.0, 1.0, 0.5]",
            "rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 2]]",
        ));
        assert!(
            s.contains("start: rotation: is not a rotation matrix"),
            "{s}"
        );
        let s = e(&PATH.replace("angle = 0.6", "angle = nan"));
        assert!(s.contains("screw 1: angle: is NaN"), "{s}");
        let s = e(&PATH.replace("[0.1, 0.2, 0.3]", "[0.1, 0.2]"));
        assert!(s.contains("start: position: needs 3 components"), "{s}");
        let s = e(PATH.split("[[screw]]").next().unwrap());
        assert!(s.contains("screw: missing"), "{s}");
        let s = e(&PATH.replace("position = [0.1, 0.2, 0.3]", "joints = [[0, 0], [0, 0]]"));
        assert!(s.contains("start"), "{s}");
        let s = e(&PATH.replace(
            "position = [0.1, 0.2, 0.3]\naxis_angle = [0.0, 0.0, 1.0, 0.5]",
            "joints = [1, 2, 3, 4, 5]",
        ));
        assert!(s.contains("or 6 numbers, the joint angles"), "{s}");
        let s = e(&PATH.replace(
            "position = [0.1, 0.2, 0.3]\naxis_angle = [0.0, 0.0, 1.0, 0.5]",
            "joints = [1, 2, 3, 4, 5, 1e300]",
        ));
        assert!(s.contains("start: joints: a value is 1e300, beyond"), "{s}");
        let s = e(&PATH.replace("duration = 2", "duration = 2\nspeed = 3"));
        assert!(s.starts_with("p.toml:2:") && s.contains("speed"), "{s}");
    }
}
