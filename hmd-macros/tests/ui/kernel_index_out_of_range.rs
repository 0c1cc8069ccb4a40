// A dual vector has components 0, 1, 2.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn z(v: DualVector) -> Hmd {
    v[3]
}

fn main() {}
