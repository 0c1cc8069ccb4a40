// Parameters are HMD types or f64.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(a: Hmd, n: usize) -> Hmd {
    a
}

fn main() {}
