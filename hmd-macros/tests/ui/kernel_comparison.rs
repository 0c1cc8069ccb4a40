// No comparisons.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(a: f64, b: f64) -> f64 {
    let m = a < b;
    m
}

fn main() {}
