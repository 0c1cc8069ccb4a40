// tracked is true or false.
#[hmd_macros::chain3c(
    order = 1,
    tracked = yes,
    joint(direction = [0.0, 0.0, 1.0], moment = [0.0, 0.0, 0.0]),
    joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 0.0]),
    joint(direction = [0.0, 1.0, 0.0], moment = [0.0, 0.0, 0.0]),
)]
pub struct Arm;

fn main() {}
