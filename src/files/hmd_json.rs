//! An HMD number in JSON: `{"re": [..], "du": [..]}`.

use hmd_runtime::{Hmd, MAX_ORDER};
use serde::{Deserialize, Serialize};

/// An HMD number in JSON: `{"re": [c0, c1, ...], "du": [c0, c1, ...]}`, Taylor
/// coefficients; the order is the length minus one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HmdJson {
    /// Coefficients of the real part (for a joint: the angle alpha).
    pub re: Vec<f64>,
    /// Coefficients of the dual part (for a joint: the translation d).
    pub du: Vec<f64>,
}

impl HmdJson {
    /// From an HMD number.
    pub fn from_hmd<const K: usize>(h: &Hmd<f64, K>) -> Self {
        HmdJson {
            re: h.re.c.to_vec(),
            du: h.du.c.to_vec(),
        }
    }

    /// The HMD number, if it has exactly K coefficients in each part.
    pub fn to_hmd<const K: usize>(&self) -> Option<Hmd<f64, K>> {
        let re: [f64; K] = self.re.as_slice().try_into().ok()?;
        let du: [f64; K] = self.du.as_slice().try_into().ok()?;
        Some(Hmd::from_coefficients(re, du))
    }

    /// The order, after checking equal, non-empty lengths and finite coefficients.
    pub fn order(&self) -> Result<usize, String> {
        if self.re.is_empty() {
            return Err("re is empty: an HMD number needs at least one coefficient".into());
        }
        if self.re.len() != self.du.len() {
            return Err(format!(
                "re has {} coefficients but du has {} (both lengths are the order plus one)",
                self.re.len(),
                self.du.len()
            ));
        }
        for (part, v) in [("re", &self.re), ("du", &self.du)] {
            for (k, x) in v.iter().enumerate() {
                if let Some(m) = super::error::magnitude_problem(*x) {
                    return Err(format!("{part}[{k}] {m}"));
                }
            }
        }
        let order = self.re.len() - 1;
        if order > MAX_ORDER {
            return Err(format!(
                "order {order} ({} coefficients) is not supported: at most order {MAX_ORDER}",
                order + 1
            ));
        }
        Ok(order)
    }
}
