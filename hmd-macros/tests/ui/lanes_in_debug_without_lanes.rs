// `lanes_in_debug = true` asks for the SIMD lanes in debug builds, but `lanes = false`
// turns them off.
#[hmd_macros::chain3c(
    order = 1,
    lanes = false,
    lanes_in_debug = true,
    joint(direction = [0.0, 0.0, 1.0], moment = [0.0, 0.0, 0.0]),
    joint(direction = [1.0, 0.0, 0.0], moment = [0.0, 0.0, 0.0]),
    joint(direction = [0.0, 1.0, 0.0], moment = [0.0, 0.0, 0.0]),
)]
pub struct Arm;

fn main() {}
