// Orders above 10 are not supported.
#[hmd_macros::chain3c(
    order = 11,
    joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
    joint(direction = [0.0, 1.0, 0.0], point = [0.0, 0.0, 0.5]),
    joint(direction = [0.0, 0.0, 1.0], moment = [0.0, 0.0, 0.0]),
)]
pub struct Arm;

fn main() {}
