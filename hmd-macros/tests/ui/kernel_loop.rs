// Kernels are unrolled straight-line code: no loops.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn sum(v: DualVector) -> Hmd {
    for _i in 0..3 {}
    v[0] + v[1] + v[2]
}

fn main() {}
