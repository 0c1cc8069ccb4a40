// Kernels are branch-free: no if.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn clamp(x: Hmd, y: Hmd) -> Hmd {
    if real(x) > 0.0 {
        x
    } else {
        y
    }
}

fn main() {}
