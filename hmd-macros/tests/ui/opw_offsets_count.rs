// Six offsets, one per joint: five given.
#[hmd_macros::opw(
    order = 2,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    offsets = [0.0, -1.5707963267948966, 0.0, 0.0, 0.0],
)]
pub struct Kr6;

fn main() {}
