// powi takes an integer literal exponent.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(a: Hmd, n: f64) -> Hmd {
    powi(a, n)
}

fn main() {}
