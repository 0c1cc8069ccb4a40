// `d4` is not an OPW parameter (this is not a DH table).
#[hmd_macros::opw(
    order = 2,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    d4 = 0.1,
)]
pub struct Kr6;

fn main() {}
