// Shared by the paper-example test and example: the paper's example (hmd-test-kit) as
// hmd-runtime types.
#![allow(dead_code)]

use hmd_runtime::{Chain3C, DualTensor, Hmd, HyperState, Line};
use hmd_test_kit::paper::{self, Coefficients};

pub fn hmd4(c: &Coefficients) -> Hmd<f64, 4> {
    Hmd::from_coefficients(c.re, c.du)
}

pub struct Paper {
    pub chain: Chain3C<f64>,
    pub target: HyperState<4>,
    /// Fig. 2 as printed: [branch][joint].
    pub fig2: [[Hmd<f64, 4>; 3]; 2],
}

pub fn paper() -> Paper {
    let p = paper::example();
    let lines: [Line<f64>; 3] =
        core::array::from_fn(|i| Line::new(p.directions[i], p.moments[i]).expect("unit line"));
    let tensor = DualTensor(p.target.map(|row| row.map(|c| hmd4(&c))));
    Paper {
        chain: Chain3C::new(lines).expect("valid chain"),
        target: HyperState::from_tensor(tensor).expect("orthogonal target"),
        fig2: p.fig2.map(|b| b.map(|c| hmd4(&c))),
    }
}
