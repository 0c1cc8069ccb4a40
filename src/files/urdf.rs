//! URDF import (`hmd import-urdf`): the serial chain of six revolute joints of a URDF,
//! its joint lines at the zero configuration, and the OPW arm that fits them.
//!
//! The fit is constructive (Brandstötter et al. 2014's geometry, read off the URDF's
//! zero configuration): joint 1 is the base z axis, joints 2 and 3 are parallel and
//! perpendicular to it, joints 4, 5, 6 meet in the wrist centre, the flange frame's z
//! axis is joint 6. It gives the seven lengths, the offsets (the model angles of the
//! URDF's zero configuration) and the sign corrections (the URDF axis directions). Then
//! the fitted arm is compared with the URDF independently of how it was fitted: its
//! joint lines at joint values 0 against the URDF's ([`FitResidual`]: the largest
//! distance of a URDF joint origin from the fitted line, the largest angle between
//! directions, and the flange pose), and its forward kinematics against the URDF's chain
//! of transforms at random joint values. An exact OPW arm gives residuals of rounding
//! size; a calibrated arm with small misalignments gives their size; an arm that is not
//! OPW (a non-spherical wrist, skew shoulder) gives residuals of the size of its links.

use super::error::{line_column, magnitude_problem, short_number, FileError, MAX_MAGNITUDE};
use super::opw::{JointLimits, OpwRobot};
use hmd_runtime::nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use hmd_runtime::{Hmd, OpwArm, OpwParameters};
use std::collections::HashMap;
use std::f64::consts::PI;

/// Residuals at or below these sizes (m, rad) count as an exact OPW arm.
pub const URDF_EXACT_TOL: f64 = 1e-9;
/// Number of random joint sets of the forward-kinematics comparison.
pub const URDF_FK_SAMPLES: usize = 200;

/// How far a URDF is from the fitted OPW arm.
#[derive(Clone, Debug, PartialEq)]
pub struct FitResidual {
    /// Per joint: distance (m) of the URDF joint origin from the fitted joint line, and
    /// angle (rad) between the URDF axis (times the sign correction) and the fitted one,
    /// both at joint values 0.
    pub joints: [(f64, f64); 6],
    /// The flange (tip link) at joint values 0: position distance (m), rotation angle (rad).
    pub tip: (f64, f64),
    /// Largest forward-kinematics difference over [`URDF_FK_SAMPLES`] random joint sets
    /// within the URDF's limits: position (m), rotation angle (rad).
    pub fk: (f64, f64),
}

impl FitResidual {
    /// The largest distance (m) of the joint lines, the tip and the FK comparison.
    pub fn max_distance(&self) -> f64 {
        self.joints
            .iter()
            .map(|j| j.0)
            .fold(nan_max(self.tip.0, self.fk.0), nan_max)
    }

    /// The largest angle (rad) of the joint lines, the tip and the FK comparison.
    pub fn max_angle(&self) -> f64 {
        self.joints
            .iter()
            .map(|j| j.1)
            .fold(nan_max(self.tip.1, self.fk.1), nan_max)
    }

    /// Where the largest distance and the largest angle of the joint lines and the
    /// flange are (for messages; the FK comparison is [`FitResidual::fk`]).
    pub fn worst(&self) -> (String, String) {
        let names = |k: usize| match k {
            0..=5 => format!("joint {}", k + 1),
            _ => "flange".to_string(),
        };
        let all: Vec<(f64, f64)> = self.joints.iter().copied().chain([self.tip]).collect();
        let arg = |f: &dyn Fn(&(f64, f64)) -> f64| {
            let mut best = 0;
            for (i, x) in all.iter().enumerate() {
                if f(x) > f(&all[best]) || f(x).is_nan() {
                    best = i;
                }
            }
            names(best)
        };
        (arg(&|x| x.0), arg(&|x| x.1))
    }

    /// The largest distance (m) and angle (rad) of the joint lines and the flange at
    /// joint values 0 (without the FK comparison).
    pub fn lines_max(&self) -> (f64, f64) {
        self.joints
            .iter()
            .chain([&self.tip])
            .fold((0.0f64, 0.0f64), |m, x| {
                (nan_max(m.0, x.0), nan_max(m.1, x.1))
            })
    }

    /// Within [`URDF_EXACT_TOL`] (an exact OPW arm up to rounding).
    pub fn is_exact(&self) -> bool {
        self.max_distance() <= URDF_EXACT_TOL && self.max_angle() <= URDF_EXACT_TOL
    }
}

