//! The commands of the `hmd` binary and their shared formatting.

use hmd_runtime::Hmd;
use std::io::Write;
use std::path::Path;

/// What a command returns: its exit code, or an error printed to stderr (exit 1).
pub type CliResult = Result<u8, Box<dyn std::error::Error>>;

/// Runs `$body` with the const `$k = order + 1` for `order` in `0..=MAX_ORDER`; larger
/// orders are an error (the runtime's algorithms take K as a const generic).
macro_rules! with_k {
    ($order:expr, $k:ident => $body:expr) => {{
        macro_rules! arm {
            ($kk:literal) => {{
                const $k: usize = $kk;
                $body
            }};
        }
        const _: () = assert!(hmd_runtime::MAX_ORDER == 10, "extend with_k");
        match $order {
            0 => arm!(1),
            1 => arm!(2),
            2 => arm!(3),
            3 => arm!(4),
            4 => arm!(5),
            5 => arm!(6),
            6 => arm!(7),
            7 => arm!(8),
            8 => arm!(9),
            9 => arm!(10),
            10 => arm!(11),
            n => Err(format!(
                "order {n} is not supported: hmd handles orders 0 to {}",
                hmd_runtime::MAX_ORDER
            )
            .into()),
        }
    }};
}
pub(crate) use with_k;

/// Writes to stdout; a closed pipe (`hmd demo | head`) is not an error worth a panic, any
/// other failure (a full disk) is an [`OutputError`] (exit status 1).
pub fn print(text: &str) -> Result<(), Box<dyn std::error::Error>> {
    write_stdout(text.as_bytes())
}

fn write_stdout(bytes: &[u8]) -> Result<(), Box<dyn std::error::Error>> {
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(OutputError(format!("cannot write to stdout: {e}")).into()),
    }
}

/// `alpha`, `alpha'`, `alpha''`, `alpha'''`, `alpha^(4)`, ...
pub fn derivative_name(base: &str, k: usize) -> String {
    match k {
        0..=3 => format!("{base}{}", "'".repeat(k)),
        _ => format!("{base}^({k})"),
    }
}

/// `rad`, `rad/s`, `rad/s^2`, ...
pub fn unit(base: &str, k: usize) -> String {
    match k {
        0 => base.to_string(),
        1 => format!("{base}/s"),
        _ => format!("{base}/s^{k}"),
    }
}

/// Table 1's layout: one row per joint, the time derivatives of alpha then of d, 4 decimals.
/// Cells for which `mark(joint, is_d, k)` is true get a `*` (the entries the paper lost).
pub fn derivative_table<const K: usize>(
    joints: &[Hmd<f64, K>; 3],
    mark: &dyn Fn(usize, bool, usize) -> bool,
) -> String {
    let w = 12;
    let mut s = format!("{:>5}", "i");
    for (base, u) in [("alpha", "rad"), ("d", "len")] {
        for k in 0..K {
            s.push_str(&format!(" {:>w$}", derivative_name(base, k)));
            let _ = u;
        }
    }
    s.push('\n');
    s.push_str(&format!("{:>5}", ""));
    for u in ["rad", "len"] {
        for k in 0..K {
            s.push_str(&format!(" {:>w$}", format!("[{}]", unit(u, k))));
        }
    }
    s.push('\n');
    for (i, j) in joints.iter().enumerate() {
        let (a, d) = j.derivatives();
        s.push_str(&format!("{:>5}", i + 1));
        for (is_d, v) in [(false, a), (true, d)] {
            for (k, x) in v.iter().enumerate() {
                // Beyond the column's width, exponent form (never a 100-digit decimal).
                let mut v = if x.abs() < 1e5 {
                    format!("{x:.4}")
                } else {
                    format!("{x:.4e}")
                };
                if v == "-0.0000" {
                    v = "0.0000".to_string();
                }
                let cell = format!("{v}{}", if mark(i, is_d, k) { "*" } else { " " });
                s.push_str(&format!(" {cell:>w$}"));
            }
        }
        s.push('\n');
    }
    s
}

