//! `hmd emit-c`, `hmd emit-rust`, `hmd stats`: the code generator of this crate.

use crate::output::{print, write_atomic, CliResult, UsageError};
use hmd::files::Robot;
use hmd_codegen::{
    c_header, op_count_table, op_counts, rust_source, Axes, CodegenError, KernelSpec, ScalarType,
};
use std::path::Path;

fn spec(robot: &Robot, order: usize, runtime_axes: bool) -> KernelSpec {
    spec_for(robot, order, runtime_axes, ScalarType::F64)
}

fn spec_for(robot: &Robot, order: usize, runtime_axes: bool, scalar: ScalarType) -> KernelSpec {
    KernelSpec {
        name: robot.name.clone(),
        order,
        axes: if runtime_axes {
            Axes::Runtime
        } else {
            Axes::Constant(robot.lines)
        },
        scalar,
    }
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

/// Why `prefix` cannot name the C kernels, beyond codegen's identifier check: C reserves
/// identifiers that begin with `_` at file scope and C++ any with `__`; and the macros
/// and include guard are the prefix in upper case, so `arm` and `ARM` would collide.
fn prefix_problem(prefix: &str) -> Option<&'static str> {
    if prefix.starts_with('_') {
        Some("C reserves identifiers that begin with `_` at file scope")
    } else if prefix.contains("__") {
        Some("C++ reserves identifiers that contain `__`")
    } else if prefix.chars().any(|c| c.is_ascii_uppercase()) {
        Some(
            "it must be lower case: the macros and include guard are the prefix in upper \
             case (`arm` and `ARM` would share them)",
        )
    } else {
        None
    }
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
    out: Option<&Path>,
) -> CliResult {
    let input = robot;
    let robot = Robot::from_file(robot)?;
    let spec = spec_for(&robot, order, axes.0, scalar(axes.1)?);
    if let Some(p) = prefix {
        if let Some(why) = prefix_problem(p) {
            return Err(UsageError(format!("--prefix {}: {why}", crate::escape(p))).into());
        }
    } else if let Some(why) = prefix_problem(&robot.name) {
        return Err(format!(
            "the robot name `{}` cannot be the C prefix ({why}): choose one with --prefix NAME",
            crate::escape(&robot.name)
        )
        .into());
    }
    // The robot name is the default prefix when it is a valid identifier; it is never
    // mangled silently into one.
    let header = match prefix {
        Some(p) => c_header(&spec, p).map_err(|e| UsageError(format!("--prefix: {e}")))?,
        None => c_header(&spec, &robot.name).map_err(|e| match e {
            CodegenError::Name { name, reason } if name == robot.name => format!(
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
pub fn emit_rust(robot: &Path, order: usize, axes: (bool, &str), out: Option<&Path>) -> CliResult {
    let input = robot;
    let robot = Robot::from_file(robot)?;
    let source = rust_source(&spec_for(&robot, order, axes.0, scalar(axes.1)?))?;
    write_or_print(&source, out, input)
}

/// `hmd stats`.
pub fn stats(robot: &Path, order: Option<usize>) -> CliResult {
    let robot = Robot::from_file(robot)?;
    let text = match order {
        None => op_count_table(&crate::escape(&robot.name), robot.lines, 0..=4)?,
        Some(n) => {
            let c = op_counts(&spec(&robot, n, false))?;
            let r = op_counts(&spec(&robot, n, true))?;
            format!(
                "Operation counts of the kernels of {} at order {n} (K = {}):\n\
                 ik, traced generic code:        {}\n\
                 ik, emitted (constant axes):    {}\n\
                 ik, emitted (runtime axes):     {}\n\
                 fk, traced generic code:        {}\n\
                 fk, emitted (constant axes):    {}\n\
                 fk, emitted (runtime axes):     {}\n",
                crate::escape(&robot.name),
                n + 1,
                c.ik_before,
                c.ik_after,
                r.ik_after,
                c.fk_before,
                c.fk_after,
                r.fk_after
            )
        }
    };
    print(&text)?;
    Ok(0)
}