/// An imported URDF: the OPW robot, the URDF names and the residual of the fit.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfImport {
    /// The fitted robot (lengths in metres, limits from the URDF).
    pub robot: OpwRobot,
    /// The base link (the frame of joint 1's line, the z axis).
    pub base_link: String,
    /// The tip link (the flange frame).
    pub tip_link: String,
    /// The six revolute joints, base to tip.
    pub joint_names: [String; 6],
    /// How far the URDF is from the fitted arm.
    pub residual: FitResidual,
}

/// The larger of two numbers, NaN if either is (a NaN residual must not pass).
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Parameters, offsets and sign corrections of a fit.
type Fitted = (OpwParameters<f64>, [f64; 6], [i8; 6]);

/// Six joint lines: unit direction and a point, base frame.
type Lines = [(Vector3<f64>, Vector3<f64>); 6];

/// A URDF position limit that is an interval (URDF 1.0 writes 0, 0 when none is given).
fn lower_below_upper(l: &urdf_rs::JointLimit) -> bool {
    l.lower < l.upper
}

/// One URDF joint on the path from the base to the tip.
#[derive(Clone, Debug)]
struct ChainJoint {
    name: String,
    origin: Isometry3<f64>,
    /// Unit axis in the joint frame; `None` for a fixed joint.
    axis: Option<Vector3<f64>>,
    limit: urdf_rs::JointLimit,
    continuous: bool,
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let t = Translation3::new(p.xyz.0[0], p.xyz.0[1], p.xyz.0[2]);
    let r = UnitQuaternion::from_euler_angles(p.rpy.0[0], p.rpy.0[1], p.rpy.0[2]);
    Isometry3::from_parts(t, r)
}

/// The URDF's forward kinematics of the chain at six joint values (base to tip frame).
fn chain_fk(chain: &[ChainJoint], q: &[f64; 6]) -> Isometry3<f64> {
    let mut t = Isometry3::identity();
    let mut i = 0;
    for j in chain {
        t *= j.origin;
        if let Some(a) = j.axis {
            t *= UnitQuaternion::from_scaled_axis(a * q[i]);
            i += 1;
        }
    }
    t
}

/// Rotation by `angle` about the line through `p` with unit direction `u`.
fn screw(u: Vector3<f64>, p: Vector3<f64>, angle: f64) -> Isometry3<f64> {
    let r = UnitQuaternion::from_scaled_axis(u * angle);
    Isometry3::from_parts(Translation3::from(p - r * p), r)
}

fn sign(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}

fn unit_or(v: Vector3<f64>, what: &str) -> Result<Vector3<f64>, String> {
    let n = v.norm();
    if n.is_nan() || n < 0.5 {
        return Err(what.to_string());
    }
    Ok(v / n)
}

