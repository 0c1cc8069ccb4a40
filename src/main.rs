//! `hmd`: closed-form inverse kinematics of 3C chains on the hyper-state, from the
//! command line: the paper's demo, solve, forward kinematics, robot checks, code
//! generation (C, Rust), operation counts and trajectories with plots.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

mod demo;
mod emit;
mod kin;
mod output;
mod plot;
mod trajectory;

/// Closed-form inverse kinematics of 3C serial chains on the hyper-state (pose,
/// velocity, acceleration, jerk, ...), with hyper-multidual numbers.
#[derive(Parser)]
#[command(
    name = "hmd",
    version,
    after_help = "Start with the paper's example:\n  hmd demo\n\n\
File formats (robot TOML, target/joints JSON, path TOML): see examples/ and `hmd <command> --help`."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The paper's numerical example end to end (no arguments, no files).
    #[command(after_help = "Example:\n  hmd demo\n\n\
Prints the input (Fig. 1, with u2's moment corrected: ERRATA 1), both branches in Fig. 2's \
form, Table 1 (time derivatives, with the three entries the paper lost), each branch's status \
and forward-kinematics residual, and the agreement with the printed Fig. 2.")]
    Demo,

    /// Closed-form hyper-state IK of a robot for a target: both branches.
    #[command(
        after_help = "Example:\n  hmd solve --robot examples/paper_arm.toml --target examples/paper_target.json\n  \
hmd solve --robot examples/paper_arm.toml --target examples/paper_target.json --json\n\n\
The target is {\"target\": [[h, h, h], [h, h, h], [h, h, h]]} (the HMD tensor, row major, each \
h = {\"re\": [..], \"du\": [..]} of Taylor coefficients) or {\"pose_derivatives\": [g, g', ...]} \
(4 x 4 homogeneous matrices as rows). The order is read from the lengths (0 to 10).\n\
--json prints {\"order\": n, \"branches\": [{\"status\": bits, \"valid\": bool, \"fk_residual\": x, \
\"joints\": [{\"re\": [..], \"du\": [..]} x3]} x2]}, branch 0 (the paper's primary solution) first; \
a non-finite number is printed as null.\n\
Exit status: 0 if at least one branch is valid, 2 if none is, 1 on an input error."
    )]
    Solve {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Target JSON file.
        #[arg(long, value_name = "TARGET.json")]
        target: PathBuf,
        /// Print JSON instead of tables.
        #[arg(long)]
        json: bool,
    },

    /// Forward kinematics on the hyper-state, with the invariants a_k, Phi_k.
    #[command(
        after_help = "Example:\n  hmd fk --robot examples/paper_arm.toml --joints examples/paper_joints.json\n  \
hmd fk --robot examples/skew_arm.toml --joints examples/skew_joints.json --json > target.json\n\n\
The joints file is {\"joints\": [h, h, h]} base to tip, h = {\"re\": [alpha coefficients], \
\"du\": [d coefficients]}. --json prints {\"order\", \"target\", \"pose\", \"invariants\"}; it is \
itself a valid target file for `hmd solve`."
    )]
    Fk {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Joints JSON file.
        #[arg(long, value_name = "JOINTS.json")]
        joints: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },

    /// Validate a robot file and report the Main Theorem's axis conditions.
    #[command(
        after_help = "Example:\n  hmd check --robot examples/skew_arm.toml\n\n\
A robot file:\n  name = \"paper_arm\"\n  [[joint]]            # three of them, base to tip\n  \
direction = [1.0, 0.0, 0.0]\n  moment = [0.0, 0.0, 1.0]   # or: point = [x, y, z], a point on the line\n\n\
Exit status: 0 when |u2 x u1| and |u2 x u3| exceed the tolerance, 1 otherwise."
    )]
    Check {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
    },

    /// Emit a C99 header with the IK and FK kernels of a robot at an order.
    #[command(
        name = "emit-c",
        after_help = "Example:\n  \
hmd emit-c --robot examples/paper_arm.toml --order 3 --prefix arm --out arm_ik.h\n\n\
Declares void arm_ik(const double *target, double *joints, uint32_t *status) and \
void arm_fk(const double *joints, double *target) with DESIGN.md's flat layouts, and \
ARM_ORDER, ARM_TARGET_LEN, ... macros. Without --out the header goes to stdout."
    )]
    EmitC {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Order n (0 to 10): the number of time derivatives carried.
        #[arg(long)]
        order: usize,
        /// Prefix of the C names (a C identifier); default: the robot's name.
        #[arg(long)]
        prefix: Option<String>,
        /// Read the joint lines at run time (an extra `axes[18]` input) instead of folding them in.
        #[arg(long)]
        runtime_axes: bool,
        /// Output file (default: stdout).
        #[arg(long, value_name = "FILE.h")]
        out: Option<PathBuf>,
    },

    /// Emit Rust source with the IK and FK kernels of a robot at an order.
    #[command(
        name = "emit-rust",
        after_help = "Example:\n  \
hmd emit-rust --robot examples/paper_arm.toml --order 2 --out arm_kernels.rs\n\n\
Defines pub fn ik_flat(target: &[f64; 18K], joints: &mut [f64; 12K], status: &mut [u32; 2]) and \
pub fn fk_flat(joints: &[f64; 6K], target: &mut [f64; 18K]), K = order + 1. Without --out the \
source goes to stdout."
    )]
    EmitRust {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Order n (0 to 10).
        #[arg(long)]
        order: usize,
        /// Read the joint lines at run time instead of folding them in.
        #[arg(long)]
        runtime_axes: bool,
        /// Output file (default: stdout).
        #[arg(long, value_name = "FILE.rs")]
        out: Option<PathBuf>,
    },

    /// Operation counts of the generated kernels (before and after optimization).
    #[command(
        after_help = "Example:\n  hmd stats --robot examples/paper_arm.toml --order 3\n  \
hmd stats --robot examples/skew_arm.toml\n\n\
With --order: the IK and FK kernels' counts per operation kind. Without: a table of IK counts \
for orders 0 to 4."
    )]
    Stats {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Order n (0 to 10); without it, a table over orders 0 to 4.
        #[arg(long)]
        order: Option<usize>,
    },

    /// Order-3 IK along a smooth end-effector path: CSV and SVG plots.
    #[command(after_help = "Example:\n  \
