// Bindings are immutable: no `let mut`.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(x: Hmd) -> Hmd {
    let mut y = x * x;
    y
}

fn main() {}
