//! The `hmd` command's library half: the file formats of DESIGN.md (robot TOML, HMD numbers,
//! targets and joints in JSON, the trajectory path TOML), each in its own module under
//! [`files`], with one error type that names the file, line and column.
//!
//! The math lives in `hmd-runtime`, the compiler in `hmd-codegen`; this package holds the
//! command line (`src/main.rs`), these formats, and the workspace's integration tests and
//! benchmarks.
//!
//! ```
//! let robot = hmd::files::Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/paper_arm.toml"))?;
//! assert_eq!(robot.name, "paper_arm");
//! let chain = robot.chain()?;
//! # let _ = chain;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod files;
