// The result expression must not end with a semicolon.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(a: Hmd) -> Hmd {
    a * a;
}

fn main() {}
