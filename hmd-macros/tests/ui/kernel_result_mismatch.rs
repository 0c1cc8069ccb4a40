// The body returns a vector, the signature a scalar.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(a: DualVector, b: DualVector) -> Hmd {
    cross(a, b)
}

fn main() {}
