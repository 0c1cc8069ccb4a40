// Macros are not expanded inside a kernel.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f(x: Hmd) -> Hmd {
    println!("{}", 1);
    x
}

fn main() {}
