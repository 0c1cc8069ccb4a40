// OPW kernels are double precision only.
#[hmd_macros::opw(order = 2, params = runtime, scalar = f32)]
pub struct Calibrated;

fn main() {}
