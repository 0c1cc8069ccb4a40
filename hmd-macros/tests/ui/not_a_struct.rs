// #[chain3c] names a robot struct, not a function.
#[hmd_macros::chain3c(order = 3, axes = runtime)]
fn arm() {}

fn main() {}
