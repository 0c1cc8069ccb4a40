//! The paper's numerical example (Fig. 1 input with ERRATA 1's corrected moment, Fig. 2
//! output as printed), read from `examples/paper_example.json` into plain numbers, so each
//! suite builds its own types from a source independent of the code under test.

use serde_json::Value;

/// `examples/paper_example.json`, a copy of `shared/vectors/paper_example.json`.
pub const PAPER_JSON: &str = include_str!("../../examples/paper_example.json");

/// Taylor coefficients of one HMD number of order 3: `re[k]`, `du[k]` multiply `eps^k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// Real part (a joint's angle).
    pub re: [f64; 4],
    /// Dual part (a joint's translation).
    pub du: [f64; 4],
}

impl Coefficients {
    /// The flat layout `[re[0..4], du[0..4]]` of DESIGN.md.
    pub fn flat(&self) -> [f64; 8] {
        let mut f = [0.0; 8];
        f[..4].copy_from_slice(&self.re);
        f[4..].copy_from_slice(&self.du);
        f
    }
}

/// The example: the chain's lines, the target and Fig. 2's two solutions.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperExample {
    /// The order n (3).
    pub order: usize,
    /// Joint directions u1, u2, u3 (base frame, zero configuration).
    pub directions: [[f64; 3]; 3],
    /// Joint moments (corrected u2, ERRATA 1).
    pub moments: [[f64; 3]; 3],
    /// The target dual tensor, row major.
    pub target: [[Coefficients; 3]; 3],
    /// Fig. 2 as printed: `fig2[branch][joint]`, branch 0 the primary solution.
    pub fig2: [[Coefficients; 3]; 2],
}

impl PaperExample {
    /// The 18 line coordinates: 3 lines x `[direction[3], moment[3]]`, base to tip.
    pub fn axes_flat(&self) -> [f64; 18] {
        let mut a = [0.0; 18];
        for i in 0..3 {
            a[6 * i..6 * i + 3].copy_from_slice(&self.directions[i]);
            a[6 * i + 3..6 * i + 6].copy_from_slice(&self.moments[i]);
        }
        a
    }

    /// The target in the flat layout (9 x 2K doubles, row major).
    pub fn target_flat(&self) -> Vec<f64> {
        self.target
            .iter()
            .flatten()
            .flat_map(|c| c.flat())
            .collect()
    }
}

fn coefficients(v: &Value) -> Coefficients {
    let take = |key: &str| -> [f64; 4] {
        let a = v[key].as_array().expect("an array of coefficients");
        core::array::from_fn(|k| a[k].as_f64().expect("a number"))
    };
    Coefficients {
        re: take("re"),
        du: take("du"),
    }
}

fn vec3(v: &Value) -> [f64; 3] {
    core::array::from_fn(|i| v[i].as_f64().expect("a number"))
}

/// The example, parsed from [`PAPER_JSON`].
pub fn example() -> PaperExample {
    let v: Value = serde_json::from_str(PAPER_JSON).expect("paper_example.json parses");
    let t = &v["target_row_major"];
    let s = &v["solutions_as_printed_in_fig2"];
    PaperExample {
        order: v["order"].as_u64().expect("order") as usize,
        directions: core::array::from_fn(|i| vec3(&v["axes"][i]["direction"])),
        moments: core::array::from_fn(|i| vec3(&v["axes"][i]["moment"])),
        target: core::array::from_fn(|i| core::array::from_fn(|j| coefficients(&t[i][j]))),
        fig2: core::array::from_fn(|b| core::array::from_fn(|j| coefficients(&s[b][j]))),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_copy_in_examples_is_the_shared_vector() {
        // The shared vectors sit beside the repository on the developers' machines and CI.
        let shared = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shared/vectors/paper_example.json"
        );
        if let Ok(text) = std::fs::read_to_string(shared) {
            let a: serde_json::Value = serde_json::from_str(&text).unwrap();
            let b: serde_json::Value = serde_json::from_str(super::PAPER_JSON).unwrap();
            assert_eq!(
                a, b,
                "examples/paper_example.json differs from shared/vectors"
            );
        }
        let p = super::example();
        assert_eq!(p.order, 3);
        assert_eq!(
            p.moments[1][2], -p.moments[1][0],
            "ERRATA 1: u2's moment z = -x"
        );
    }
}
