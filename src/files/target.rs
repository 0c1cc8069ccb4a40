//! Target JSON: the HMD tensor or the pose derivatives of the hyper-state to reach.

use super::error::{json_error, read_file, FileError};
use super::hmd_json::HmdJson;
use hmd_runtime::nalgebra::Matrix4;
use hmd_runtime::{DualTensor, HyperState, MAX_ORDER};
use serde::Deserialize;
use std::path::Path;

/// The largest coefficient magnitude a target may have (beyond it the orthogonality test
/// of `HyperState::from_tensor` cannot be evaluated in `f64`).
/// It is [`MAX_MAGNITUDE`](super::MAX_MAGNITUDE), the one limit of every input file.
pub const MAX_TARGET_COEFFICIENT: f64 = super::error::MAX_MAGNITUDE;

/// The two forms of a target file.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetData {
    /// `{"target": [[h, h, h], [h, h, h], [h, h, h]]}`: the HMD tensor, row major.
    Tensor(Box<[[HmdJson; 3]; 3]>),
    /// `{"pose_derivatives": [g, g', ...]}`: 4 x 4 homogeneous matrices.
    PoseDerivatives(Vec<Matrix4<f64>>),
}

/// A target file: the hyper-state to reach, of order `order`.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetFile {
    /// The file's name.
    pub file: String,
    /// The order n (K = n + 1 coefficients).
    pub order: usize,
    /// The data as read.
    pub data: TargetData,
}

#[derive(Deserialize)]
struct TargetRaw {
    order: Option<usize>,
    target: Option<Vec<Vec<HmdJson>>>,
    pose_derivatives: Option<Vec<Vec<Vec<f64>>>>,
}

