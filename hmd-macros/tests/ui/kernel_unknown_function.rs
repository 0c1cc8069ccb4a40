// A function that is not in the kernel language.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(x: Hmd) -> Hmd {
    let y = sinh(x);
    y * x
}

fn main() {}
