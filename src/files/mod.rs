//! The file formats of DESIGN.md ("Robot and target files"): robot TOML (3C chains and OPW
//! arms, [`RobotFile`]), HMD numbers,
//! targets and joints in JSON; and the trajectory path TOML ([`path`]).
//!
//! Every loader returns a [`FileError`] whose `Display` names the file and, for TOML
//! (all errors) and JSON syntax errors, the line and column; for a wrong quantity it
//! names the joint (1-based) or the quantity (`target[1][2].du`, `pose_derivatives[0]`).

mod error;
mod hmd_json;
mod joints;
mod opw;
pub mod path;
mod robot;
mod target;
mod urdf;

pub use error::{
    escape_control, read_file, short_number, FileError, FileErrorKind, MAX_FILE_BYTES,
    MAX_MAGNITUDE,
};
pub use hmd_json::HmdJson;
pub use joints::JointsFile;
pub use opw::{JointLimits, OpwRobot, RobotFile};
pub use robot::Robot;
pub use target::{TargetData, TargetFile, MAX_TARGET_COEFFICIENT};
pub use urdf::{import_urdf, FitResidual, UrdfImport, URDF_EXACT_TOL, URDF_FK_SAMPLES};
