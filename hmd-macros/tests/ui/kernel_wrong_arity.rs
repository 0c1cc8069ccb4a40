// atan2 takes two arguments.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(y: Hmd, x: Hmd) -> Hmd {
    atan2(y)
}

fn main() {}
