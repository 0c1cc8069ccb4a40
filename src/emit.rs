//! `hmd emit-c`, `hmd emit-rust`, `hmd stats`: the code generator of this crate.

use crate::output::{print, write_atomic, CliResult, UsageError};
use hmd::files::RobotFile;
use hmd_codegen::{
    c_header_with, op_count_table_for, op_counts, rust_source_with, Axes, CodegenError,
    EmitOptions, KernelSpec, ScalarType,
};
use std::path::Path;

/// The constant geometry of a robot file: a 3C chain's lines or an OPW arm (checked).
fn constant_axes(robot: &RobotFile) -> Result<Axes, Box<dyn std::error::Error>> {
    Ok(match robot {
        RobotFile::Chain3C(r) => Axes::Constant(r.lines),
        RobotFile::Opw(r) => Axes::Opw(
            r.arm()
                .map_err(|e| format!("robot `{}`: {e}", crate::escape(&r.name)))?,
        ),
    })
}

/// The runtime-geometry variant of a robot file's kind (`axes[18]` or OPW `params[19]`).
fn runtime_axes(robot: &RobotFile) -> Axes {
    match robot {
        RobotFile::Chain3C(_) => Axes::Runtime,
        RobotFile::Opw(_) => Axes::OpwRuntime,
    }
}

fn spec(
    robot: &RobotFile,
    order: usize,
    runtime: bool,
) -> Result<KernelSpec, Box<dyn std::error::Error>> {
    spec_for(robot, order, runtime, ScalarType::F64)
}

fn spec_for(
    robot: &RobotFile,
    order: usize,
    runtime: bool,
    scalar: ScalarType,
) -> Result<KernelSpec, Box<dyn std::error::Error>> {
    if matches!(robot, RobotFile::Opw(_)) && scalar != ScalarType::F64 {
        return Err(UsageError(format!(
            "--scalar: robot `{}` is an OPW arm, whose kernels are double precision only \
             (the status tolerances of hmd_runtime::OpwArm are those of f64)",
            crate::escape(robot.name())
        ))
        .into());
    }
    Ok(KernelSpec {
        name: robot.name().to_string(),
        order,
        axes: if runtime {
            runtime_axes(robot)
        } else {
            constant_axes(robot)?
        },
        scalar,
    })
}

fn write_or_print(text: &str, out: Option<&Path>, input: &Path) -> CliResult {
    match out {
        Some(p) if p != Path::new("-") => {
            write_atomic(p, text.as_bytes(), &[input])?;
            eprintln!("hmd: wrote {}", crate::escape(&p.display().to_string()));
        }
        _ => print(text)?,
    }
    Ok(0)
}

/// What a C prefix is, for the messages: the emitted names are `PREFIX_ik`, `PREFIX_fk`,
/// ... and the macros and include guard `PREFIX_ORDER`, ... in upper case.
const PREFIX_RULE: &str = "a prefix is lower-case ASCII letters, digits and `_`, begins with a \
     letter, does not end with `_` and holds no `__` (e.g. --prefix arm gives arm_ik, arm_fk, \
     ARM_ORDER)";

/// Why `prefix` cannot name the C kernels (`None` when it can), checked here in full so the
/// message says what is wrong and what a prefix is. C reserves identifiers that begin with
/// `_` and an upper-case letter (the macros `_X_ORDER` of `_x`) or with `__`, C++ any that
/// holds `__` (`arm__ik` of `arm_`); the macros and include guard are the prefix in upper
/// case, so `arm` and `ARM` would collide. Keywords are left to codegen's check.
fn prefix_problem(prefix: &str) -> Option<String> {
    let why = if prefix.is_empty() {
        "it is empty".to_string()
    } else if prefix.starts_with('_') {
        format!(
            "it begins with `_`: the macros and include guard are the prefix in upper case \
             ({}_ORDER), and C reserves identifiers that begin with `_` and an upper-case \
             letter",
            prefix.to_ascii_uppercase()
        )
    } else if let Some(c) = prefix
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
    {
        format!(
            "it holds {:?}, which is not an ASCII letter, digit or `_`",
            c
        )
    } else if prefix.chars().any(|c| c.is_ascii_uppercase()) {
        "it must be lower case: the macros and include guard are the prefix in upper case \
         (`arm` and `ARM` would share them)"
            .to_string()
    } else if prefix.starts_with(|c: char| c.is_ascii_digit()) {
        "it begins with a digit: a C name begins with a letter".to_string()
    } else if prefix.contains("__") {
        "it holds `__`, which C++ reserves in every identifier".to_string()
    } else if prefix.ends_with('_') {
        format!(
            "it ends with `_`: the names join it with `_` ({prefix}_ik), and C++ reserves \
             identifiers that hold `__`"
        )
    } else {
        return None;
    };
    Some(format!("{why}; {PREFIX_RULE}"))
}

