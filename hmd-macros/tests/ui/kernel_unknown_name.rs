// A name that is neither a parameter nor a let binding.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(a: Hmd) -> Hmd {
    a * gain
}

fn main() {}
