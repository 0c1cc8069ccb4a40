// A key the attribute does not know.
#[hmd_macros::chain3c(
    order = 3,
    speed = 2,
    joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
    joint(direction = [0.0, 1.0, 0.0], point = [0.0, 0.0, 0.5]),
    joint(direction = [0.0, 0.0, 1.0], moment = [0.0, 0.0, 0.0]),
)]
pub struct Arm;

fn main() {}