hmd trajectory --robot examples/paper_arm.toml --path examples/paper_screw_path.toml --samples 201 --out traj\n\n\
Writes DIR/trajectory.csv (time, and per branch its status, forward-kinematics residual and, per \
joint, alpha, alpha', alpha'', alpha''', d, d', d'', d''') and DIR/position.svg, velocity.svg, \
acceleration.svg, jerk.svg. Branches are followed by nearest-neighbour matching of joint values \
(angles modulo 2 pi) and angles are unwrapped, so the curves do not jump.\n\n\
A path file (see examples/paper_screw_path.toml):\n  \
duration = 2.0                  # seconds\n  \
time_law = \"minimum_jerk\"       # linear | cubic | quintic = minimum_jerk | septic\n  \
[start]                         # the start pose: forward kinematics of joint values...\n  \
joints = [[0.3, 0.0], [-1.2, 0.1], [0.8, 0.0]]   # [alpha, d] per joint\n  \
# ...or position = [x, y, z] with rotation = [[..], [..], [..]] (rows) or axis_angle = [x, y, z, angle]\n  \
[[screw]]                       # one or more screw motions about base-frame lines\n  \
direction = [0.0, 0.0, 1.0]\n  \
point = [0.2, 0.0, 0.0]         # or moment = [..]\n  \
angle = 0.6                     # total rotation [rad]\n  \
distance = 0.1                  # total translation along the line\n\
The pose is g(t) = S1(s(t)) ... Sm(s(t)) g0, s the time law from 0 to 1.")]
    Trajectory {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Path TOML file.
        #[arg(long, value_name = "PATH.toml")]
        path: PathBuf,
        /// Number of samples over the duration (2 to 100000).
        #[arg(long, default_value_t = 201)]
        samples: usize,
        /// Output directory (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo => demo::run(),
        Command::Solve {
            robot,
            target,
            json,
        } => kin::solve(&robot, &target, json),
        Command::Fk {
            robot,
            joints,
            json,
        } => kin::fk(&robot, &joints, json),
        Command::Check { robot } => kin::check(&robot),
        Command::EmitC {
            robot,
            order,
            prefix,
            runtime_axes,
            out,
        } => emit::emit_c(
            &robot,
            order,
            prefix.as_deref(),
            runtime_axes,
            out.as_deref(),
        ),
        Command::EmitRust {
            robot,
            order,
            runtime_axes,
            out,
        } => emit::emit_rust(&robot, order, runtime_axes, out.as_deref()),
        Command::Stats { robot, order } => emit::stats(&robot, order),
        Command::Trajectory {
            robot,
            path,
            samples,
            out,
        } => trajectory::run(&robot, &path, samples, &out),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("hmd: error: {e}");
            ExitCode::from(1)
        }
    }
}
