// A vector plus a scalar.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(v: DualVector, s: Hmd) -> DualVector {
    v + s
}

fn main() {}