fn wrap(x: f64) -> f64 {
    let w = x.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// The OPW parameters, offsets and signs read off the joint lines (unit direction,
/// origin) at the zero configuration and the tip pose.
fn fit(lines: &Lines, tip: &Isometry3<f64>) -> Result<Fitted, String> {
    let z = Vector3::z();
    let [(d1, _), (d2, p2), (d3, p3), (d4, _), (d5, _), (d6, _)] = *lines;
    let s1 = sign(d1.dot(&z));
    // Joint 2: its axis y' (perpendicular to z) fixes the arm plane and q1.
    let mut yp = unit_or(
        Vector3::new(d2.x, d2.y, 0.0),
        "joint 2's axis is (nearly) parallel to joint 1's: not an OPW arm (joint 2 must be \
         perpendicular to joint 1)",
    )?;
    let mut xp = yp.cross(&z);
    let mut a1 = p2.dot(&xp);
    if a1 < -URDF_EXACT_TOL {
        yp = -yp;
        xp = -xp;
        a1 = -a1;
    }
    let s2 = sign(d2.dot(&yp));
    let q1 = (-yp.x).atan2(yp.y);
    let c1 = p2.dot(&z);
    // Joint 3: parallel to joint 2, at c2 from it in the arm plane.
    let s3 = sign(d3.dot(&yp));
    let (x3, z3) = (p3.dot(&xp), p3.dot(&z));
    let c2 = (x3 - a1).hypot(z3 - c1);
    let q2 = (x3 - a1).atan2(z3 - c1);
    // The wrist centre: least-squares intersection of joints 4, 5, 6.
    let mut m = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for (d, p) in &lines[3..] {
        let proj = Matrix3::identity() - d * d.transpose();
        m += proj;
        rhs += proj * p;
    }
    let c = m
        .lu()
        .solve(&rhs)
        .ok_or("joints 4, 5, 6 are parallel: no wrist centre (not an OPW arm)")?;
    // Joint 4: in the arm plane, along the forearm (c3 >= 0).
    let w0 = unit_or(
        d4 - yp * d4.dot(&yp),
        "joint 4's axis is (nearly) parallel to joint 3's: not an OPW arm (spherical wrist \
         expected)",
    )?;
    let j3 = xp * x3 + z * z3;
    let e = c - j3;
    let w = if e.dot(&w0) < 0.0 { -w0 } else { w0 };
    let c3 = e.dot(&w);
    let s4 = sign(d4.dot(&w));
    let xf = yp.cross(&w);
    let a2 = e.dot(&xf);
    let b = c.dot(&yp);
    let q3 = w.dot(&xp).atan2(w.dot(&z)) - q2;
    // Joint 5: perpendicular to joint 4, q4 in (-pi/2, pi/2].
    let y4c = unit_or(
        d5 - w * d5.dot(&w),
        "joint 5's axis is (nearly) parallel to joint 4's: not an OPW arm",
    )?;
    let s5 = if y4c.dot(&yp).abs() > 1e-12 {
        sign(d5.dot(&yp))
    } else {
        sign(-d5.dot(&xf))
    };
    let y4 = y4c * sign(y4c.dot(&d5)) * s5;
    let q4 = (-y4.dot(&xf)).atan2(y4.dot(&yp));
    let x4 = y4.cross(&w);
    // Joint 6: perpendicular to joint 5, directed as the flange's z axis.
    let vc = unit_or(
        d6 - y4 * d6.dot(&y4),
        "joint 6's axis is (nearly) parallel to joint 5's: not an OPW arm",
    )?;
    // The flange's z axis is the model's joint-6 direction (R z of the forward map).
    let tip_z = tip.rotation * Vector3::z();
    let v = vc * sign(vc.dot(&tip_z));
    let s6 = sign(d6.dot(&v));
    let q5 = v.dot(&x4).atan2(v.dot(&w));
    let x5 = y4.cross(&v);
    // The flange: its rotation about joint 6, and c4 along it.
    let f5 = Matrix3::from_columns(&[x5, y4, v]);
    let mt = f5.transpose() * tip.rotation.to_rotation_matrix().matrix();
    let q6 = mt[(1, 0)].atan2(mt[(0, 0)]);
    let c4 = (tip.translation.vector - c).dot(&v);
    let params = OpwParameters {
        a1,
        a2,
        b,
        c1,
        c2,
        c3,
        c4,
    };
    let offsets = [q1, q2, q3, q4, q5, q6].map(|q| wrap(-q) + 0.0);
    let signs = [s1, s2, s3, s4, s5, s6].map(|s| if s > 0.0 { 1i8 } else { -1 });
    Ok((params, offsets, signs))
}

/// The fitted arm's joint lines (direction, a point) and flange pose at joint values 0,
/// propagated from its model lines at q = 0 by screw motions (product of exponentials).
fn arm_at_zero(arm: &OpwArm<f64>) -> (Lines, Isometry3<f64>) {
    let q: [f64; 6] = core::array::from_fn(|i| -arm.offsets()[i]);
    let mut g = Isometry3::identity();
    let mut out = [(Vector3::zeros(), Vector3::zeros()); 6];
    for (i, l) in arm.joint_lines().iter().enumerate() {
        let u = Vector3::from(l.direction());
        let p = Vector3::from(l.closest_point());
        out[i] = (
            g.rotation * u,
            (g * hmd_runtime::nalgebra::Point3::from(p)).coords,
        );
        g *= screw(u, p, q[i]);
    }
    let pr = arm.parameters();
    let flange0 = Isometry3::translation(pr.a1 + pr.a2, pr.b, pr.c1 + pr.c2 + pr.c3 + pr.c4);
    (out, g * flange0)
}

/// The OPW arm's flange pose at joint values `q` (hmd-runtime's forward kinematics).
fn arm_fk(arm: &OpwArm<f64>, q: &[f64; 6]) -> Isometry3<f64> {
    let g = arm
        .forward(&q.map(Hmd::<f64, 1>::constant))
        .pose_derivatives()[0];
    let r = Rotation3::from_matrix_unchecked(g.fixed_view::<3, 3>(0, 0).into_owned());
    Isometry3::from_parts(
        Translation3::new(g[(0, 3)], g[(1, 3)], g[(2, 3)]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

fn pose_difference(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        rotation_angle(&(a.rotation.inverse() * b.rotation)),
    )
}

/// The angle of a rotation, accurate near 0 (no arc cosine).
fn rotation_angle(q: &UnitQuaternion<f64>) -> f64 {
    2.0 * q
        .quaternion()
        .imag()
        .norm()
        .atan2(q.quaternion().scalar().abs())
}

/// The angle between two vectors, accurate near 0 and pi.
fn vector_angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// A small deterministic generator for the FK comparison (splitmix64).
struct SplitMix(u64);

impl SplitMix {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The chain of joints from `base` to `tip` (both link names), or an error.
fn chain_between(robot: &urdf_rs::Robot, base: &str, tip: &str) -> Result<Vec<ChainJoint>, String> {
    let by_child: HashMap<&str, &urdf_rs::Joint> = robot
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j))
        .collect();
    let mut path = vec![];
    let mut link = tip;
    while link != base {
        let j = by_child
            .get(link)
            .ok_or_else(|| format!("link {tip:?} is not below link {base:?}"))?;
        path.push(*j);
        link = j.parent.link.as_str();
        if path.len() > robot.joints.len() {
            return Err("the URDF's joints form a loop".to_string());
        }
    }
    path.reverse();
    path.into_iter()
        .map(|j| {
            use urdf_rs::JointType as T;
            let axis = match j.joint_type {
                T::Fixed => None,
                T::Revolute | T::Continuous => {
                    if let Some(m) = &j.mimic {
                        return Err(format!(
                            "joint {:?} mimics joint {:?} (<mimic>): a coupled joint is not an \
                             independent joint of an OPW arm (convert its values to the OPW \
                             model's first, then import a URDF without the coupling)",
                            j.name, m.joint
                        ));
                    }
                    let a = Vector3::from(j.axis.xyz.0);
                    let n = a.norm();
                    if !n.is_finite() {
                        return Err(format!(
                            "joint {:?}: axis {:?} has no finite length",
                            j.name, j.axis.xyz.0
                        ));
                    }
                    if n <= 1e-12 {
                        return Err(format!("joint {:?}: axis has zero length", j.name));
                    }
                    Some(a / n)
                }
                ref t => {
                    return Err(format!(
                        "joint {:?} is {t:?}: an OPW arm has six revolute joints",
                        j.name
                    ))
                }
            };
            Ok(ChainJoint {
                name: j.name.clone(),
                origin: pose(&j.origin),
                axis,
                limit: j.limit.clone(),
                continuous: j.joint_type == T::Continuous,
            })
        })
        .collect()
}

/// Where a URDF's XML is ill-formed, and what is wrong there (urdf-rs's parser reports
/// an improper nesting or a truncated file without a position): the byte offset and the
/// message, or `None` when quick-xml finds nothing wrong.
fn xml_problem(text: &str) -> Option<(usize, String)> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    // The open elements: name and the offset of their `<`.
    let mut open: Vec<(String, usize)> = vec![];
    let opened = |open: &[(String, usize)]| match open.last() {
        Some((name, at)) => format!(
            " (the <{name}> opened on line {} is not closed)",
            line_column(text, *at).0
        ),
        None => String::new(),
    };
    loop {
        let before = reader.buffer_position() as usize;
        match reader.read_event() {
            Ok(Event::Start(e)) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                open.push((name, before));
            }
            Ok(Event::End(_)) => {
                open.pop();
            }
            Ok(Event::Eof) => {
                return open.last().map(|(name, at)| {
                    (
                        *at,
                        format!("the file ends inside the element <{name}> opened here"),
                    )
                });
            }
            Ok(_) => {}
            Err(e) => {
                let at = reader.error_position() as usize;
                return Some((at, format!("{e}{}", opened(&open))));
            }
        }
    }
}

