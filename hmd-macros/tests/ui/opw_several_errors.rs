// Every mistake is reported at once: a bad order, a length that is not a number,
// a wrong sign and a duplicate key.
#[hmd_macros::opw(
    order = 1.5,
    a1 = 0.025, a2 = -0.035, b = zero, c1 = 0.400, c2 = 0.315, c3 = 0.365, c4 = 0.080,
    sign_corrections = [1, 1, 0, 1, 1, 1],
    c4 = 0.08,
)]
pub struct Kr6;

fn main() {}
