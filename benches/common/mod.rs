//! Shared by the benchmarks (`benches/`) and their checks (`tests/`): chains, valid
//! targets, the num-dual version of Algorithm 1 and finite differences.
#![allow(dead_code)]

pub mod c_ffi;
pub mod fd;
pub mod fixtures;
pub mod num_dual_ik;

/// Lower quartile, median and upper quartile (nearest rank; NaN for no values).
pub fn quartiles(mut v: Vec<f64>) -> [f64; 3] {
    if v.is_empty() {
        return [f64::NAN; 3];
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    [at(0.25), at(0.5), at(0.75)]
}
