//! Shared by the benchmarks (`benches/`) and their checks (`tests/`): chains, valid
//! targets, the num-dual version of Algorithm 1 and finite differences.
#![allow(dead_code)]

pub mod c_ffi;
pub mod fd;
pub mod fixtures;
pub mod num_dual_ik;
