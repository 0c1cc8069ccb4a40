//! Joints JSON: `{"joints": [h, h, h]}` (a 3C chain) or six of them (a 6R OPW arm),
//! joint hyper-states base to tip.

use super::error::{json_error, read_file, FileError};
use super::hmd_json::HmdJson;
use hmd_runtime::Hmd;
use serde::Deserialize;
use std::path::Path;

/// A joints file `{"joints": [h, h, h]}` (3C chain) or `{"joints": [h x 6]}` (OPW arm):
/// joint hyper-states base to tip.
#[derive(Clone, Debug, PartialEq)]
pub struct JointsFile {
    /// The file's name.
    pub file: String,
    /// The order n.
    pub order: usize,
    /// The joints as read (`re` angle, `du` translation), 3 or 6 of them.
    pub joints: Vec<HmdJson>,
}

#[derive(Deserialize)]
struct JointsRaw {
    joints: Option<Vec<HmdJson>>,
}

impl JointsFile {
    /// Parses a joints JSON; the order is read from the lengths.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<JointsFile, FileError> {
        let file = source_name;
        let text = super::error::strip_bom(text);
        let raw: JointsRaw = serde_json::from_str(text).map_err(|e| json_error(file, e))?;
        let joints = raw.joints.ok_or_else(|| {
            FileError::quantity(file, "joints", "missing: give {\"joints\": [h, h, h]}")
        })?;
        if joints.len() != 3 && joints.len() != 6 {
            return Err(FileError::quantity(
                file,
                "joints",
                format!(
                    "needs 3 HMD numbers (a 3C chain) or 6 (an OPW arm), base to tip, found {}",
                    joints.len()
                ),
            ));
        }
        let mut order = 0;
        for (i, h) in joints.iter().enumerate() {
            let n = h
                .order()
                .map_err(|m| FileError::joint(file, i + 1, "re/du", m))?;
            if i == 0 {
                order = n;
            } else if n != order {
                return Err(FileError::joint(
                    file,
                    i + 1,
                    "re/du",
                    format!("has order {n} but joint 1 has order {order}: all joints need the same length"),
                ));
            }
        }
        Ok(JointsFile {
            file: file.to_string(),
            order,
            joints,
        })
    }

    /// Reads a joints JSON file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<JointsFile, FileError> {
        let path = path.as_ref();
        let text = read_file(path)?;
        Self::from_json_str(&text, &path.display().to_string())
    }

    /// The three joints of a 3C chain as HMD numbers; `K` must be `order + 1`.
    pub fn hmd<const K: usize>(&self) -> Result<[Hmd<f64, K>; 3], FileError> {
        self.joints_n::<K, 3>("a 3C chain")
    }

    /// The six joints of an OPW arm (revolute: every `du` coefficient must be zero);
    /// `K` must be `order + 1`.
    pub fn revolute6<const K: usize>(&self) -> Result<[Hmd<f64, K>; 6], FileError> {
        let out = self.joints_n::<K, 6>("an OPW arm")?;
        for (i, j) in out.iter().enumerate() {
            if let Some(k) = j.du.c.iter().position(|x| *x != 0.0) {
                return Err(FileError::joint(
                    &self.file,
                    i + 1,
                    "du",
                    format!(
                        "du[{k}] = {} but an OPW arm's joints are revolute: du must be zero",
                        j.du.c[k]
                    ),
                ));
            }
        }
        Ok(out)
    }

    fn joints_n<const K: usize, const N: usize>(
        &self,
        what: &str,
    ) -> Result<[Hmd<f64, K>; N], FileError> {
        if self.joints.len() != N {
            return Err(FileError::quantity(
                &self.file,
                "joints",
                format!(
                    "{what} needs {N} joints, the file has {}",
                    self.joints.len()
                ),
            ));
        }
        let mut out = [Hmd::zero(); N];
        for (i, j) in self.joints.iter().enumerate() {
            out[i] = j.to_hmd::<K>().ok_or_else(|| {
                FileError::joint(
                    &self.file,
                    i + 1,
                    "re/du",
                    format!(
                        "has order {}, expected {}",
                        j.re.len().saturating_sub(1),
                        K - 1
                    ),
                )
            })?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joints_files() {
        let j = JointsFile::from_json_str(
            r#"{"joints": [{"re": [1, 2], "du": [3, 4]}, {"re": [0, 0], "du": [0, 0]}, {"re": [0, 1], "du": [0, 0]}]}"#,
            "j.json",
        )
        .unwrap();
        assert_eq!(j.order, 1);
        let h = j.hmd::<2>().unwrap();
        assert_eq!(h[0].du.c, [3.0, 4.0]);
        assert!(j.hmd::<3>().is_err());
        let e = JointsFile::from_json_str(
            r#"{"joints": [{"re": [1, 2], "du": [3, 4]}, {"re": [0], "du": [0]}, {"re": [0, 1], "du": [0, 0]}]}"#,
            "j.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("j.json: joint 2: re/du: has order 0"), "{e}");
        let e = JointsFile::from_json_str(r#"{"joints": [{"re": [1], "du": [3]}]}"#, "j.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("joints: needs 3 HMD numbers (a 3C chain) or 6"),
            "{e}"
        );
        assert!(j
            .revolute6::<2>()
            .unwrap_err()
            .to_string()
            .contains("an OPW arm needs 6 joints, the file has 3"));
        let six = r#"{"joints": [{"re": [1], "du": [0]}, {"re": [2], "du": [0]}, {"re": [3], "du": [0]}, {"re": [4], "du": [0]}, {"re": [5], "du": [0]}, {"re": [6], "du": [0]}]}"#;
        let j6 = JointsFile::from_json_str(six, "j.json").unwrap();
        assert_eq!(j6.revolute6::<1>().unwrap()[5].re.c[0], 6.0);
        assert!(j6
            .hmd::<1>()
            .unwrap_err()
            .to_string()
            .contains("a 3C chain needs 3 joints"));
        let e = JointsFile::from_json_str(
            &six.replacen(r#""du": [0]}]}"#, r#""du": [0.5]}]}"#, 1),
            "j.json",
        )
        .unwrap()
        .revolute6::<1>()
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("joint 6: du: du[0] = 0.5 but an OPW arm's joints are revolute"),
            "{e}"
        );
        let e = JointsFile::from_json_str(r#"{"joints": [{"re": [], "du": []}, 1, 2]}"#, "j.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("j.json:1:") && e.contains("JSON syntax error"),
            "{e}"
        );
        let e = JointsFile::from_json_str(
            r#"{"joints": [{"re": [], "du": []}, {"re": [], "du": []}, {"re": [], "du": []}]}"#,
            "j.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("joint 1: re/du: re is empty"), "{e}");
    }
}
