//! `hmd demo` against the paper's printed Fig. 2 and Table 1.

use crate::common::{angle_distance, hmd, paper_example};

/// Fig. 2 as printed in the paper (alpha1 of the primary solution checked separately).
const FIG2: [&str; 5] = [
    "alpha2_hat = (-1.910633236 + 4.242640687*eps^3) + eps0*(-3.138071187 + 8.485281374*eps + 24.04163056*eps^2 - 53.033008589*eps^3)",
    "alpha3_hat = (1.910633236 - 1.414213562*eps^2) + eps0*(-5.1045695 - 8.485281374*eps + 27.455844123*eps^2 + 32.526911935*eps^3)",
    "alpha1_hat = (6*eps - 1*eps^2 + 3*eps^3) + eps0*(1 + 38.828427125*eps^2 - 6*eps^3)",
    "alpha2_hat = (-4.242640687*eps^3) + eps0*(-8.485281374*eps - 24.04163056*eps^2 + 53.033008589*eps^3)",
    "alpha3_hat = (-1.414213562*eps^2) + eps0*(-8.485281374*eps + 27.455844123*eps^2 + 41.012193309*eps^3)",
];

/// Table 1 as printed (NaN where the paper lost the entry), rows joint 1..3, solutions 1, 2.
const NA: f64 = f64::NAN;
#[allow(clippy::approx_constant)] // 3.1415 is the paper's printed (truncated) pi
const TABLE1: [[[f64; 8]; 3]; 2] = [
    [
        [3.1415, 6.0, -2.0, NA, NA, NA, 9.6568, 324.0],
        [
            -1.9106, 0.0, 0.0, 25.4558, -3.1380, 8.4852, 48.0832, -318.1980,
        ],
        [
            1.9106, 0.0, -2.8284, 0.0, -5.1045, -8.4852, 54.9116, 195.1614,
        ],
    ],
    [
        [0.0, 6.0, -2.0, 18.0, 1.0, 0.0, 77.6568, -36.0],
        [0.0, 0.0, 0.0, -25.4558, 0.0, -8.4852, -48.0832, 318.1980],
        [0.0, 0.0, -2.8284, 0.0, 0.0, -8.4852, 54.9116, 246.0731],
    ],
];

fn table_rows(out: &str, solution: usize) -> Vec<Vec<f64>> {
    let start = out
        .find(&format!("Solution {solution}\n"))
        .expect("table present");
    out[start..]
        .lines()
        .skip(3)
        .take(3)
        .map(|l| {
            l.split_whitespace()
                .skip(1)
                .map(|c| c.trim_end_matches('*').parse::<f64>().unwrap())
                .collect()
        })
        .collect()
}

#[test]
fn demo_reproduces_fig2_and_table1() {
    let (code, out, err) = hmd(&["demo"]);
    assert_eq!(code, 0, "{err}");
    for line in FIG2 {
        assert!(out.contains(line), "missing Fig. 2 line {line}\n{out}");
    }
    // alpha1 of the primary solution: +pi in the paper, -pi is the same angle (ERRATA 2).
    let rest = " + 6*eps - 1*eps^2 - 3*eps^3) + eps0*(-1 - 12*eps + 4.828427125*eps^2 + 54*eps^3)";
    assert!(
        out.contains(&format!("alpha1_hat = (3.141592654{rest}"))
            || out.contains(&format!("alpha1_hat = (-3.141592654{rest}")),
        "{out}"
    );
    // Table 1, 4 decimals as printed (the paper truncates, so allow 2e-4).
    let fig2 = &paper_example()["solutions_as_printed_in_fig2"];
    for s in 0..2 {
        let rows = table_rows(&out, s + 1);
        for j in 0..3 {
            assert_eq!(rows[j].len(), 8);
            for c in 0..8 {
                let printed = TABLE1[s][j][c];
                let got = rows[j][c];
                let expect = if printed.is_nan() {
                    // ERRATA 3: recover the lost entry from Fig. 2: k! times the coefficient.
                    let (part, k) = if c < 4 { ("re", c) } else { ("du", c - 4) };
                    let fact = [1.0, 1.0, 2.0, 6.0][k];
                    fig2[s][j][part][k].as_f64().unwrap() * fact
                } else {
                    printed
                };
                let diff = if c == 0 {
                    angle_distance(got, expect)
                } else {
                    (got - expect).abs()
                };
                assert!(
                    diff < 2e-4,
                    "solution {} joint {} column {c}: {got} vs {expect}",
                    s + 1,
                    j + 1
                );
            }
        }
    }
    // The three lost entries are marked and equal -18, -1, -12.
    assert!(out.contains("-18.0000*") && out.contains("-1.0000*") && out.contains("-12.0000*"));
    // Status and residual of both branches.
    assert_eq!(
        out.matches("0b1111 (REACHABLE | REGULAR | NONDEGENERATE | FINITE), valid")
            .count(),
        2
    );
    let residuals: Vec<f64> = out
        .lines()
        .filter_map(|l| l.trim().strip_prefix("forward-kinematics residual: "))
        .map(|r| r.split_whitespace().next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(residuals.len(), 2);
    assert!(residuals.iter().all(|r| *r < 1e-11), "{residuals:?}");
    // The erratum it corrects: the sign of u2's moment.
    assert!(out.contains("ERRATA 1"));
    assert!(out.contains("eps0 (0.353553391, 0, 0.353553391)"));
    assert!(out.contains("moment is not orthogonal to direction"));
}

#[test]
fn demo_survives_a_closed_pipe() {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_hmd"))
        .arg("demo")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away at once
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
}

/// A stdout that cannot take the output (a full disk: /dev/full) is an output failure,
/// exit status 1, not a bad input file (65); a closed pipe is not an error at all.
#[test]
fn full_stdout_exits_1() {
    let full = match std::fs::OpenOptions::new().write(true).open("/dev/full") {
        Ok(f) => f,
        Err(_) => return, // not Linux: no /dev/full to write to
    };
    for args in [
        &["demo"][..],
        &[&crate::common::EMIT_C_PAPER_0[..], &["-"]].concat()[..],
        &["--help"][..],
        &["solve", "--help"][..],
        &["--version"][..],
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_hmd"))
            .args(args)
            .current_dir(crate::common::root())
            .stdout(full.try_clone().unwrap())
            .output()
            .expect("the hmd binary runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "hmd {args:?}: {stderr}");
        assert!(stderr.contains("cannot write to stdout"), "{stderr}");
    }
}
