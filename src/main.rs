//! `hmd`: closed-form inverse kinematics of 3C chains and OPW arms (6R, spherical wrist)
//! on the hyper-state, from the command line: the paper's demo, solve, forward
//! kinematics, robot checks, URDF import, code generation (C, Rust), operation counts
//! and trajectories with plots.

use clap::{Parser, Subcommand};
use hmd_codegen::EmitOptions;
use std::path::PathBuf;
use std::process::ExitCode;

mod branches;
mod demo;
mod emit;
mod import;
mod kin;
mod kin_opw;
mod output;
mod plot;
mod trajectory;
mod trajectory_opw;

pub(crate) use hmd::files::escape_control as escape;
use output::{exit_code, EXIT_USAGE};

/// Closed-form inverse kinematics of 3C serial chains and OPW arms (6R industrial robots
/// with a spherical wrist) on the hyper-state (pose, velocity, acceleration, jerk, ...),
/// with hyper-multidual numbers.
#[derive(Parser)]
#[command(
    name = "hmd",
    version,
    after_help = "Start with the paper's example:\n  hmd demo\n\n\
File formats (robot TOML, target/joints JSON, path TOML): see examples/ and `hmd <command> --help`.\n\
OPW arms (solve, fk, check, trajectory): examples/kuka_kr6_r700_sixx.toml, abb_irb2400_10.toml, \
fanuc_r2000ib_200r.toml, staubli_tx40.toml; from a URDF: `hmd import-urdf`.\n\n\
Input files are read up to 16 MiB; every number in them is at most 1e100 in magnitude. \
--out FILE is written atomically (a temporary file, then a rename), never over an input \
file of the command; --out - is stdout.\n\n\
Exit status: 0 success; 2 no valid branch (solve) or a trajectory sample without one; \
3 a joint limit exceeded along an OPW trajectory (every sample valid); 64 usage error (command line); 65 bad input file; 1 an output could not be written (a reader that closes the pipe early, as `| head` does, is not a failure)."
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

    /// Closed-form hyper-state IK of a robot for a target: both branches (3C), or 8 (OPW).
    #[command(
        after_help = "Example:\n  hmd solve --robot examples/paper_arm.toml --target examples/paper_target.json\n  \
hmd solve --robot examples/paper_arm.toml --target examples/paper_target.json --json\n\n\
The target is {\"target\": [[h, h, h], [h, h, h], [h, h, h]]} (the HMD tensor, row major, each \
h = {\"re\": [..], \"du\": [..]} of Taylor coefficients) or {\"pose_derivatives\": [g, g', ...]} \
(4 x 4 homogeneous matrices as rows). The order is read from the lengths (0 to 10).\n\
--json prints {\"order\": n, \"branches\": [{\"status\": bits, \"valid\": bool, \"fk_residual\": x, \
\"error_estimate\": x, \"joints\": [{\"re\": [..], \"du\": [..]} x3]} x2]}, branch 0 (the paper's \
primary solution) first; a non-finite number is printed as null. The status bits and the \
estimated relative error come from the running error bound (a first-order bound on every \
coefficient's rounding, carried through the inverse: inverse_tracked in hmd-runtime), for 3C \
chains and OPW arms alike.\n\n\
OPW arms (robot file with an [opw] table, e.g. examples/kuka_kr6_r700_sixx.toml): 8 branches in \
fixed slots, slot = 4 shoulder (front 0, back 1) + 2 elbow (up 0, down 1) + wrist (no flip 0, \
flip 1); --json adds per branch \"slot\", \"configuration\" (e.g. \"shoulder front, elbow up, no \
wrist flip\") and \"limits\": null, or for a valid branch of a robot with [limits] \
{\"within\": bool, \"violations\": [{\"joint\", \"quantity\", \"value\", \"lower\", \"upper\"}], \
\"not_checked\": [..], \"position_turns\": [k x6]}; \"joints\" has 6 entries (du zero). Derivative \
k of a joint is k! times its coefficient k; position limits are checked modulo 2 pi.\n\
Exit status: 0 if at least one branch is valid, 2 if none is, 65 on an input error, 64 on a \
usage error. A branch is valid when every status bit is set and its forward-kinematics \
residual is at most 1e-6 max(1, largest target coefficient)."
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
itself a valid target file for `hmd solve`. For an OPW arm the joints file has 6 joints with du \
zero (examples/kuka_kr6_joints.json).\n\
A result that is not finite (joint coefficients too large for f64: their products overflow) \
is an error naming the first such entry, e.g. target[0][0].du[3] (exit 65): fk never prints \
null or NaN."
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
An OPW robot file (see examples/kuka_kr6_r700_sixx.toml):\n  name = \"kr6\"\n  [opw]\n  \
unit = \"mm\"                # or \"m\"\n  a1 = 25\n  a2 = -35\n  b = 0\n  c1 = 400\n  c2 = 315\n  \
c3 = 365\n  c4 = 80\n  offsets = [0, -1.5707963267948966, 0, 0, 0, 0]   # rad, optional\n  \
sign_corrections = [-1, 1, 1, -1, 1, -1]          # optional\n  [limits]                    \
# optional, each key optional (rad, s)\n  position = [[lo, hi] x6]\n  velocity = [v x6]\n  \
acceleration = [a x6]\n  jerk = [j x6]\n\n\
Exit status: 0 when |u2 x u1| and |u2 x u3| exceed the tolerance (3C) or the OPW parameters are \
valid, 65 otherwise (or on any other input error)."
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
ARM_ORDER, ARM_TARGET_LEN, ... macros. Without --out the header goes to stdout.\n\n\
An OPW robot file ([opw] table, e.g. examples/kuka_kr6_r700_sixx.toml) gives the OPW kernels: \
arm_ik(target, joints, status) with joints 8 branches x 6 joints x K angle coefficients \
(ARM_IK_JOINT_AT(branch, joint, k)) and 8 status words, arm_fk(joints, target) with joints \
6 x K, arm_ik_error(target, error) with each slot's error estimate (8 doubles); --runtime-axes (alias --runtime-params) reads the OPW parameters at run time \
(const double *params: a1, a2, b, c1, c2, c3, c4, offsets[6], sign corrections[6])."
    )]
    EmitC {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Order n (0 to 10): the number of time derivatives carried.
        #[arg(long, value_parser = clap::value_parser!(u64).range(0..=10))]
        order: u64,
        /// Prefix of the C names (a C identifier); default: the robot's name.
        #[arg(long)]
        prefix: Option<String>,
        /// Read the joint lines at run time (an extra `axes[18]` input) instead of folding
        /// them in; for an OPW arm its parameters (an extra `params[19]` input).
        #[arg(long, visible_alias = "runtime-params")]
        runtime_axes: bool,
        /// Floating-point type of the buffers and arithmetic: `double`, or `float` for a
        /// single-precision FPU (sqrtf/sinf/..., F literals, f32 status tolerances).
        #[arg(long, default_value = "double", value_parser = ["double", "float"])]
        scalar: String,
        /// Also emit PREFIX_ik_tracked: the inverse with a running error bound, whose status
        /// rejects far fewer accurate branches than PREFIX_ik's; about 4.5 times PREFIX_ik's
        /// operations and compile time.
        #[arg(long)]
        tracked: bool,
        /// Output file, e.g. arm_ik.h (default, and `-`: stdout; a file is written atomically).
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
source goes to stdout. For an OPW robot file: ik_flat(target: &[f64; 18K], joints: &mut [f64; 48K], \
status: &mut [u32; 8]) and fk_flat(joints: &[f64; 6K], target: &mut [f64; 18K])."
    )]
    EmitRust {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Order n (0 to 10).
        #[arg(long, value_parser = clap::value_parser!(u64).range(0..=10))]
        order: u64,
        /// Read the joint lines (OPW arm: the parameters) at run time instead of folding
        /// them in.
        #[arg(long, visible_alias = "runtime-params")]
        runtime_axes: bool,
        /// Floating-point type of the kernels: `f64`, or `f32` (single precision).
        #[arg(long, default_value = "f64", value_parser = ["f64", "f32"])]
        scalar: String,
        /// Leave out the batch kernels' SIMD lanes (`ik_many` and the others then loop over
        /// the single call): about half the compile time of the emitted file.
        #[arg(long)]
        no_lanes: bool,
        /// Compile and call the lanes in every build, not only in those without
        /// `debug_assertions` (for dev profiles with `opt-level` 1 or more).
        #[arg(long, conflicts_with = "no_lanes")]
        lanes_in_debug: bool,
        /// Also emit ik_tracked_flat and its batch ik_tracked_many: the inverse with a
        /// running error bound, whose status rejects far fewer accurate branches than
        /// ik_flat's; about 4.5 times ik_flat's operations and compile time.
        #[arg(long)]
        tracked: bool,
        /// Output file, e.g. arm_kernels.rs (default, and `-`: stdout; a file is written
        /// atomically).
        #[arg(long, value_name = "FILE.rs")]
        out: Option<PathBuf>,
    },

    /// Operation counts of the generated kernels (before and after optimization).
    #[command(
        after_help = "Example:\n  hmd stats --robot examples/paper_arm.toml --order 3\n  \
hmd stats --robot examples/skew_arm.toml\n\n\
With --order: the IK and FK kernels' counts per operation kind, and those of ik_tracked (the inverse \
with a running error bound, emitted with --tracked). Without: a table of IK counts for orders 0 to 4. \
3C chains and OPW arms alike."
    )]
    Stats {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Order n (0 to 10); without it, a table over orders 0 to 4.
        #[arg(long, value_parser = clap::value_parser!(u64).range(0..=10))]
        order: Option<u64>,
    },

    /// Order-3 IK along a smooth end-effector path: CSV and SVG plots (3C chains, OPW arms).
    #[command(after_help = "Example:\n  \
