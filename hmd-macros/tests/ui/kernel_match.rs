// No match.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(x: Hmd, n: f64) -> Hmd {
    match n {
        _ => x,
    }
}

fn main() {}
