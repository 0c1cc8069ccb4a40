// dot of a vector and a scalar.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(v: DualVector, s: Hmd) -> Hmd {
    dot(v, s)
}

fn main() {}