hmd trajectory --robot examples/paper_arm.toml --path examples/paper_screw_path.toml --samples 201 --out traj\n  \
hmd trajectory --robot examples/kuka_kr6_r700_sixx.toml --path examples/kuka_kr6_path.toml --out kr6\n\n\
3C chains: writes DIR/trajectory.csv (t, and per branch b0, b1: source (the IK branch), status, \
valid, fk_residual, error_estimate and, per joint, alpha, alpha', alpha'', alpha''', d, d', d'', \
d''') and DIR/position.svg, velocity.svg, acceleration.svg, jerk.svg, and error.svg (log10 of each \
branch's estimated relative error, with the validity tolerance 1e-9 dashed). valid is 1 when every \
status bit is set (status 15) and the forward-kinematics residual is at most 1e-6 max(1, largest \
target coefficient), as for `hmd solve`; else 0. Branches are followed by nearest-neighbour \
matching of joint values (angles modulo 2 pi) and angles are unwrapped, so the curves do not jump.\n\n\
OPW arms (robot file with [opw]; the path starts from joints = [q1, .., q6] or a pose): one branch \
slot is followed for the whole path (--branch, default the slot through the start joints, else \
the first slot valid at t = 0); a configuration changes only through a singularity, where the \
slot's samples are not valid. trajectory.csv: t, slot, status, valid, fk_residual, \
error_estimate (the followed slot's estimated relative error), arm_conditioning, wrist_conditioning, theta1 .. theta6 with _dot, _ddot, _dddot (rad, s), and \
theta<j>_<position|velocity|acceleration|jerk>_exceeded, 1 where a valid sample is beyond the \
robot file's [limits] (position modulo 2 pi, as `hmd solve`), 0 where it is within, empty where \
not checked (no finite limit given for that joint and quantity, or the sample is not valid). Plots: position.svg .. jerk.svg \
with the limits dashed (those within 3x the curves) and the samples beyond them marked, error.svg \
(log10 of the followed slot's estimated relative error, the tolerance 1e-9 dashed) and, when the robot file gives finite velocity, \
acceleration or jerk limits, limits.svg (|theta^(k)| / limit, the joints with a finite limit). \
Exit status 2 if a sample is not valid, else 3 if a limit is exceeded, else 0.\n\n\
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
The pose is g(t) = S1(s(t)) ... Sm(s(t)) g0, s the time law from 0 to 1. Lengths in a path file (point, moment, position, distance) are in metres, also for a robot file with unit = \"mm\"; without time_law the law is quintic, without [start] g0 is the home pose (identity).")]
    Trajectory {
        /// Robot TOML file.
        #[arg(long, value_name = "ROBOT.toml")]
        robot: PathBuf,
        /// Path TOML file.
        #[arg(long, value_name = "PATH.toml")]
        path: PathBuf,
        /// Number of samples over the duration (2 to 100000).
        #[arg(long, default_value_t = 201, value_parser = clap::value_parser!(u64).range(2..=100_000))]
        samples: u64,
        /// Output directory (created if missing; removed again if the command fails and
        /// created it). It gets DIR/trajectory.csv, position.svg, velocity.svg,
        /// acceleration.svg, jerk.svg, error.svg and, for an OPW arm with velocity,
        /// acceleration or jerk limits, limits.svg (files of these names are replaced);
        /// `-` writes only the CSV, to stdout, and the summary to stderr.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// OPW arms: the branch slot to follow (0 to 7, slot = 4 shoulder + 2 elbow +
        /// wrist); default: the slot through the path's start joints, else the first
        /// slot valid at t = 0.
        #[arg(long, value_name = "SLOT", value_parser = clap::value_parser!(u64).range(0..=7))]
        branch: Option<u64>,
    },

    /// Import a URDF as an OPW robot file: fit the seven lengths, offsets and signs.
    #[command(
        name = "import-urdf",
        after_help = "Example:\n  hmd import-urdf examples/kuka_kr6_r700_sixx.urdf --out kr6.toml\n\n\
Reads the serial chain of six revolute joints from --base (default: the root link) to --tip \
(default: the child of the sixth revolute joint, then down through fixed joints while there is \
one), reads the joint lines at joint values 0 and fits an OPW arm (hmd-runtime's OpwArm: joint 1 \
the base z axis, joints 2, 3 parallel and perpendicular to it, joints 4, 5, 6 meeting in the \
wrist centre, the flange z axis along joint 6). Prints the residual: for each joint the \
distance of the URDF joint origin from the fitted line and the angle between the axes, the \
flange pose, and the forward kinematics against the URDF's transforms at random joint values. \
Exact (all below 1e-9): no warning. Within --tolerance (m) and --angle-tolerance (rad): a \
warning with the sizes. Beyond: an error (exit 65), no file written. Limits (position, \
velocity; acceleration and jerk from URDF 1.2) are copied into [limits]; a limit that is \
not one (lower above upper, a negative or NaN rate) is an error (exit 65)."
    )]
    ImportUrdf {
        /// URDF file.
        #[arg(value_name = "ROBOT.urdf")]
        urdf: PathBuf,
        /// Output robot TOML (default, and `-`: stdout, the report then goes to stderr;
        /// with a file the report goes to stdout).
        #[arg(long, value_name = "ROBOT.toml")]
        out: Option<PathBuf>,
        /// Base link (the frame of joint 1: its line must be the z axis).
        #[arg(long, value_name = "LINK")]
        base: Option<String>,
        /// Tip link (the flange frame: its z axis must be joint 6's axis).
        #[arg(long, value_name = "LINK")]
        tip: Option<String>,
        /// Largest accepted distance of the URDF from an exact OPW arm, in metres.
        #[arg(long, default_value_t = 1e-3)]
        tolerance: f64,
        /// Largest accepted angle of the URDF from an exact OPW arm, in radians.
        #[arg(long, default_value_t = 1e-3)]
        angle_tolerance: f64,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.use_stderr() => {
            let _ = e.print();
            return ExitCode::from(EXIT_USAGE);
        }
        // --help, --version: stdout, and a stdout that cannot take them is a failure
        // (exit 1), as for every command's output; a closed pipe is not.
        Err(e) => {
            return match output::print(&e.render().to_string()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(err) => {
                    eprintln!("hmd: error: {err}");
                    ExitCode::from(1)
                }
            };
        }
    };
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
            scalar,
            tracked,
            out,
        } => emit::emit_c(
            &robot,
            order as usize,
            prefix.as_deref(),
            (runtime_axes, &scalar),
            &EmitOptions {
                tracked,
                ..EmitOptions::default()
            },
            out.as_deref(),
        ),
        Command::EmitRust {
            robot,
            order,
            runtime_axes,
            scalar,
            no_lanes,
            lanes_in_debug,
            tracked,
            out,
        } => emit::emit_rust(
            &robot,
            order as usize,
            (runtime_axes, &scalar),
            &EmitOptions {
                tracked,
                lanes: !no_lanes && EmitOptions::default().lanes,
                lanes_in_debug,
            },
            out.as_deref(),
        ),
        Command::Stats { robot, order } => emit::stats(&robot, order.map(|n| n as usize)),
        Command::Trajectory {
            robot,
            path,
            samples,
            out,
            branch,
        } => trajectory::run(
            &robot,
            &path,
            samples as usize,
            &out,
            branch.map(|b| b as usize),
        ),
        Command::ImportUrdf {
            urdf,
            out,
            base,
            tip,
            tolerance,
            angle_tolerance,
        } => import::run(
            &urdf,
            out.as_deref(),
            base.as_deref(),
            tip.as_deref(),
            tolerance,
            angle_tolerance,
        ),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("hmd: error: {}", escape(&e.to_string()));
            ExitCode::from(exit_code(e.as_ref()))
        }
    }
}
