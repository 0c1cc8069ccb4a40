// #[kernel] goes on a function.
#[hmd_macros::kernel(order = 2)]
struct Speed;

fn main() {}
