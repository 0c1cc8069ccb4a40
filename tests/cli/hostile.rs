//! Hostile input (issue 10, part 5): each finding of the review, fixed, with its test.

use crate::common::{hmd, root, scratch};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const ARM: &str = "examples/paper_arm.toml";
const TARGET: &str = "examples/paper_target.json";
const PATH: &str = "examples/paper_screw_path.toml";
const URDF: &str = "examples/kuka_kr6_r700_sixx.urdf";

/// Runs `hmd` in `dir` (not the workspace root): (exit code, stdout, stderr).
fn hmd_in(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hmd"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the hmd binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr,
    )
}

fn abs(p: &str) -> String {
    root().join(p).display().to_string()
}

fn copy_to(dir: &Path, from: &str, name: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::copy(root().join(from), &p).unwrap();
    p
}

/// F1: /dev/zero, /dev/urandom and a file over 16 MiB as any input fail fast with exit 65.
#[test]
fn endless_or_huge_input_files_fail_fast() {
    let dir = scratch("hostile_big");
    let big = dir.join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len((16 << 20) + 1).unwrap(); // sparse: 16 MiB + 1 byte of zeros
    let big = big.to_str().unwrap().to_string();
    for dev in ["/dev/zero", "/dev/urandom", big.as_str()] {
        if !Path::new(dev).exists() {
            eprintln!("note: {dev} does not exist here, skipped");
            continue;
        }
        let cases: Vec<Vec<&str>> = vec![
            vec!["solve", "--robot", dev, "--target", TARGET],
            vec!["solve", "--robot", ARM, "--target", dev],
            vec!["fk", "--robot", ARM, "--joints", dev],
            vec!["check", "--robot", dev],
            vec!["emit-c", "--robot", dev, "--order", "1", "--prefix", "arm"],
            vec!["trajectory", "--robot", ARM, "--path", dev, "--out", "-"],
            vec!["import-urdf", dev],
        ];
        for args in cases {
            let start = Instant::now();
            let (code, _, err) = hmd(&args);
            let took = start.elapsed();
            assert_eq!(code, 65, "{args:?}: {err}");
            assert!(
                err.contains(&format!("{dev}: cannot read the file: larger than 16 MiB")),
                "{args:?}: {err}"
            );
            assert!(took < Duration::from_secs(20), "{args:?} took {took:?}");
        }
    }
}

fn screws(n: usize) -> String {
    let mut s = String::from("duration = 1.0\n");
    for i in 0..n {
        s.push_str(&format!(
            "[[screw]]\ndirection = [0.0, 0.0, 1.0]\npoint = [{}, 0.0, 0.0]\nangle = 0.0001\n",
            i as f64 * 1e-3
        ));
    }
    s
}

/// F2: at most 1000 `[[screw]]` tables (the error points at the first one beyond), and
/// reading 1000 is fast (the positions of tables are no longer computed for each one).
#[test]
fn screw_tables_are_capped_and_read_in_linear_time() {
    let dir = scratch("hostile_screws");
    let p = dir.join("many.toml");
    std::fs::write(&p, screws(1001)).unwrap();
    let ps = p.to_str().unwrap();
    let (code, _, err) = hmd(&["trajectory", "--robot", ARM, "--path", ps, "--out", "-"]);
    assert_eq!(code, 65, "{err}");
    // Table 1001 starts at line 2 + 4 * 1000.
    assert!(
        err.contains(&format!(
            "{ps}:4002:1: screw: 1001 [[screw]] tables: at most 1000"
        )),
        "{err}"
    );
    // The largest accepted file: parsed and solved at 3 samples within a CI-sized time.
    std::fs::write(&p, screws(1000)).unwrap();
    let start = Instant::now();
    let spec = hmd::files::path::PathSpec::from_file(&p).unwrap();
    assert_eq!(spec.screws.len(), 1000);
    let took = start.elapsed();
    assert!(
        took < Duration::from_secs(5),
        "1000 screws read in {took:?}"
    );
    let (code, out, err) = hmd(&[
        "trajectory",
        "--robot",
        ARM,
        "--path",
        ps,
        "--samples",
        "3",
        "--out",
        "-",
    ]);
    assert!(code == 0 || code == 2, "{err}");
    assert_eq!(out.lines().count(), 4, "header and 3 samples");
}

