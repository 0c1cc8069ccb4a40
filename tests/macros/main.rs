//! `#[chain3c]` and `#[kernel]` expanded in a user's crate: one test binary for the macro
//! suites (one link instead of four). The allocation test keeps its own binary (it installs
//! a global allocator); the trybuild UI suite is hmd-macros/tests/compiletest.rs.

mod f32;
mod kernel_fn;
mod kernels;
mod lanes;
mod opw;
mod opw_tracked;
mod paper;
mod straight_line;
mod tracked;
