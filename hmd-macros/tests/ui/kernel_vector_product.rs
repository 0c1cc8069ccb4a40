// The product of two vectors is ambiguous.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(a: DualVector, b: DualVector) -> Hmd {
    a * b
}

fn main() {}
