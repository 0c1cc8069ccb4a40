// No closures.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(x: Hmd) -> Hmd {
    let g = |y: Hmd| y * y;
    g(x)
}

fn main() {}
