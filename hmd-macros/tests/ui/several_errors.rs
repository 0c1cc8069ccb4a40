// Several mistakes in one attribute and one kernel: all are reported at once.
#[hmd_macros::chain3c(
    order = 12,
    speed = 2,
    joint(direction = [0.0, 0.0, 0.0], moment = [0.0, 0.0, 1.0]),
    joint(direction = [0.0, 1.0], point = [0.0, 0.0, 0.5]),
    joint(direction = [1.0, 0.0, 0.0], moment = [1.0, 0.0, 0.0], point = [0.0, 0.0, 0.0]),
)]
pub struct Arm;

#[hmd_macros::kernel(order = 3)]
fn messy(v: DualVector, s: Hmd, n: u8) -> Hmd {
    let a = v + s;
    let b = sinh(s);
    if real(s) > 0.0 {
        s
    } else {
        atan2(s)
    }
}

fn main() {}
