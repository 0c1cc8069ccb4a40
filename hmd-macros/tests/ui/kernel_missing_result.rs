// A kernel returns its result.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(a: Hmd) {
    let _b = a;
}

fn main() {}
