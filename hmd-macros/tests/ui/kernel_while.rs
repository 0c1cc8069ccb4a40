// No while loops.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(x: Hmd) -> Hmd {
    while real(x) < 1.0 {}
    x
}

fn main() {}
