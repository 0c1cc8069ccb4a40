//! The commands of the `hmd` binary and their shared formatting.

use hmd_runtime::Hmd;
use std::io::Write;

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

/// Writes to stdout; a closed pipe (`hmd demo | head`) is not an error worth a panic.
pub fn print(text: &str) -> Result<(), Box<dyn std::error::Error>> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(format!("cannot write to stdout: {e}").into()),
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
                let mut v = format!("{x:.4}");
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
