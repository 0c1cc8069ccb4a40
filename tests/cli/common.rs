//! Shared helpers of the `hmd` command-line tests: run the built binary, read the paper's
//! example data, build chains directly with hmd-runtime (independently of the robot loader).
#![allow(dead_code)]

use hmd_runtime::{Chain3C, DualTensor, Hmd, Line};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

/// The workspace root (examples/ lives there).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `hmd` with `args` in the workspace root: (exit code, stdout, stderr).
pub fn hmd(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hmd"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the hmd binary runs");
    let code = out.status.code().unwrap_or(-1);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        !stderr.contains("panicked"),
        "hmd {args:?} panicked:\n{stderr}"
    );
    (code, stdout, stderr)
}

/// `hmd emit-c` of the paper's arm at order 0, the output option to follow.
pub const EMIT_C_PAPER_0: [&str; 6] = [
    "emit-c",
    "--robot",
    "examples/paper_arm.toml",
    "--order",
    "0",
    "--out",
];

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The paper's example vector (a copy of shared/vectors/paper_example.json).
pub fn paper_example() -> Value {
    serde_json::from_str(hmd_test_kit::paper::PAPER_JSON).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// An HMD number from JSON `{"re": [..], "du": [..]}` with K coefficients (null = NaN).
pub fn hmd_of<const K: usize>(v: &Value) -> Hmd<f64, K> {
    let f = |x: &Value| -> [f64; K] {
        let a: Vec<f64> = x
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_f64().unwrap_or(f64::NAN))
            .collect();
        a.try_into().unwrap()
    };
    Hmd::from_coefficients(f(&v["re"]), f(&v["du"]))
}

/// The paper's chain from the example vector's axes.
pub fn paper_chain() -> Chain3C<f64> {
    let ex = paper_example();
    let lines: Vec<Line<f64>> = ex["axes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| {
            let d = floats(&a["direction"]);
            let m = floats(&a["moment"]);
            Line::new([d[0], d[1], d[2]], [m[0], m[1], m[2]]).unwrap()
        })
        .collect();
    Chain3C::new([lines[0], lines[1], lines[2]]).unwrap()
}

/// The paper's target tensor (Fig. 1) from the example vector.
pub fn paper_target() -> DualTensor<f64, 4> {
    let ex = paper_example();
    let mut t = DualTensor::zero();
    for i in 0..3 {
        for j in 0..3 {
            t.0[i][j] = hmd_of::<4>(&ex["target_row_major"][i][j]);
        }
    }
    t
}

/// The skew_arm of examples/skew_arm.toml, built here from its directions and points.
pub fn skew_chain() -> Chain3C<f64> {
    let l = |d: [f64; 3], p: [f64; 3]| Line::through_point(d, p).unwrap();
    Chain3C::new([
        l([0.2, -0.3, 0.93], [0.1, 0.05, 0.0]),
        l([0.8, 0.5, -0.3], [0.0, 0.4, 0.35]),
        l([-0.35, 0.7, 0.6], [0.25, 0.6, 0.5]),
    ])
    .unwrap()
}

/// Distance of two angles modulo 2 pi.
pub fn angle_distance(a: f64, b: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let d = (a - b).rem_euclid(tau);
    d.min(tau - d)
}

/// Largest difference of two joint sets, the eps^0 angle modulo 2 pi.
pub fn joints_distance<const K: usize>(a: &[Hmd<f64, K>; 3], b: &[Hmd<f64, K>; 3]) -> f64 {
    let mut w = 0.0f64;
    for (x, y) in a.iter().zip(b) {
        for k in 0..K {
            let re = if k == 0 {
                angle_distance(x.re.c[0], y.re.c[0])
            } else {
                (x.re.c[k] - y.re.c[k]).abs()
            };
            w = w.max(re).max((x.du.c[k] - y.du.c[k]).abs());
        }
    }
    if w.is_nan() {
        f64::INFINITY
    } else {
        w
    }
}