/// Fig. 2's form: `alpha1_hat = (...) + eps0*(...)` per joint.
pub fn fig2_form<const K: usize>(joints: &[Hmd<f64, K>; 3]) -> String {
    let mut s = String::new();
    for (i, j) in joints.iter().enumerate() {
        s.push_str(&format!("  alpha{}_hat = {}\n", i + 1, j));
    }
    s
}

/// A 3-vector with 9 decimals, trailing zeros dropped.
pub fn vec3(v: [f64; 3]) -> String {
    let c = |x: f64| {
        let s = format!("{x:.9}");
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if s == "-0" {
            "0".to_string()
        } else {
            s
        }
    };
    format!("({}, {}, {})", c(v[0]), c(v[1]), c(v[2]))
}

/// Distance of two angles modulo 2 pi, in `[0, pi]`.
pub fn angle_distance(a: f64, b: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let d = (a - b).rem_euclid(tau);
    d.min(tau - d)
}

/// Exit status: at least one valid branch (or the command's work done).
pub const EXIT_OK: u8 = 0;
/// Exit status: an output could not be written (disk full, permissions).
pub const EXIT_FAILURE: u8 = 1;
/// Exit status: no valid branch (solve), or some trajectory sample without one.
pub const EXIT_NO_VALID_BRANCH: u8 = 2;
/// Exit status: `hmd trajectory` on an OPW arm: every sample valid, but a joint limit of
/// the robot file (position, velocity, acceleration or jerk) exceeded somewhere.
pub const EXIT_LIMITS_EXCEEDED: u8 = 3;
/// Exit status: a command-line usage error (unknown option, `--order 11`, an output that
/// would overwrite an input), as sysexits' EX_USAGE.
pub const EXIT_USAGE: u8 = 64;
/// Exit status: a bad input file (syntax, a wrong quantity, axis conditions), as EX_DATAERR.
pub const EXIT_BAD_INPUT: u8 = 65;

/// An error of the command line (exit [`EXIT_USAGE`]).
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// An output that could not be written (exit [`EXIT_FAILURE`]).
#[derive(Debug)]
pub struct OutputError(pub String);

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for OutputError {}

