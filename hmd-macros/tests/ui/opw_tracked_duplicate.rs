// `tracked` given twice on an OPW arm.
#[hmd_macros::opw(
    order = 1,
    a1 = 0.025, a2 = -0.035, b = 0.0, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    tracked = true,
    tracked = false,
)]
pub struct Kr6;

fn main() {}
