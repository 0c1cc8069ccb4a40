// #[kernel] needs an order.
use hmd_macros::kernel;

#[kernel]
fn f(a: Hmd) -> Hmd {
    a
}

fn main() {}
