//! `hmd check` and `--help` on every command.

use crate::common::{hmd, scratch};

fn value_after(out: &str, key: &str) -> f64 {
    let i = out.find(key).unwrap_or_else(|| panic!("{key} in {out}")) + key.len();
    out[i..].split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn check_reports_the_axis_conditions() {
    let (code, out, err) = hmd(&["check", "--robot", "examples/paper_arm.toml"]);
    assert_eq!(code, 0, "{err}");
    // u1 = x, u2 = (x + z)/sqrt 2, u3 = -(x + y)/sqrt 2: |u2 x u1| = sin 45 deg,
    // u2 . u3 = -1/2 so |u2 x u3| = sqrt(3)/2.
    let s21 = value_after(&out, "|u2 x u1| = ");
    let s23 = value_after(&out, "|u2 x u3| = ");
    assert!((s21 - 0.5f64.sqrt()).abs() < 1e-9, "{s21}");
    assert!((s23 - 0.75f64.sqrt()).abs() < 1e-9, "{s23}");
    assert_eq!(out.matches("pass").count(), 2);
    assert!(out.contains("OK:"));
    let (code, out, _) = hmd(&["check", "--robot", "examples/skew_arm.toml"]);
    assert_eq!(code, 0);
    assert!(out.contains("robot skew_arm"));
}

#[test]
fn check_fails_on_parallel_axes() {
    let dir = scratch("check_parallel");
    let p = dir.join("parallel.toml");
    std::fs::write(
        &p,
        "name = \"flat\"\n[[joint]]\ndirection = [0, 0, 1]\npoint = [0, 0, 0]\n\
         [[joint]]\ndirection = [0, 0, 2]\npoint = [1, 0, 0]\n\
         [[joint]]\ndirection = [1, 0, 0]\npoint = [0, 0, 0]\n",
    )
    .unwrap();
    let p = p.to_str().unwrap();
    let (code, out, err) = hmd(&["check", "--robot", p]);
    assert_eq!(code, 65);
    assert!(out.contains("|u2 x u1| = 0.000000000  FAIL"), "{out}");
    assert!(err.contains(p), "{err}");
    // The other commands refuse the robot, naming the joints and the file position.
    let (code, _, err) = hmd(&[
        "solve",
        "--robot",
        p,
        "--target",
        "examples/paper_target.json",
    ]);
    assert_eq!(code, 65);
    assert!(
        err.contains(&format!("{p}:6:")) && err.contains("joint 2 is parallel to joint 1"),
        "{err}"
    );
}

#[test]
fn check_names_the_line_and_column_of_the_parallel_joint() {
    // As solve and the other commands do: the direction of the second joint named.
    let dir = scratch("check_parallel_position");
    for (text, want) in [
        (
            "name = \"flat\"\n[[joint]]\ndirection = [0, 0, 1]\npoint = [0, 0, 0]\n\
             [[joint]]\ndirection = [0, 0, 2]\npoint = [1, 0, 0]\n\
             [[joint]]\ndirection = [1, 0, 0]\npoint = [0, 0, 0]\n",
            ":6:13: joint 2 is parallel to joint 1",
        ),
        (
            "name = \"flat23\"\n[[joint]]\ndirection = [1, 0, 0]\npoint = [0, 0, 0]\n\
             [[joint]]\ndirection = [0, 0, 1]\npoint = [1, 0, 0]\n\
             [[joint]]\npoint = [0, 1, 0]\ndirection = [0, 0, -1]\n",
            ":10:13: joint 3 is parallel to joint 2",
        ),
    ] {
        let p = dir.join("parallel.toml");
        std::fs::write(&p, text).unwrap();
        let p = p.to_str().unwrap();
        let (code, out, err) = hmd(&["check", "--robot", p]);
        assert_eq!(code, 65, "{err}");
        assert!(out.contains("FAIL (parallel axes)"), "{out}");
        assert!(
            err.contains(&format!("hmd: error: {p}{want}")),
            "{want}: {err}"
        );
    }
}

/// The help line of option `opt` in `hmd cmd -h`.
fn option_help(cmd: &str, opt: &str) -> String {
    let (code, out, err) = hmd(&[cmd, "-h"]);
    assert_eq!(code, 0, "{err}");
    // The help is on the option's line, or on the next (clap's long layout).
    let lines: Vec<&str> = out.lines().collect();
    let i = lines
        .iter()
        .position(|l| l.trim_start().starts_with(opt))
        .unwrap_or_else(|| panic!("{cmd} -h has no {opt}:\n{out}"));
    lines[i..(i + 2).min(lines.len())].join(" ")
}

#[test]
fn help_names_the_output_files_and_defaults() {
    // trajectory: the files written into DIR, and where the summary goes with `-`.
    let out = option_help("trajectory", "--out <DIR>");
    for f in [
        "DIR/trajectory.csv",
        "position.svg",
        "jerk.svg",
        "error.svg",
        "limits.svg",
        "summary to stderr",
    ] {
        assert!(out.contains(f), "{f}: {out}");
    }
    for cmd in ["emit-c", "emit-rust"] {
        let out = option_help(cmd, "--out");
        assert!(out.contains("default, and `-`: stdout"), "{cmd}: {out}");
    }
    let out = option_help("import-urdf", "--out");
    assert!(
        out.contains("stdout") && out.contains("report goes to stdout"),
        "{out}"
    );
}

#[test]
fn every_command_has_help_with_an_example() {
    for cmd in [
        "demo",
        "solve",
        "fk",
        "check",
        "emit-c",
        "emit-rust",
        "stats",
        "trajectory",
    ] {
        let (code, out, err) = hmd(&[cmd, "--help"]);
        assert_eq!(code, 0, "{cmd}: {err}");
        assert!(
            out.contains("Example:"),
            "{cmd} --help has no example:\n{out}"
        );
        assert!(
            out.contains(&format!("hmd {cmd}")),
            "{cmd}: the example runs the command"
        );
    }
    let (code, out, _) = hmd(&["--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("hmd demo"));
    // A wrong command line is an error, not a panic.
    let (code, _, err) = hmd(&["solve", "--robot"]);
    assert_ne!(code, 0);
    assert!(err.contains("error"), "{err}");
}