/// Every joint and link name once, and the joints' origins and axes finite and at most
/// [`MAX_MAGNITUDE`] in magnitude, like every number of hmd's other files: an error
/// names the joint and the attribute (the limits are checked where they are read).
fn check_names_and_numbers(robot: &urdf_rs::Robot) -> Result<(), String> {
    let twice = |names: Vec<&str>, what: &str| {
        let mut seen = std::collections::HashSet::new();
        match names.into_iter().find(|n| !seen.insert(*n)) {
            Some(n) => Err(format!(
                "two {what}s are named {n:?}: every {what} name must be unique"
            )),
            None => Ok(()),
        }
    };
    twice(
        robot.joints.iter().map(|j| j.name.as_str()).collect(),
        "joint",
    )?;
    twice(
        robot.links.iter().map(|l| l.name.as_str()).collect(),
        "link",
    )?;
    for j in &robot.joints {
        let numbers = [
            ("<origin xyz>", j.origin.xyz.0),
            ("<origin rpy>", j.origin.rpy.0),
            ("<axis xyz>", j.axis.xyz.0),
        ];
        for (what, values) in numbers {
            for (i, x) in values.iter().enumerate() {
                if let Some(problem) = magnitude_problem(*x) {
                    return Err(format!(
                        "joint {:?}: {what} (value {} of 3) {problem}",
                        j.name,
                        i + 1
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The links below `base` (its descendants through the joints), in the order reached.
fn links_below<'a>(robot: &'a urdf_rs::Robot, base: &str) -> Vec<&'a str> {
    let mut out: Vec<&str> = vec![];
    let mut frontier = vec![base];
    while let Some(link) = frontier.pop() {
        for j in robot.joints.iter().filter(|j| j.parent.link == link) {
            let child = j.child.link.as_str();
            // A loop (a malformed URDF) is reported by chain_between; stop here.
            if !out.contains(&child) && child != base && out.len() < robot.joints.len() {
                out.push(child);
                frontier.push(child);
            }
        }
    }
    out
}

/// Link names for a message: quoted, at most 20, then how many more.
fn name_list(names: &[&str]) -> String {
    const SHOWN: usize = 20;
    if names.is_empty() {
        return "none".to_string();
    }
    let mut s: Vec<String> = names.iter().take(SHOWN).map(|n| format!("{n:?}")).collect();
    if names.len() > SHOWN {
        s.push(format!("... ({} more)", names.len() - SHOWN));
    }
    s.join(", ")
}

/// Imports a URDF (its text; `file` names it in errors): the serial chain from `base`
/// (default: the root link) to `tip` (default: the child of the sixth revolute joint,
/// followed down through fixed joints while there is exactly one), six revolute joints,
/// fitted as an OPW arm. The residual is computed, not judged: see [`FitResidual`].
pub fn import_urdf(
    text: &str,
    file: &str,
    base: Option<&str>,
    tip: Option<&str>,
) -> Result<UrdfImport, FileError> {
    let err = |m: String| FileError::quantity(file, "URDF", m);
    let robot = urdf_rs::read_from_string(text).map_err(|e| match xml_problem(text) {
        Some((at, m)) => err(format!("cannot parse: {m}")).at(Some(line_column(text, at))),
        None => err(format!("cannot parse: {e}")),
    })?;
    check_names_and_numbers(&robot).map_err(err)?;
    let children: Vec<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let base = match base {
        Some(b) => b.to_string(),
        None => {
            let roots: Vec<&str> = robot
                .links
                .iter()
                .map(|l| l.name.as_str())
                .filter(|l| !children.contains(l))
                .collect();
            match roots.as_slice() {
                [r] => r.to_string(),
                _ => {
                    return Err(err(format!(
                        "expected one root link, found {roots:?}: give --base LINK"
                    )))
                }
            }
        }
    };
    let all_links: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    if !all_links.contains(&base.as_str()) {
        return Err(err(format!(
            "--base {base:?}: no link named {base:?} in the URDF; its links: {}",
            name_list(&all_links)
        )));
    }
    let tip = match tip {
        Some(t) => {
            let below = links_below(&robot, &base);
            if !all_links.contains(&t) {
                return Err(err(format!(
                    "--tip {t:?}: no link named {t:?} in the URDF; the links below the base \
                     {base:?}: {} (without --tip: the child of the sixth revolute joint, then down \
                     through fixed joints)",
                    name_list(&below)
                )));
            }
            // The base itself is its own tip: the chain has no joint (said below).
            if !below.contains(&t) && t != base {
                return Err(err(format!(
                    "--tip {t:?}: link {t:?} is not below the base {base:?}; the links below \
                     it: {}",
                    name_list(&below)
                )));
            }
            t.to_string()
        }
        None => {
            // Down from the base: the unique movable path, then fixed joints.
            let mut link = base.clone();
            let mut revolute = 0;
            loop {
                let below: Vec<&urdf_rs::Joint> = robot
                    .joints
                    .iter()
                    .filter(|j| j.parent.link == link)
                    .collect();
                let next = match below.as_slice() {
                    [] => break,
                    [j] => *j,
                    many => {
                        // Several children: follow the one joint that moves, if unique.
                        let moving: Vec<&&urdf_rs::Joint> = many
                            .iter()
                            .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
                            .collect();
                        match (revolute < 6, moving.as_slice()) {
                            (true, [j]) => **j,
                            _ => break,
                        }
                    }
                };
                if revolute == 6 && next.joint_type != urdf_rs::JointType::Fixed {
                    break;
                }
                if next.joint_type != urdf_rs::JointType::Fixed {
                    revolute += 1;
                }
                link = next.child.link.clone();
            }
            link
        }
    };
    let chain = chain_between(&robot, &base, &tip).map_err(err)?;
    let movable: Vec<&ChainJoint> = chain.iter().filter(|j| j.axis.is_some()).collect();
    if movable.len() != 6 {
        return Err(err(format!(
            "the chain from {base:?} to {tip:?} has {} revolute joints, an OPW arm has 6",
            movable.len()
        )));
    }
    // Joint lines at the zero configuration, in the base frame.
    let mut lines = [(Vector3::zeros(), Vector3::zeros()); 6];
    let mut t = Isometry3::identity();
    let mut i = 0;
    for j in &chain {
        t *= j.origin;
        if let Some(a) = j.axis {
            lines[i] = (t.rotation * a, t.translation.vector);
            i += 1;
        }
    }
    let tip_pose = t;
    let joint_names: [String; 6] = core::array::from_fn(|i| movable[i].name.clone());
    let (parameters, offsets, signs) = fit(&lines, &tip_pose).map_err(err)?;
    let arm = OpwArm::new(parameters, offsets, signs)
        .map_err(|e| err(format!("the fitted OPW parameters are not usable: {e}")))?;
    // The residual: the fitted arm at joint values 0 against the URDF's lines.
    let (opw_lines, opw_tip) = arm_at_zero(&arm);
    let mut joints = [(0.0, 0.0); 6];
    for k in 0..6 {
        let (du, pu) = lines[k];
        let (dv, pv) = opw_lines[k];
        let r = pu - pv;
        let dist = (r - dv * r.dot(&dv)).norm();
        let angle = vector_angle(&(du * f64::from(signs[k])), &dv);
        joints[k] = (dist, angle);
    }
    let tip_res = pose_difference(&opw_tip, &tip_pose);
    // Forward kinematics at random joint values within the limits (at most +-pi).
    let mut rng = SplitMix(0x5EED_0F0A);
    let mut fk = (0.0f64, 0.0f64);
    for _ in 0..URDF_FK_SAMPLES {
        let q: [f64; 6] = core::array::from_fn(|k| {
            let l = &movable[k].limit;
            let (lo, hi) = if movable[k].continuous || !lower_below_upper(l) {
                (-PI, PI)
            } else {
                (l.lower.max(-PI), l.upper.min(PI))
            };
            rng.uniform(lo, hi)
        });
        let d = pose_difference(&arm_fk(&arm, &q), &chain_fk(&chain, &q));
        fk = (nan_max(fk.0, d.0), nan_max(fk.1, d.1));
    }
    let residual = FitResidual {
        joints,
        tip: tip_res,
        fk,
    };
    Ok(UrdfImport {
        robot: OpwRobot {
            name: robot.name.clone(),
            parameters,
            offsets,
            sign_corrections: signs,
            limits: limits_of(&movable).map_err(err)?,
        },
        base_link: base,
        tip_link: tip,
        joint_names,
        residual,
    })
}

/// The URDF's limits: positions of revolute joints with `lower < upper` (others
/// unbounded), velocity, and the acceleration and jerk of URDF 1.2, where given.
///
/// Only URDF's "none given" (position `0, 0`; a rate of 0, or infinite as urdf-rs reads
/// one left out) leaves a joint unbounded: any other interval that is not one (lower above
/// upper, NaN) or a negative or NaN rate is an error naming the joint, never a limit
/// silently dropped.
fn limits_of(movable: &[&ChainJoint]) -> Result<JointLimits, String> {
    for j in movable {
        let l = &j.limit;
        let none_given = l.lower == 0.0 && l.upper == 0.0;
        let interval = lower_below_upper(l) && l.upper.is_finite();
        if !(j.continuous || none_given || interval) {
            return Err(format!(
                "joint {:?}: the position limit lower = {}, upper = {} is not an interval \
                 (lower < upper, both finite; 0, 0 where none is given)",
                j.name, l.lower, l.upper
            ));
        }
        for (what, x) in [
            ("position", l.lower),
            ("position", l.upper),
            ("velocity", l.velocity),
            ("acceleration", l.acceleration),
            ("jerk", l.jerk),
        ] {
            // The robot file's rule: a finite limit is at most MAX_MAGNITUDE.
            if x.is_finite() && x.abs() > MAX_MAGNITUDE {
                return Err(format!(
                    "joint {:?}: {what} limit {} is beyond {}, the limit on the magnitude of \
                     every number in hmd's files",
                    j.name,
                    short_number(x),
                    short_number(MAX_MAGNITUDE)
                ));
            }
        }
        for (what, x) in [
            ("velocity", l.velocity),
            ("acceleration", l.acceleration),
            ("jerk", l.jerk),
        ] {
            // 0 (URDF 1.0) or infinite (urdf-rs, for attributes left out): none given.
            if x.is_nan() || x < 0.0 {
                return Err(format!(
                    "joint {:?}: {what} limit {x} must be positive (0 where none is given)",
                    j.name
                ));
            }
        }
    }
    let finite_pos = |x: f64| x.is_finite() && x > 0.0;
    let position: [[f64; 2]; 6] = core::array::from_fn(|k| {
        let l = &movable[k].limit;
        if !movable[k].continuous && lower_below_upper(l) {
            [l.lower, l.upper]
        } else {
            [f64::NEG_INFINITY, f64::INFINITY]
        }
    });
    let bound = |f: &dyn Fn(&urdf_rs::JointLimit) -> f64| {
        let v: [f64; 6] = core::array::from_fn(|k| {
            let x = f(&movable[k].limit);
            if finite_pos(x) {
                x
            } else {
                f64::INFINITY
            }
        });
        v.iter().any(|x| x.is_finite()).then_some(v)
    };
    Ok(JointLimits {
        position: position
            .iter()
            .any(|r| r[0].is_finite() || r[1].is_finite())
            .then_some(position),
        velocity: bound(&|l| l.velocity),
        acceleration: bound(&|l| l.acceleration),
        jerk: bound(&|l| l.jerk),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const KR6: &str = include_str!("../../examples/kuka_kr6_r700_sixx.urdf");

    #[test]
    fn limits_from_urdf_1_2_and_continuous_joints() {
        let t = KR6
            .replacen(
                "<robot name=\"kuka_kr6_r700_sixx\">",
                "<robot name=\"kuka_kr6_r700_sixx\" version=\"1.2\">",
                1,
            )
            .replacen(
                "name=\"joint_a6\" type=\"revolute\"",
                "name=\"joint_a6\" type=\"continuous\"",
                1,
            )
            .replacen(
                "effort=\"0\" velocity=\"6.283185307179586\"/>",
                "effort=\"0\" velocity=\"6.283185307179586\" acceleration=\"20\" jerk=\"400\"/>",
                1,
            );
        let imp = import_urdf(&t, "kr6.urdf", None, None).unwrap();
        assert!(imp.residual.is_exact(), "{:?}", imp.residual);
        let l = &imp.robot.limits;
        let p = l.position.unwrap();
        assert_eq!(p[5], [f64::NEG_INFINITY, f64::INFINITY]);
        assert_eq!(p[0], [-170f64.to_radians(), 170f64.to_radians()]);
        let a = l.acceleration.unwrap();
        assert_eq!(a[0], 20.0);
        assert!(a[1..].iter().all(|x| *x == f64::INFINITY));
        assert_eq!(l.jerk.unwrap()[0], 400.0);
        // Infinite limits survive the TOML round trip.
        let back = OpwRobot::from_toml_str(&imp.robot.to_toml(), "x").unwrap();
        assert_eq!(back, imp.robot);
    }

    #[test]
    fn bad_limits_are_errors_not_dropped() {
        let a1 = "lower=\"-2.9670597283903604\" upper=\"2.9670597283903604\" effort=\"0\" \
                  velocity=\"6.283185307179586\"";
        assert!(KR6.contains(a1));
        for (bad, says) in [
            (
                a1.replace("lower=\"-", "lower=\"")
                    .replace("upper=\"", "upper=\"-"),
                "not an interval",
            ),
            (
                a1.replace("lower=\"-2.9670597283903604\"", "lower=\"NaN\""),
                "not an interval",
            ),
            (
                a1.replace("velocity=\"6.283185307179586\"", "velocity=\"-1\""),
                "velocity limit -1",
            ),
            (
                a1.replace("velocity=\"6.283185307179586\"", "velocity=\"NaN\""),
                "velocity limit NaN",
            ),
        ] {
            let e = import_urdf(&KR6.replacen(a1, &bad, 1), "kr6.urdf", None, None)
                .unwrap_err()
                .to_string();
            assert!(e.contains("joint_a1") && e.contains(says), "{bad}: {e}");
        }
        // URDF's "none given": 0, 0 and a zero rate stay unbounded.
        let none = a1
            .replace(
                "lower=\"-2.9670597283903604\" upper=\"2.9670597283903604\"",
                "lower=\"0\" upper=\"0\"",
            )
            .replace("velocity=\"6.283185307179586\"", "velocity=\"0\"");
        let imp = import_urdf(&KR6.replacen(a1, &none, 1), "kr6.urdf", None, None).unwrap();
        let l = &imp.robot.limits;
        assert_eq!(l.position.unwrap()[0], [f64::NEG_INFINITY, f64::INFINITY]);
        assert_eq!(l.velocity.unwrap()[0], f64::INFINITY);
    }

    #[test]
    fn a_non_finite_axis_is_named_as_such() {
        let first_axis = KR6.find("<axis xyz=\"").unwrap();
        let end = first_axis + KR6[first_axis..].find("/>").unwrap();
        for (bad, says) in [
            ("0 nan 0", "<axis xyz> (value 2 of 3) is NaN (not finite)"),
            (
                "0 1e308 1e308",
                "<axis xyz> (value 2 of 3) is 1e308, beyond the limit 1e100",
            ),
        ] {
            let t = format!("{}<axis xyz=\"{bad}\"{}", &KR6[..first_axis], &KR6[end..]);
            let e = import_urdf(&t, "kr6.urdf", None, None)
                .unwrap_err()
                .to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn non_finite_or_huge_origins_are_named() {
        let at = KR6.find("name=\"joint_a3\"").unwrap();
        let from = at + KR6[at..].find("<origin").unwrap();
        let to = from + KR6[from..].find("/>").unwrap() + 2;
        for (attr, bad, says) in [
            (
                "rpy",
                "nan 0 0",
                "<origin rpy> (value 1 of 3) is NaN (not finite)",
            ),
            (
                "xyz",
                "1e308 0 0",
                "<origin xyz> (value 1 of 3) is 1e308, beyond the limit",
            ),
            (
                "xyz",
                "0 inf 0",
                "<origin xyz> (value 2 of 3) is inf (not finite)",
            ),
        ] {
            let other = if attr == "rpy" {
                "xyz=\"0 0 0\""
            } else {
                "rpy=\"0 0 0\""
            };
            let t = format!(
                "{}<origin {attr}=\"{bad}\" {other}/>{}",
                &KR6[..from],
                &KR6[to..]
            );
            let e = import_urdf(&t, "kr6.urdf", None, None)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("joint \"joint_a3\": ") && e.contains(says),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn duplicate_names_and_mimic_joints_are_refused() {
        let t = KR6.replace("name=\"joint_a3\"", "name=\"joint_a2\"");
        let e = import_urdf(&t, "kr6.urdf", None, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("two joints are named \"joint_a2\""), "{e}");
        let t = KR6.replacen("<link name=\"link_2\"/>", "<link name=\"link_1\"/>", 1);
        assert_ne!(t, KR6);
        let e = import_urdf(&t, "kr6.urdf", None, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("two links are named \"link_1\""), "{e}");
        let t = KR6.replacen(
            "<child link=\"link_6\"/>",
            "<child link=\"link_6\"/><mimic joint=\"joint_a5\" multiplier=\"2\"/>",
            1,
        );
        assert_ne!(t, KR6);
        let e = import_urdf(&t, "kr6.urdf", None, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("joint \"joint_a6\" mimics joint \"joint_a5\"")
                && e.contains("coupled joint"),
            "{e}"
        );
    }

    #[test]
    fn ill_formed_xml_says_where() {
        // An element left open: the closing tag that does not match, and where it opened.
        let t = KR6.replacen("<link name=\"link_1\"/>", "<link name=\"link_1\">", 1);
        assert_ne!(t, KR6);
        let open_line = t[..t.find("<link name=\"link_1\">").unwrap()]
            .matches('\n')
            .count()
            + 1;
        let e = import_urdf(&t, "kr6.urdf", None, None)
            .unwrap_err()
            .to_string();
        let last = t[..t.rfind("</robot>").unwrap()].matches('\n').count() + 1;
        assert!(
            e.starts_with(&format!("kr6.urdf:{last}:"))
                && e.contains("expected `</link>`, but `</robot>` was found")
                && e.contains(&format!(
                    "the <link> opened on line {open_line} is not closed"
                )),
            "{e}"
        );
        // A truncated file: the element it ends in, at its start.
        let cut = KR6.find("<joint name=\"joint_a4\"").unwrap();
        let t = &KR6[..cut];
        let robot_line = KR6[..KR6.find("<robot").unwrap()].matches('\n').count() + 1;
        let e = import_urdf(t, "kr6.urdf", None, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&format!("kr6.urdf:{robot_line}:"))
                && e.contains("the file ends inside the element <robot>"),
            "{e}"
        );
    }

    #[test]
    fn base_and_tip_options() {
        // The flange link (z along the base z, not joint 6): not an OPW flange frame.
        let imp = import_urdf(KR6, "kr6.urdf", None, Some("flange")).unwrap();
        assert!(imp.residual.tip.1 > 1.0, "{:?}", imp.residual);
        assert_eq!(imp.tip_link, "flange");
        let e = import_urdf(KR6, "kr6.urdf", Some("link_1"), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("has 5 revolute joints"), "{e}");
        let e = import_urdf(KR6, "kr6.urdf", Some("nope"), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no link named \"nope\""), "{e}");
        let e = import_urdf(KR6, "kr6.urdf", None, Some("base_link"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("has 0 revolute joints"), "{e}");
    }
}