/// The exit status of an error: usage, output, else bad input.
pub fn exit_code(e: &(dyn std::error::Error + 'static)) -> u8 {
    if e.is::<UsageError>() {
        EXIT_USAGE
    } else if e.is::<OutputError>() {
        EXIT_FAILURE
    } else {
        EXIT_BAD_INPUT
    }
}

/// The largest forward-kinematics residual a branch reported valid may have, relative to
/// `max(1, largest target coefficient)`: a second gate beside the order-aware status bits,
/// so a branch whose forward kinematics misses the target is never printed as valid (F3).
pub const FK_RESIDUAL_GATE: f64 = 1e-6;

/// Whether a branch is reported valid: every status bit set and the forward-kinematics
/// residual within [`FK_RESIDUAL_GATE`] of the target's scale.
pub fn accepted(status_valid: bool, fk_residual: f64, target_scale: f64) -> bool {
    status_valid && fk_residual <= FK_RESIDUAL_GATE * target_scale.max(1.0)
}

/// The largest coefficient magnitude of a tensor (its scale for [`accepted`]).
pub fn tensor_scale<const K: usize>(t: &hmd_runtime::DualTensor<f64, K>) -> f64 {
    t.0.iter()
        .flatten()
        .flat_map(|h| h.re.c.iter().chain(h.du.c.iter()))
        .fold(0.0f64, |m, x| m.max(x.abs()))
}

/// True when two paths name the same existing file: the same canonical path or (Unix)
/// the same device and inode, so a hard link or another spelling is caught too.
fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(x), Ok(y)) = (a.canonicalize(), b.canonicalize()) {
        if x == y {
            return true;
        }
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// Refuses an output path that names one of the command's input files.
pub fn refuse_inputs(out: &Path, inputs: &[&Path]) -> Result<(), UsageError> {
    for i in inputs {
        if same_file(out, i) {
            return Err(UsageError(format!(
                "refusing to write {}: it is the input file {} of this command",
                crate::escape(&out.display().to_string()),
                crate::escape(&i.display().to_string())
            )));
        }
    }
    Ok(())
}

/// Writes `text` to `out` atomically: a temporary file in the same directory, then a
/// rename, so a failure (a full disk) never leaves a truncated file; `-` is stdout.
/// Refuses to overwrite any of `inputs`. A symbolic link is followed (the file it names
/// is replaced, the link stays), and what is not a regular file (a device such as
/// /dev/null, a named pipe) is written into, never replaced by a file.
pub fn write_atomic(
    out: &Path,
    text: &[u8],
    inputs: &[&Path],
) -> Result<(), Box<dyn std::error::Error>> {
    if out == Path::new("-") {
        return write_stdout(text);
    }
    refuse_inputs(out, inputs)?;
    let shown = crate::escape(&out.display().to_string());
    let fail = |e: std::io::Error| OutputError(format!("cannot write {shown}: {e}"));
    let resolved;
    let out = match std::fs::symlink_metadata(out) {
        Ok(m) if m.file_type().is_symlink() => {
            resolved = std::fs::canonicalize(out).map_err(|e| {
                OutputError(format!(
                    "cannot write {shown}: a symbolic link whose target cannot be resolved ({e})"
                ))
            })?;
            resolved.as_path()
        }
        _ => out,
    };
    if let Ok(m) = std::fs::metadata(out) {
        if !m.is_file() && !m.is_dir() {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(out)
                .map_err(fail)?;
            return f
                .write_all(text)
                .and_then(|_| f.flush())
                .map_err(|e| fail(e).into());
        }
    }
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let file_name = out
        .file_name()
        .ok_or_else(|| OutputError(format!("cannot write {shown}: not a file name")))?;
    let tmp = dir.join(format!(
        ".{}.hmd-tmp-{}",
        file_name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text)?;
        f.sync_all()?;
        std::fs::rename(&tmp, out)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(e).into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_residual_gate_rejects_what_f3_found() {
        // F3's branches: status bits set, residuals 5.7e3 and 2.1e10 on unit-sized targets.
        assert!(!accepted(true, 5.7e3, 1.0));
        assert!(!accepted(true, 2.1e10, 10.0));
        assert!(!accepted(true, f64::NAN, 1.0));
        assert!(!accepted(true, f64::INFINITY, 1.0));
        assert!(!accepted(false, 0.0, 1.0));
        assert!(accepted(true, 1e-12, 1.0));
        // Relative to the target's scale above 1.
        assert!(accepted(true, 5e-4, 1e3));
        assert!(!accepted(true, 2e-3, 1e3));
    }

    #[test]
    fn derivative_table_cells_keep_their_width() {
        let j = [
            Hmd::<f64, 1>::from_dual(2.0722, 3.248369763473975e100),
            Hmd::from_dual(-1.5, -99999.99994),
            Hmd::from_dual(-0.0, -1e5),
        ];
        let t = derivative_table(&j, &|_, _, _| false);
        let rows: Vec<&str> = t.lines().skip(2).collect();
        assert_eq!(rows.len(), 3, "{t}");
        assert!(rows[0].contains(" 3.2484e100 "), "{t}");
        assert!(rows[1].contains(" -99999.9999 "), "{t}");
        assert!(
            rows[2].contains(" 0.0000 ") && rows[2].contains(" -1.0000e5 "),
            "{t}"
        );
        for r in &rows {
            assert!(r.len() <= 5 + 2 * 13, "a cell wider than its column: {r:?}");
        }
    }

    #[test]
    fn exit_codes_by_error_kind() {
        let usage: Box<dyn std::error::Error> = UsageError("x".into()).into();
        let output: Box<dyn std::error::Error> = OutputError("x".into()).into();
        let other: Box<dyn std::error::Error> = "bad file".into();
        assert_eq!(exit_code(usage.as_ref()), EXIT_USAGE);
        assert_eq!(exit_code(output.as_ref()), EXIT_FAILURE);
        assert_eq!(exit_code(other.as_ref()), EXIT_BAD_INPUT);
        let codes = [
            EXIT_OK,
            EXIT_FAILURE,
            EXIT_NO_VALID_BRANCH,
            EXIT_LIMITS_EXCEEDED,
            EXIT_USAGE,
            EXIT_BAD_INPUT,
        ];
        for (i, a) in codes.iter().enumerate() {
            assert!(codes[i + 1..].iter().all(|b| a != b), "distinct");
        }
    }
}
