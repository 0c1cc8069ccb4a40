// A sign correction is +1 or -1.
#[hmd_macros::opw(
    order = 2,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    sign_corrections = [-1, 1, 1, -1, 2, -1],
)]
pub struct Kr6;

fn main() {}
