//! `hmd import-urdf`: a URDF's six revolute joints fitted as an OPW arm, written as a
//! robot TOML, with the residual of the fit.

use crate::output::{print, CliResult};
use hmd::files::{import_urdf, FileError, OpwRobot, UrdfImport, URDF_FK_SAMPLES};
use std::path::Path;

/// The joint names, control characters escaped, joined by `, `.
fn joint_names(imp: &UrdfImport) -> String {
    let names: Vec<String> = imp.joint_names.iter().map(|n| crate::escape(n)).collect();
    names.join(", ")
}

/// `file` is shown as given (control characters escaped by the caller).
fn report(imp: &UrdfImport, file: &str) -> String {
    let r = &imp.residual;
    let p = &imp.robot.parameters;
    let mut s = format!(
        "{file}: robot {:?}, base link {:?}, tip link {:?}, joints {}\n",
        imp.robot.name,
        imp.base_link,
        imp.tip_link,
        joint_names(imp)
    );
    s.push_str(&format!(
        "OPW fit [m]: a1 = {:.9}, a2 = {:.9}, b = {:.9}, c1 = {:.9}, c2 = {:.9}, c3 = {:.9}, c4 = {:.9}\n",
        p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4
    ));
    s.push_str(&format!(
        "offsets [rad]: {:?}\nsign corrections: {:?}\n",
        imp.robot.offsets, imp.robot.sign_corrections
    ));
    s.push_str(
        "Residual at joint values 0 (URDF joint origin to fitted line, angle between axes):\n",
    );
    for (k, (d, a)) in r.joints.iter().enumerate() {
        s.push_str(&format!(
            "  joint {} ({}): {d:.3e} m, {a:.3e} rad\n",
            k + 1,
            crate::escape(&imp.joint_names[k])
        ));
    }
    s.push_str(&format!(
        "  flange ({}): {:.3e} m, {:.3e} rad\n",
        crate::escape(&imp.tip_link),
        r.tip.0,
        r.tip.1
    ));
    s.push_str(&format!(
        "Forward kinematics, fitted arm vs the URDF's transforms, {URDF_FK_SAMPLES} random joint sets: \
         up to {:.3e} m, {:.3e} rad\n",
        r.fk.0, r.fk.1
    ));
    s.push_str(&format!(
        "Distance from an exact OPW arm: {:.3e} m, {:.3e} rad (the largest of the above)\n",
        r.max_distance(),
        r.max_angle(),
    ));
    s
}

fn toml_of(imp: &UrdfImport, file: &str) -> String {
    let r = &imp.residual;
    let mut s = format!(
        "# Imported by `hmd import-urdf` from {file} (base link {:?}, tip link {:?};\n\
         # joints {}).\n\
         # Distance from an exact OPW arm: {:.3e} m, {:.3e} rad (joint lines at joint values 0,\n\
         # flange, and forward kinematics at {URDF_FK_SAMPLES} random joint sets).\n",
        imp.base_link,
        imp.tip_link,
        joint_names(imp),
        r.max_distance(),
        r.max_angle()
    );
    if !imp.robot.limits.is_empty() {
        s.push_str("# Limits from the URDF (inf: none given).\n");
    }
    s.push_str(&imp.robot.to_toml());
    s
}

/// `hmd import-urdf`.
pub fn run(
    urdf: &Path,
    out: Option<&Path>,
    base: Option<&str>,
    tip: Option<&str>,
    tolerance: f64,
    angle_tolerance: f64,
) -> CliResult {
    if !(tolerance >= 0.0 && angle_tolerance >= 0.0) {
        return Err(crate::output::UsageError(
            "--tolerance and --angle-tolerance must be non-negative".into(),
        )
        .into());
    }
    let raw_file = urdf.display().to_string();
    let text = hmd::files::read_file(urdf)?;
    let imp = import_urdf(&text, &raw_file, base, tip)?;
    let file = crate::escape(&raw_file);
    let r = &imp.residual;
    let text_report = report(&imp, &file);
    // The report goes to stdout when the TOML goes to a file, else to stderr.
    match out {
        Some(p) if p != Path::new("-") => print(&text_report)?,
        _ => eprint!("{text_report}"),
    }
    let (d, a) = (r.max_distance(), r.max_angle());
    let (wd, wa) = r.worst();
    let (ld, la) = r.lines_max();
    let sizes = format!(
        "joint lines up to {ld:.3e} m ({wd}) and {la:.3e} rad ({wa}) from the fitted OPW arm's, \
         forward kinematics up to {:.3e} m and {:.3e} rad from the URDF's",
        r.fk.0, r.fk.1
    );
    if !(d <= tolerance && a <= angle_tolerance) {
        return Err(format!(
            "{file}: not an OPW arm within the tolerance ({tolerance:e} m, {angle_tolerance:e} rad): \
             {sizes}; an OPW arm \
             has joint 1 along the base z axis, joints 2 and 3 parallel and perpendicular to it, \
             joints 4, 5, 6 meeting in one point (a spherical wrist) and the flange z along joint 6 \
             (choose the frames with --base and --tip)"
        )
        .into());
    }
    if !r.is_exact() {
        eprintln!(
            "hmd: warning: {file} is not an exact OPW arm: {sizes}; accepted within the \
             tolerance ({tolerance:e} m, {angle_tolerance:e} rad). The OPW solution is exact for \
             the fitted arm, not for the URDF."
        );
    }
    let toml = toml_of(&imp, &file);
    // Check that the file reads back as written.
    let back = OpwRobot::from_toml_str(&toml, "(import-urdf output)").map_err(|e: FileError| {
        format!("internal error: the imported robot file does not read back: {e}")
    })?;
    if back != imp.robot {
        return Err("internal error: the imported robot file does not read back exactly".into());
    }
    match out {
        Some(p) if p != Path::new("-") => {
            crate::output::write_atomic(p, toml.as_bytes(), &[urdf])?;
            print(&format!(
                "Wrote {}\n",
                crate::escape(&p.display().to_string())
            ))?;
        }
        _ => print(&toml)?,
    }
    Ok(0)
}
