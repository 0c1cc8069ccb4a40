// Orders above 10 are not supported.
#[hmd_macros::opw(
    order = 11,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
)]
pub struct Kr6;

fn main() {}