impl TargetFile {
    /// Parses a target JSON (either form of DESIGN.md); the order is read from the lengths.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<TargetFile, FileError> {
        let file = source_name;
        let text = super::error::strip_bom(text);
        let raw: TargetRaw = serde_json::from_str(text).map_err(|e| json_error(file, e))?;
        let (order, data) = match (raw.target, raw.pose_derivatives) {
            (Some(_), Some(_)) => {
                return Err(FileError::quantity(
                    file,
                    "target/pose_derivatives",
                    "give either \"target\" or \"pose_derivatives\", not both",
                ))
            }
            (None, None) => {
                return Err(FileError::quantity(
                    file,
                    "target",
                    "missing: give {\"target\": [[h, h, h], [h, h, h], [h, h, h]]} \
                     or {\"pose_derivatives\": [g, g', ...]}",
                ))
            }
            (Some(t), None) => {
                if t.len() != 3 {
                    return Err(FileError::quantity(
                        file,
                        "target",
                        format!("needs 3 rows of 3 HMD numbers, found {} rows", t.len()),
                    ));
                }
                let mut order: Option<usize> = None;
                for (i, row) in t.iter().enumerate() {
                    if row.len() != 3 {
                        return Err(FileError::quantity(
                            file,
                            format!("target[{i}]"),
                            format!("needs 3 HMD numbers, found {}", row.len()),
                        ));
                    }
                    for (j, h) in row.iter().enumerate() {
                        let q = format!("target[{i}][{j}]");
                        let n = h.order().map_err(|m| FileError::quantity(file, &q, m))?;
                        match order {
                            None => order = Some(n),
                            Some(o) if o != n => {
                                return Err(FileError::quantity(
                                    file,
                                    q,
                                    format!(
                                        "has order {n} ({} coefficients) but target[0][0] has \
                                         order {o}: all entries need the same length",
                                        n + 1
                                    ),
                                ))
                            }
                            _ => {}
                        }
                    }
                }
                let mut rows = t.into_iter().map(|r| {
                    let mut r = r.into_iter();
                    [(); 3].map(|_| {
                        r.next().unwrap_or(HmdJson {
                            re: vec![],
                            du: vec![],
                        })
                    })
                });
                let tensor = [(); 3].map(|_| {
                    rows.next().unwrap_or_else(|| {
                        [(); 3].map(|_| HmdJson {
                            re: vec![],
                            du: vec![],
                        })
                    })
                });
                (order.unwrap_or(0), TargetData::Tensor(Box::new(tensor)))
            }
            (None, Some(g)) => {
                if g.is_empty() {
                    return Err(FileError::quantity(
                        file,
                        "pose_derivatives",
                        "is empty: give at least the pose g (order 0)",
                    ));
                }
                if g.len() > MAX_ORDER + 1 {
                    return Err(FileError::quantity(
                        file,
                        "pose_derivatives",
                        format!(
                            "{} matrices means order {}: at most order {MAX_ORDER} is supported",
                            g.len(),
                            g.len() - 1
                        ),
                    ));
                }
                let mut mats = Vec::with_capacity(g.len());
                for (k, m) in g.iter().enumerate() {
                    let q = format!("pose_derivatives[{k}]");
                    if m.len() != 4 || m.iter().any(|r| r.len() != 4) {
                        return Err(FileError::quantity(
                            file,
                            q,
                            "needs a 4 x 4 matrix given as 4 rows of 4 numbers",
                        ));
                    }
                    if let Some(e) = m
                        .iter()
                        .flatten()
                        .find_map(|x| super::error::magnitude_problem(*x))
                    {
                        return Err(FileError::quantity(file, q, format!("a value {e}")));
                    }
                    mats.push(Matrix4::from_fn(|i, j| m[i][j]));
                }
                (g.len() - 1, TargetData::PoseDerivatives(mats))
            }
        };
        if let Some(declared) = raw.order {
            if declared != order {
                return Err(FileError::quantity(
                    file,
                    "order",
                    format!("is {declared}, but the coefficients give order {order}"),
                ));
            }
        }
        Ok(TargetFile {
            file: file.to_string(),
            order,
            data,
        })
    }

    /// Reads a target JSON file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<TargetFile, FileError> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_json_str(&text, &path.display().to_string())
    }

    /// The validated hyper-state (orthogonal, proper); `K` must be `order + 1`.
    pub fn hyper_state<const K: usize>(&self) -> Result<HyperState<K>, FileError> {
        if K != self.order + 1 {
            return Err(FileError::quantity(
                &self.file,
                "order",
                format!("is {}, expected {}", self.order, K - 1),
            ));
        }
        let q = match self.data {
            TargetData::Tensor(_) => "target",
            TargetData::PoseDerivatives(_) => "pose_derivatives",
        };
        // HyperState's orthogonality tolerance scales with the largest coefficient squared,
        // which overflows beyond ~1e154: refuse such targets here instead.
        let largest = match &self.data {
            TargetData::Tensor(t) => t
                .iter()
                .flatten()
                .flat_map(|h| h.re.iter().chain(&h.du))
                .fold(0.0f64, |m, x| m.max(x.abs())),
            TargetData::PoseDerivatives(g) => g
                .iter()
                .flat_map(|m| m.iter())
                .fold(0.0f64, |m, x| m.max(x.abs())),
        };
        if largest > MAX_TARGET_COEFFICIENT {
            return Err(FileError::quantity(
                &self.file,
                q,
                format!(
                    "a coefficient of magnitude {largest:e} exceeds {MAX_TARGET_COEFFICIENT:e}: \
                     not a pose of a rigid body"
                ),
            ));
        }
        let result = match &self.data {
            TargetData::Tensor(t) => {
                let mut tensor = DualTensor::<f64, K>::zero();
                for (i, (out, row)) in tensor.0.iter_mut().zip(t.iter()).enumerate() {
                    for (j, (o, h)) in out.iter_mut().zip(row).enumerate() {
                        *o = h.to_hmd::<K>().ok_or_else(|| {
                            FileError::quantity(
                                &self.file,
                                format!("target[{i}][{j}]"),
                                format!(
                                    "has order {}, expected {}",
                                    h.re.len().saturating_sub(1),
                                    K - 1
                                ),
                            )
                        })?;
                    }
                }
                HyperState::from_tensor(tensor)
            }
            TargetData::PoseDerivatives(g) => HyperState::from_pose_derivatives(g),
        };
        result.map_err(|e| FileError::quantity(&self.file, q, e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TARGET: &str = r#"{"target": [
  [{"re": [1, 0], "du": [0, 0]}, {"re": [0, 0], "du": [0, 0]}, {"re": [0, 0], "du": [0, 0]}],
  [{"re": [0, 0], "du": [0, 0]}, {"re": [1, 0], "du": [0, 0]}, {"re": [0, 0], "du": [0, 0]}],
  [{"re": [0, 0], "du": [0, 0]}, {"re": [0, 0], "du": [0, 0]}, {"re": [1, 0], "du": [0, 0]}]
]}"#;

    fn terr(text: &str) -> String {
        TargetFile::from_json_str(text, "t.json")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn reads_a_tensor_target() {
        let t = TargetFile::from_json_str(TARGET, "t.json").unwrap();
        assert_eq!(t.order, 1);
        let h = t.hyper_state::<2>().unwrap();
        assert_eq!(h.tensor(), &DualTensor::identity());
        assert!(t
            .hyper_state::<3>()
            .unwrap_err()
            .to_string()
            .contains("order"));
    }

    #[test]
    fn target_errors() {
        let e = terr(&TARGET.replacen("[1, 0], \"du\": [0, 0]", "[1, 0], \"du\": [0]", 1));
        assert!(
            e.contains("t.json: target[0][0]: re has 2 coefficients but du has 1"),
            "{e}"
        );
        let e = terr(&TARGET.replacen(
            "{\"re\": [0, 0], \"du\": [0, 0]}",
            "{\"re\": [0], \"du\": [0]}",
            1,
        ));
        assert!(e.contains("target[0][1]: has order 0"), "{e}");
        let e = terr(&TARGET.replacen("[1, 0], \"du\"", "[1, 0,], \"du\"", 1));
        assert!(
            e.starts_with("t.json:2:") && e.contains("JSON syntax error"),
            "{e}"
        );
        let e = terr("{\"target\": [[]]}");
        assert!(e.contains("target: needs 3 rows"), "{e}");
        let e = terr(&TARGET.replacen("{\"target\"", "{\"order\": 2, \"target\"", 1));
        assert!(
            e.contains("t.json: order: is 2, but the coefficients give order 1"),
            "{e}"
        );
        let e = terr("{}");
        assert!(e.contains("t.json: target: missing"), "{e}");
        let e = terr("{\"target\": [], \"pose_derivatives\": []}");
        assert!(e.contains("not both"), "{e}");
        let t = TargetFile::from_json_str(
            &TARGET.replacen("[1, 0], \"du\": [0, 0]", "[2, 0], \"du\": [0, 0]", 1),
            "t.json",
        )
        .unwrap();
        let e2 = t.hyper_state::<2>().unwrap_err().to_string();
        assert!(
            e2.contains("t.json: target: target is not orthogonal"),
            "{e2}"
        );
        // The one magnitude limit of every input file, already when reading.
        let e2 = terr(&TARGET.replacen("[1, 0], \"du\"", "[1e300, 0], \"du\"", 1));
        assert!(
            e2.contains("t.json: target[0][0]: re[0] is 1e300, beyond the limit 1e100"),
            "{e2}"
        );
        let e = terr(&TARGET.replacen("\"re\": [1, 0]", "\"re\": [1, 0], \"rx\": 1", 1));
        assert!(e.contains("rx"), "{e}");
        let long = format!(
            "{{\"target\": [[{{\"re\": {:?}, \"du\": {:?}}}]]}}",
            [0.0; 12], [0.0; 12]
        );
        assert!(terr(&long).contains("target: needs 3 rows"));
    }

    #[test]
    fn pose_derivatives() {
        let g0 = "[[1,0,0,1],[0,1,0,2],[0,0,1,3],[0,0,0,1]]";
        let g1 = "[[0,-1,0,0],[1,0,0,0],[0,0,0,0.5],[0,0,0,0]]";
        let t =
            TargetFile::from_json_str(&format!("{{\"pose_derivatives\": [{g0}, {g1}]}}"), "p.json")
                .unwrap();
        assert_eq!(t.order, 1);
        let h = t.hyper_state::<2>().unwrap();
        let g = h.pose_derivatives();
        assert!((g[1][(1, 0)] - 1.0).abs() < 1e-12 && (g[1][(2, 3)] - 0.5).abs() < 1e-12);
        let bad = format!("{{\"pose_derivatives\": [{g0}, [[0,0,0]]]}}");
        assert!(TargetFile::from_json_str(&bad, "p.json")
            .unwrap_err()
            .to_string()
            .contains("p.json: pose_derivatives[1]: needs a 4 x 4 matrix"));
        let nh = "[[1,0,0,1],[0,1,0,2],[0,0,1,3],[0,0,1,1]]";
        let t = TargetFile::from_json_str(&format!("{{\"pose_derivatives\": [{nh}]}}"), "p.json")
            .unwrap();
        let e = t.hyper_state::<1>().unwrap_err().to_string();
        assert!(
            e.contains("p.json: pose_derivatives: pose derivative 0"),
            "{e}"
        );
        assert!(TargetFile::from_json_str("{\"pose_derivatives\": []}", "p.json").is_err());
    }
}
