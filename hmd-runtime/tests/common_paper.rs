// Shared by the paper-example test and example: loads examples/paper_example.json.
#![allow(dead_code)]

use hmd_runtime::{Chain3C, DualTensor, Hmd, HyperState, Line};
use serde_json::Value;

pub const PAPER_JSON: &str = include_str!("../../examples/paper_example.json");

pub fn hmd4(v: &Value) -> Hmd<f64, 4> {
    let take = |key: &str| -> [f64; 4] {
        let a = v[key].as_array().expect("array");
        core::array::from_fn(|k| a[k].as_f64().expect("number"))
    };
    Hmd::from_coefficients(take("re"), take("du"))
}

pub fn vec3(v: &Value) -> [f64; 3] {
    core::array::from_fn(|i| v[i].as_f64().expect("number"))
}

pub struct Paper {
    pub chain: Chain3C<f64>,
    pub target: HyperState<4>,
    /// Fig. 2 as printed: [branch][joint].
    pub fig2: [[Hmd<f64, 4>; 3]; 2],
}

pub fn paper() -> Paper {
    let v: Value = serde_json::from_str(PAPER_JSON).expect("paper_example.json parses");
    let lines: [Line<f64>; 3] = core::array::from_fn(|i| {
        let a = &v["axes"][i];
        Line::new(vec3(&a["direction"]), vec3(&a["moment"])).expect("unit line")
    });
    let t = &v["target_row_major"];
    let tensor = DualTensor(core::array::from_fn(|i| {
        core::array::from_fn(|j| hmd4(&t[i][j]))
    }));
    let s = &v["solutions_as_printed_in_fig2"];
    Paper {
        chain: Chain3C::new(lines).expect("valid chain"),
        target: HyperState::from_tensor(tensor).expect("orthogonal target"),
        fig2: core::array::from_fn(|b| core::array::from_fn(|j| hmd4(&s[b][j]))),
    }
}
