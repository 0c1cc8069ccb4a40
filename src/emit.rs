//! `hmd emit-c`, `hmd emit-rust`, `hmd stats`: the code generator of this crate.

use crate::output::{print, CliResult};
use hmd::files::Robot;
use hmd_codegen::{c_header, op_count_table, op_counts, rust_source, Axes, KernelSpec};
use std::path::Path;

fn spec(robot: &Robot, order: usize, runtime_axes: bool) -> KernelSpec {
    KernelSpec {
        name: robot.name.clone(),
        order,
        axes: if runtime_axes {
            Axes::Runtime
        } else {
            Axes::Constant(robot.lines)
        },
    }
}

fn write_or_print(text: &str, out: Option<&Path>) -> CliResult {
    match out {
        Some(p) => {
            std::fs::write(p, text).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
            eprintln!("hmd: wrote {}", p.display());
        }
        None => print(text)?,
    }
    Ok(0)
}

/// A C identifier from a robot name (the default prefix).
fn default_prefix(name: &str) -> String {
    let mut p: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if p.is_empty() || p.starts_with(|c: char| c.is_ascii_digit()) {
        p.insert_str(0, "hmd_");
    }
    p
}

/// `hmd emit-c`.
pub fn emit_c(
    robot: &Path,
    order: usize,
    prefix: Option<&str>,
    runtime_axes: bool,
    out: Option<&Path>,
) -> CliResult {
    let robot = Robot::from_file(robot)?;
    let prefix = prefix.map_or_else(|| default_prefix(&robot.name), str::to_string);
    let header = c_header(&spec(&robot, order, runtime_axes), &prefix)?;
    write_or_print(&header, out)
}

/// `hmd emit-rust`.
pub fn emit_rust(robot: &Path, order: usize, runtime_axes: bool, out: Option<&Path>) -> CliResult {
    let robot = Robot::from_file(robot)?;
    let source = rust_source(&spec(&robot, order, runtime_axes))?;
    write_or_print(&source, out)
}

/// `hmd stats`.
pub fn stats(robot: &Path, order: Option<usize>) -> CliResult {
    let robot = Robot::from_file(robot)?;
    let text = match order {
        None => op_count_table(&robot.name, robot.lines, 0..=4)?,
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
                robot.name,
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
