// Lengths of 1e60: the inverse's squares of squares would overflow.
#[hmd_macros::opw(
    order = 1,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 3.15e59, c3 = 0.365, c4 = 0.080,
)]
pub struct Kr6;

fn main() {}
