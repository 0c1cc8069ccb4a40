// axes is runtime or constant.
#[hmd_macros::chain3c(
    order = 2,
    axes = dynamic,
)]
pub struct Arm;

fn main() {}
