//! The `hmd` command, run as a user runs it: one test binary for every command (one link
//! instead of five).

mod common;

mod check;
mod demo;
mod emit;
mod fuzz;
mod hostile;
mod opw;
mod sanitize;
mod solve;
mod trajectory;