/// F6: --out is written atomically and never over an input of the same command (same
/// path, another spelling, a hard link); `--out -` is stdout and creates no file `-`.
#[test]
fn outputs_never_overwrite_inputs_and_dash_is_stdout() {
    let dir = scratch("hostile_out");
    let robot = copy_to(&dir, ARM, "arm.toml");
    let before = std::fs::read(&robot).unwrap();
    let link = dir.join("link.toml");
    std::fs::hard_link(&robot, &link).unwrap();
    let r = robot.to_str().unwrap();
    let spelled = format!("{}/./arm.toml", dir.display());
    for out in [r, spelled.as_str(), link.to_str().unwrap()] {
        for cmd in ["emit-c", "emit-rust"] {
            let mut args = vec![cmd, "--robot", r, "--order", "1", "--out", out];
            if cmd == "emit-c" {
                args.extend(["--prefix", "arm"]);
            }
            let (code, _, err) = hmd(&args);
            assert_eq!(code, 64, "{args:?}: {err}");
            assert!(err.contains("refusing to write"), "{err}");
            assert_eq!(std::fs::read(&robot).unwrap(), before, "input unchanged");
        }
    }
    let urdf = copy_to(&dir, URDF, "kr6.urdf");
    let u = urdf.to_str().unwrap();
    let (code, _, err) = hmd(&["import-urdf", u, "--out", u]);
    assert_eq!(code, 64, "{err}");
    assert!(err.contains("refusing to write"), "{err}");
    // A trajectory whose output directory holds the path file under an output name.
    let traj = dir.join("traj");
    std::fs::create_dir_all(&traj).unwrap();
    let path = copy_to(&traj, PATH, "trajectory.csv");
    let path_before = std::fs::read(&path).unwrap();
    let (code, _, err) = hmd(&[
        "trajectory",
        "--robot",
        ARM,
        "--path",
        path.to_str().unwrap(),
        "--samples",
        "5",
        "--out",
        traj.to_str().unwrap(),
    ]);
    assert_eq!(code, 64, "{err}");
    assert_eq!(std::fs::read(&path).unwrap(), path_before);

    // An allowed overwrite replaces the file and leaves no temporary file behind.
    let header = dir.join("arm_ik.h");
    std::fs::write(&header, "old").unwrap();
    let (code, _, err) = hmd(&[
        "emit-c",
        "--robot",
        r,
        "--order",
        "1",
        "--prefix",
        "arm",
        "--out",
        header.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&header)
        .unwrap()
        .contains("ARM_HMD_H"));
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.contains("hmd-tmp")), "{names:?}");

    // `--out -`: stdout, no file named `-` (run in the scratch directory).
    let work = scratch("hostile_dash");
    let (code, out, err) = hmd_in(
        &work,
        &[
            "emit-c",
            "--robot",
            &abs(ARM),
            "--order",
            "1",
            "--prefix",
            "arm",
            "--out",
            "-",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("#ifndef ARM_HMD_H"), "{out}");
    let (code, out, err) = hmd_in(&work, &["import-urdf", &abs(URDF), "--out", "-"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("[opw]"), "{out}");
    let (code, out, err) = hmd_in(
        &work,
        &[
            "trajectory",
            "--robot",
            &abs(ARM),
            "--path",
            &abs(PATH),
            "--samples",
            "7",
            "--out",
            "-",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("t,b0_source,"), "{out}");
    assert_eq!(out.lines().count(), 8);
    assert!(
        err.contains("samples with no valid branch: 0 of 7"),
        "{err}"
    );
    assert!(!work.join("-").exists(), "no file named -");
    assert_eq!(
        std::fs::read_dir(&work).unwrap().count(),
        0,
        "nothing written"
    );
}

/// F7: usage errors exit 64, bad input 65, no valid branch 2; documented in --help and
/// README.md.
#[test]
fn exit_codes_are_distinct_and_documented() {
    for args in [
        vec!["emit-c", "--robot", ARM, "--order", "3.0"],
        vec!["emit-c", "--robot", ARM, "--order", "11"],
        vec!["solve", "--robot", ARM],
        vec!["frobnicate"],
        vec![
            "trajectory",
            "--robot",
            ARM,
            "--path",
            PATH,
            "--samples",
            "1",
            "--out",
            "-",
        ],
    ] {
        let (code, _, err) = hmd(&args);
        assert_eq!(code, 64, "{args:?}: {err}");
    }
    let (code, _, err) = hmd(&["solve", "--robot", TARGET, "--target", TARGET]);
    assert_eq!(code, 65, "{err}");
    let (code, _, err) = hmd(&["solve", "--robot", "no/such/file.toml", "--target", TARGET]);
    assert_eq!(code, 65, "{err}");
    let (code, out, _) = hmd(&["--help"]);
    assert_eq!(code, 0);
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    for doc in [&out, &readme] {
        for words in [
            "2 no valid branch",
            "64 usage error",
            "65 bad input",
            "1 an output could not be written",
        ] {
            assert!(doc.contains(words), "missing {words:?}");
        }
    }
}

/// A robot whose first and third axes are both the x axis, and a path rotating about x:
/// `R u3 = u1` at every sample, the degenerate set (22) of the Main Theorem.
fn degenerate_files(dir: &Path) -> (PathBuf, PathBuf) {
    let robot = dir.join("xzx.toml");
    std::fs::write(
        &robot,
        "name = \"xzx\"\n[[joint]]\ndirection = [1.0, 0.0, 0.0]\nmoment = [0.0, 0.0, 0.0]\n\
         [[joint]]\ndirection = [0.0, 0.0, 1.0]\npoint = [0.5, 0.0, 0.0]\n\
         [[joint]]\ndirection = [1.0, 0.0, 0.0]\npoint = [0.0, 0.0, 0.3]\n",
    )
    .unwrap();
    let path = dir.join("about_x.toml");
    std::fs::write(
        &path,
        "duration = 1.0\n[[screw]]\ndirection = [1.0, 0.0, 0.0]\nmoment = [0.0, 0.0, 0.0]\n\
         angle = 0.5\n",
    )
    .unwrap();
    (robot, path)
}

/// F8: a trajectory with no valid branch anywhere says so, counts the samples and exits 2.
#[test]
fn trajectory_summary_counts_samples_without_a_valid_branch() {
    let dir = scratch("hostile_degenerate");
    let (robot, path) = degenerate_files(&dir);
    let out = dir.join("out");
    let (code, stdout, err) = hmd(&[
        "trajectory",
        "--robot",
        robot.to_str().unwrap(),
        "--path",
        path.to_str().unwrap(),
        "--samples",
        "9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stdout}{err}");
    assert!(stdout.contains("no sample has a valid branch"), "{stdout}");
    assert!(
        stdout.contains("samples with no valid branch: 9 of 9"),
        "{stdout}"
    );
    assert!(!stdout.contains("0.000e0"), "{stdout}");
    assert!(err.contains("9 sample(s) have no valid branch"), "{err}");
    // The CSV agrees: no branch has every status bit set, and the valid column is 0.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    for line in csv.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        for b in ["b0", "b1"] {
            let s: u32 = v[col(&format!("{b}_status"))].parse().unwrap();
            assert_ne!(s, hmd_runtime::Status::VALID.0, "{line}");
            assert_eq!(v[col(&format!("{b}_valid"))], "0", "{line}");
        }
    }
}

/// F3: whatever the target, a branch printed `valid: true` has a forward-kinematics
/// residual within the documented gate (1e-6 max(1, largest target coefficient)), and
/// exit 0 means such a branch exists. Targets: forward kinematics of random joints at
/// orders 0 to 10 with large velocities, and near the singular and degenerate sets.
#[test]
fn solve_never_calls_a_branch_valid_whose_forward_kinematics_misses() {
    let dir = scratch("hostile_f3");
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut checked = 0;
    for case in 0..60 {
        let order = case % 11;
        let scale = [1.0, 1e3, 1e6][case % 3];
        // Every few cases, alpha2 near 0 or pi (near the singular set d = 0, Eq. 29).
        let near = if case % 4 == 0 { 1e-9 } else { 1.0 };
        let mut joints = Vec::new();
        for j in 0..3 {
            let mut re = vec![0.0; order + 1];
            let mut du = vec![0.0; order + 1];
            for k in 0..=order {
                re[k] = next() * if k == 0 { 3.0 } else { scale };
                du[k] = next() * scale;
            }
            if j == 1 {
                re[0] *= near;
            }
            joints.push(serde_json::json!({"re": re, "du": du}));
        }
        let jf = dir.join(format!("j{case}.json"));
        std::fs::write(&jf, serde_json::json!({ "joints": joints }).to_string()).unwrap();
        let tf = dir.join(format!("t{case}.json"));
        let (code, out, err) = hmd(&[
            "fk",
            "--robot",
            ARM,
            "--joints",
            jf.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(code, 0, "{err}");
        std::fs::write(&tf, &out).unwrap();
        let target: serde_json::Value = serde_json::from_str(&out).unwrap();
        let largest = target["target"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap())
            .flat_map(|h| {
                h["re"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .chain(h["du"].as_array().unwrap())
                    .map(|x| x.as_f64().unwrap().abs())
                    .collect::<Vec<_>>()
            })
            .fold(0.0f64, f64::max);
        let (code, out, err) = hmd(&[
            "solve",
            "--robot",
            ARM,
            "--target",
            tf.to_str().unwrap(),
            "--json",
        ]);
        if code == 65 {
            // The target was refused (e.g. not orthogonal enough after rounding): fine.
            assert!(
                err.contains("t") && err.starts_with("hmd: error: "),
                "{err}"
            );
            continue;
        }
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let mut any = false;
        for b in v["branches"].as_array().unwrap() {
            if b["valid"] == true {
                any = true;
                let r = b["fk_residual"].as_f64().unwrap();
                assert!(
                    r <= 1e-6 * largest.max(1.0),
                    "case {case}: valid with residual {r}"
                );
            }
        }
        assert_eq!(code, if any { 0 } else { 2 }, "{out}");
        checked += 1;
    }
    assert!(checked > 30, "only {checked} targets solved");
}

/// F9-F16: one message per problem, short numbers, no internal names or raw control
/// characters, one magnitude limit, C prefixes, no empty directory.
#[test]
fn messages_limits_prefixes_and_directories() {
    let dir = scratch("hostile_msgs");
    let w = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    // F9: a huge, almost orthogonal moment: check and solve say the same, at the value.
    let r = w(
        "huge_moment.toml",
        "name = \"x\"\n[[joint]]\ndirection = [1.0, 0.0, 0.0]\nmoment = [1e-7, 1e9, 0.0]\n\
         [[joint]]\ndirection = [0.0, 0.0, 1.0]\nmoment = [0.0, 0.0, 0.0]\n\
         [[joint]]\ndirection = [0.0, 1.0, 0.0]\nmoment = [0.0, 0.0, 0.0]\n",
    );
    let (c1, o1, e1) = hmd(&["check", "--robot", &r]);
    let (c2, _, e2) = hmd(&["solve", "--robot", &r, "--target", TARGET]);
    assert_eq!((c1, c2), (65, 65));
    assert!(!o1.contains("each valid"), "{o1}");
    let want = format!("{r}:4:10: joint 1: moment: not a unit line");
    assert!(e1.contains(&want) && e2.contains(&want), "{e1}\n{e2}");
    assert!(!e2.contains("axis conditions fail"), "{e2}");

    // F12/F13: one limit, 1e100, for every number of every file, printed short.
    let big = "1.5e300";
    let cases = [
        (
            "r.toml",
            std::fs::read_to_string(root().join(ARM))
                .unwrap()
                .replacen("[0.0, 0.0, 1.0]", &format!("[0.0, 0.0, {big}]"), 1),
            "robot",
        ),
        (
            "j.json",
            format!(
                "{{\"joints\": [{{\"re\": [{big}], \"du\": [0]}}, {{\"re\": [0], \"du\": [0]}}, \
                 {{\"re\": [0], \"du\": [0]}}]}}"
            ),
            "joints",
        ),
        (
            "p.toml",
            format!("duration = 1.0\n[[screw]]\ndirection = [0, 0, 1]\npoint = [0, 0, 0]\nangle = {big}\n"),
            "path",
        ),
        (
            "o.toml",
            std::fs::read_to_string(root().join("examples/kuka_kr6_r700_sixx.toml"))
                .unwrap()
                .replacen("a1 = 25", &format!("a1 = {big}"), 1),
            "robot",
        ),
    ];
    for (name, text, kind) in cases {
        let p = w(name, &text);
        let args: Vec<&str> = match kind {
            "robot" => vec!["check", "--robot", &p],
            "joints" => vec!["fk", "--robot", ARM, "--joints", &p],
            _ => vec!["trajectory", "--robot", ARM, "--path", &p, "--out", "-"],
        };
        let (code, _, err) = hmd(&args);
        assert_eq!(code, 65, "{name}: {err}");
        assert!(
            err.contains("is 1.5e300, beyond the limit 1e100"),
            "{name}: {err}"
        );
        assert!(err.len() < 400, "{name}: short message: {err}");
    }
    let t = w(
        "t.json",
        &std::fs::read_to_string(root().join(TARGET))
            .unwrap()
            .replacen("1.0", big, 1),
    );
    let (code, _, err) = hmd(&["solve", "--robot", ARM, "--target", &t]);
    assert_eq!(code, 65, "{err}");
    assert!(err.contains("1e100") && err.len() < 400, "{err}");

    // F14: no internal type names; control characters escaped (in values and file names).
    for (name, text) in [
        ("a.json", "[]"),
        ("b.json", "{\"target\": [[1]]}"),
        ("c.json", "{\"joints\": 3}"),
        ("d.toml", "name = 3\n"),
        ("e.toml", "[[joint]]\ndirection = 3\n"),
        (
            "f.toml",
            "name = \"a\u{1b}[31m\"\n[opw]\nunit = \"m\u{7}\"\n",
        ),
        ("g\u{1b}[2J.toml", "oops"),
    ] {
        let p = w(name, text);
        for args in [
            vec!["solve", "--robot", ARM, "--target", &p],
            vec!["fk", "--robot", ARM, "--joints", &p],
            vec!["check", "--robot", &p],
        ] {
            let (code, _, err) = hmd(&args);
            assert_eq!(code, 65, "{args:?}: {err}");
            for internal in ["Raw", "struct ", "Spanned", "HmdJson"] {
                assert!(!err.contains(internal), "{args:?}: {err}");
            }
            assert!(
                !err.trim_end().chars().any(|c| c.is_control()),
                "{args:?}: {err:?}"
            );
        }
    }

    // F10/F11: reserved and colliding C prefixes.
    for prefix in ["_", "__arm", "_Arm", "a__b", "ARM", "Arm"] {
        let (code, _, err) = hmd(&["emit-c", "--robot", ARM, "--order", "0", "--prefix", prefix]);
        assert_eq!(code, 64, "{prefix}: {err}");
        assert!(err.contains("--prefix"), "{err}");
    }
    let (code, out, _) = hmd(&[
        "emit-c", "--robot", ARM, "--order", "0", "--prefix", "arm_2",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("ARM_2_HMD_H"));

    // F15: a failed trajectory leaves no directory behind.
    let bad = w(
        "bad_path.toml",
        "duration = 1.0\n[[screw]]\ndirection = [0, 0, 0]\npoint = [0, 0, 0]\n",
    );
    let out = dir.join("never");
    let (code, _, err) = hmd(&[
        "trajectory",
        "--robot",
        ARM,
        "--path",
        &bad,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 65, "{err}");
    assert!(!out.exists(), "no directory left behind");
}

/// Issue 10 F14, headings too: a robot name, joint names and file names with control
/// characters are printed escaped in every heading of every command (stdout and stderr),
/// and in the SVG titles of a trajectory.
#[test]
fn headings_escape_control_characters_in_names() {
    let dir = scratch("hostile_headings");
    let evil = "x\u{1b}[31m\ry\u{7}";
    let escaped = "x\\u{1b}[31m\\ry\\u{7}";
    let w = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    // TOML's \u escapes: the names hold the raw control characters once parsed.
    let toml_name = |file: &str, from: &str| {
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        let esc: String = evil
            .chars()
            .map(|c| {
                if c.is_control() {
                    format!("\\u{:04X}", c as u32)
                } else {
                    c.to_string()
                }
            })
            .collect();
        text.replacen(from, &format!("name = \"{esc}\""), 1)
    };
    let arm = w(
        &format!("arm{evil}.toml"),
        &toml_name(ARM, "name = \"paper_arm\""),
    );
    let kr6 = w(
        &format!("kr6{evil}.toml"),
        &toml_name(
            "examples/kuka_kr6_r700_sixx.toml",
            "name = \"kuka_kr6_r700_sixx\"",
        ),
    );
    let target = w(
        &format!("t{evil}.json"),
        &std::fs::read_to_string(root().join(TARGET)).unwrap(),
    );
    let joints = w(
        &format!("j{evil}.json"),
        &std::fs::read_to_string(root().join("examples/paper_joints.json")).unwrap(),
    );
    let joints6 = w(
        &format!("j6{evil}.json"),
        &std::fs::read_to_string(root().join("examples/kuka_kr6_joints.json")).unwrap(),
    );
    let urdf = w(
        &format!("r{evil}.urdf"),
        &std::fs::read_to_string(root().join(URDF))
            .unwrap()
            .replacen(
                "<robot name=\"kuka_kr6_r700_sixx\">",
                "<robot name=\"kr&#13;6\">",
                1,
            )
            .replace("joint_a1", "joint&#9;a1"),
    );
    let traj = dir.join(format!("traj{evil}"));
    let traj6 = dir.join(format!("traj6{evil}"));
    let (traj, traj6) = (traj.to_str().unwrap(), traj6.to_str().unwrap());
    let toml_out = dir.join(format!("o{evil}.toml"));
    let runs: Vec<Vec<&str>> = vec![
        vec!["check", "--robot", &arm],
        vec!["check", "--robot", &kr6],
        vec!["solve", "--robot", &arm, "--target", &target],
        vec!["solve", "--robot", &kr6, "--target", &target],
        vec!["fk", "--robot", &arm, "--joints", &joints],
        vec!["fk", "--robot", &kr6, "--joints", &joints6],
        vec!["stats", "--robot", &arm, "--order", "1"],
        vec!["stats", "--robot", &arm],
        vec!["emit-c", "--robot", &arm, "--order", "0"],
        vec![
            "trajectory",
            "--robot",
            &arm,
            "--path",
            PATH,
            "--samples",
            "5",
            "--out",
            traj,
        ],
        vec![
            "trajectory",
            "--robot",
            &kr6,
            "--path",
            "examples/kuka_kr6_path.toml",
            "--samples",
            "5",
            "--out",
            traj6,
        ],
        vec!["import-urdf", &urdf],
        vec!["import-urdf", &urdf, "--out", toml_out.to_str().unwrap()],
    ];
    for args in &runs {
        let (code, out, err) = hmd(args);
        assert!(code != 1 && code != 101, "{args:?}: {code} {err}");
        for (stream, text) in [("stdout", &out), ("stderr", &err)] {
            assert!(
                !text.chars().any(|c| c.is_control() && c != '\n'),
                "{args:?}: raw control character on {stream}: {text:?}"
            );
        }
        let both = format!("{out}{err}");
        assert!(
            both.contains(escaped) || both.contains("\\r") || both.contains("\\t"),
            "{args:?}: the name is shown escaped: {both}"
        );
    }
    for d in [traj, traj6] {
        for f in std::fs::read_dir(d).unwrap() {
            let p = f.unwrap().path();
            if p.extension().is_some_and(|e| e == "svg") {
                let svg = std::fs::read_to_string(&p).unwrap();
                assert!(
                    !svg.contains('\u{1b}') && !svg.contains('\u{7}') && !svg.contains('\r'),
                    "{}",
                    p.display()
                );
            }
        }
    }
}

/// A UTF-8 byte-order mark (Notepad, PowerShell's `Out-File -Encoding utf8`) at the start
/// of any input file is skipped: JSON files were refused ("1:1: expected value"), and
/// TOML positions on line 1 counted it as a column. UTF-16 is named as such.
#[test]
fn a_leading_utf8_byte_order_mark_is_skipped() {
    let dir = scratch("bom");
    let bom = |from: &str, name: &str| -> String {
        let mut bytes = vec![0xef, 0xbb, 0xbf];
        bytes.extend(std::fs::read(root().join(from)).unwrap());
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p.display().to_string()
    };
    let target = bom(TARGET, "target.json");
    let joints = bom("examples/paper_joints.json", "joints.json");
    let arm = bom(ARM, "arm.toml");
    let opw = bom("examples/kuka_kr6_r700_sixx.toml", "kr6.toml");
    let opw_joints = bom("examples/kuka_kr6_joints.json", "kr6_joints.json");
    let path = bom(PATH, "path.toml");
    let (_, plain, _) = hmd(&["solve", "--robot", ARM, "--target", TARGET, "--json"]);
    let (code, out, err) = hmd(&["solve", "--robot", &arm, "--target", &target, "--json"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, plain);
    let (_, plain, _) = hmd(&[
        "fk",
        "--robot",
        ARM,
        "--joints",
        "examples/paper_joints.json",
        "--json",
    ]);
    let (code, out, err) = hmd(&["fk", "--robot", &arm, "--joints", &joints, "--json"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, plain);
    let (code, _, err) = hmd(&["fk", "--robot", &opw, "--joints", &opw_joints]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = hmd(&["check", "--robot", &opw]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = hmd(&["trajectory", "--robot", &arm, "--path", &path, "--out", "-"]);
    assert_eq!(code, 0, "{err}");
    // Positions on line 1 are those an editor shows (the mark is no column).
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, b"\xef\xbb\xbfname = 3\n").unwrap();
    let bad = bad.display().to_string();
    let (code, _, err) = hmd(&["check", "--robot", &bad]);
    assert_eq!(code, 65);
    assert!(
        err.contains(&format!("{bad}:1:8: TOML syntax error")),
        "{err}"
    );
    // UTF-16 (Windows PowerShell's `>`): said so.
    let utf16 = dir.join("utf16.json");
    let mut bytes = vec![0xff, 0xfe];
    for c in std::fs::read_to_string(root().join(TARGET))
        .unwrap()
        .encode_utf16()
    {
        bytes.extend(c.to_le_bytes());
    }
    std::fs::write(&utf16, bytes).unwrap();
    let utf16 = utf16.display().to_string();
    let (code, _, err) = hmd(&["solve", "--robot", ARM, "--target", &utf16]);
    assert_eq!(code, 65);
    assert!(
        err.contains("UTF-16 text") && err.contains("save it as UTF-8"),
        "{err}"
    );
}
