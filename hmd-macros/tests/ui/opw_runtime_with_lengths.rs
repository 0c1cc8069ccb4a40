// With `params = runtime` the lengths are an argument of the kernels.
#[hmd_macros::opw(order = 2, params = runtime, c2 = 0.315)]
pub struct Calibrated;

fn main() {}