/// The `--scalar` value (`double`/`f64`, `float`/`f32`; clap checks the spelling).
fn scalar(name: &str) -> Result<ScalarType, String> {
    ScalarType::parse(name)
        .filter(|s| s.is_float())
        .ok_or_else(|| format!("--scalar {name}: expected double/f64 or float/f32"))
}

/// `hmd emit-c`; `axes` is (`--runtime-axes`, `--scalar`).
pub fn emit_c(
    robot: &Path,
    order: usize,
    prefix: Option<&str>,
    axes: (bool, &str),
    options: &EmitOptions,
    out: Option<&Path>,
) -> CliResult {
    let input = robot;
    let robot = RobotFile::from_file(robot)?;
    let spec = spec_for(&robot, order, axes.0, scalar(axes.1)?)?;
    if let Some(p) = prefix {
        if let Some(why) = prefix_problem(p) {
            return Err(UsageError(format!("--prefix `{}`: {why}", crate::escape(p))).into());
        }
    } else if let Some(why) = prefix_problem(robot.name()) {
        return Err(format!(
            "the robot name `{}` cannot be the C prefix ({why}): choose one with --prefix NAME",
            crate::escape(robot.name())
        )
        .into());
    }
    // The robot name is the default prefix when it is a valid identifier; it is never
    // mangled silently into one.
    let header = match prefix {
        Some(p) => {
            c_header_with(&spec, p, options).map_err(|e| UsageError(format!("--prefix: {e}")))?
        }
        None => c_header_with(&spec, robot.name(), options).map_err(|e| match e {
            CodegenError::Name { name, reason } if name == robot.name() => format!(
                "the robot name `{name}` cannot be the C prefix ({reason}): choose one with \
                 --prefix NAME"
            )
            .into(),
            e => Box::<dyn std::error::Error>::from(e),
        })?,
    };
    write_or_print(&header, out, input)
}

/// `hmd emit-rust`; `axes` is (`--runtime-axes`, `--scalar`).
pub fn emit_rust(
    robot: &Path,
    order: usize,
    axes: (bool, &str),
    options: &EmitOptions,
    out: Option<&Path>,
) -> CliResult {
    let input = robot;
    let robot = RobotFile::from_file(robot)?;
    let source = rust_source_with(&spec_for(&robot, order, axes.0, scalar(axes.1)?)?, options)?;
    write_or_print(&source, out, input)
}

/// `hmd stats`.
pub fn stats(robot: &Path, order: Option<usize>) -> CliResult {
    let robot = RobotFile::from_file(robot)?;
    let text = match order {
        None => op_count_table_for(&crate::escape(robot.name()), constant_axes(&robot)?, 0..=4)?,
        Some(n) => {
            let (cs, rs) = (spec(&robot, n, false)?, spec(&robot, n, true)?);
            let c = op_counts(&cs)?;
            let r = op_counts(&rs)?;
            let tracked = |s| {
                hmd_codegen::kernel(hmd_codegen::abi::KernelKind::IkTracked, s)
                    .map(|k| k.counts_after())
            };
            let (ct, rt) = (tracked(&cs)?, tracked(&rs)?);
            let (constant, runtime) = match robot {
                RobotFile::Chain3C(_) => ("(constant axes):   ", "(runtime axes):    "),
                RobotFile::Opw(_) => ("(constant params): ", "(runtime params):  "),
            };
            format!(
                "Operation counts of the kernels of {} at order {n} (K = {}):\n\
                 ik, traced generic code:        {}\n\
                 ik, emitted {constant} {}\n\
                 ik, emitted {runtime} {}\n\
                 fk, traced generic code:        {}\n\
                 fk, emitted {constant} {}\n\
                 fk, emitted {runtime} {}\n\
                 ik_tracked (--tracked: the running error bound), emitted\n\
                 \x20 {constant}           {}\n\
                 \x20 {runtime}           {}\n",
                crate::escape(robot.name()),
                n + 1,
                c.ik_before,
                c.ik_after,
                r.ik_after,
                c.fk_before,
                c.fk_after,
                r.fk_after,
                ct,
                rt
            )
        }
    };
    print(&text)?;
    Ok(0)
}
