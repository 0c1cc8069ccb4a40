// Kernels are f64 code for one order: no generic parameters.
use hmd_macros::kernel;

#[kernel(order = 2)]
fn f<T>(a: Hmd) -> Hmd {
    a
}

fn main() {}
