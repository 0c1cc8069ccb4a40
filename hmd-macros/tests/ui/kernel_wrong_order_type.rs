// Spelled-out types must agree with the order (order 2: K = 3).
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(a: Hmd<f64, 4>) -> Hmd {
    a
}

fn main() {}
