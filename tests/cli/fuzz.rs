//! Structure-aware fuzzing of every file parser (issue 10, part 6) with proptest: robot
//! TOML (3C and [opw]), target JSON, joints JSON, path TOML and URDF import. Inputs are
//! built from the formats' own keys and values (numbers including NaN, infinities, 1e300,
//! wrong shapes and types, strings with control characters), then optionally cut or
//! edited at a random point. Each must be accepted (and then usable: solved, differentiated
//! without a panic) or refused with an error that names the file, without internal type
//! names or raw control characters. No panic anywhere (proptest fails on one).
//!
//! CI runs `FUZZ_CASES` cases per parser (default 256, a few seconds); `scripts/fuzz` runs
//! 10^6+ in release.

use hmd::files::path::PathSpec;
use hmd::files::{import_urdf, FileError, JointsFile, RobotFile, TargetFile};
use hmd_runtime::{Chain3C, HyperState};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

const NAME: &str = "fuzz\u{1b}in.toml";

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256)
}

/// The inputs' seed: `FUZZ_SEED` (a number; `scripts/fuzz` draws one per run and prints
/// it), else a fixed one, so that the bounded sample CI runs is the same on every run and
/// a failure there reproduces.
fn seed() -> u64 {
    std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5eed_f022)
}

fn runner() -> TestRunner {
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    };
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed().to_le_bytes());
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &bytes);
    TestRunner::new_with_rng(config, rng)
}

/// The error's text names the file (escaped) first and carries nothing internal or raw.
/// An internal name counts only where the input itself does not contain it: an error may
/// quote the user's own key (`unknown field `time_lRaw``).
fn check_error(e: &FileError, input: &str) -> Result<(), TestCaseError> {
    let s = e.to_string();
    prop_assert!(s.starts_with("fuzz\\u{1b}in.toml"), "{s}");
    prop_assert!(!s.chars().any(|c| c.is_control()), "{s:?}");
    for internal in ["Raw", "struct ", "Spanned", "HmdJson"] {
        prop_assert!(!s.contains(internal) || input.contains(internal), "{s}");
    }
    Ok(())
}

/// A number as TOML or JSON text: ordinary, huge, tiny, special, integer, malformed.
fn number(json: bool) -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (-3.0f64..3.0).prop_map(|x| format!("{x:?}")),
        2 => any::<f64>().prop_filter("finite", |x| x.is_finite()).prop_map(|x| format!("{x:e}")),
        1 => prop::sample::select(vec![
            "0", "-0.0", "1", "-1", "1e300", "-1e300", "1e100", "1.0000001e100", "1e-320",
            "1e400", "nan", "inf", "-inf", "+inf", "NaN", "0x10", "1_000", "9223372036854775808",
            "\"1\"", "true", "[]", "{}", "null", "",
        ])
        .prop_map(move |s| if json && s == "nan" { "NaN".to_string() } else { s.to_string() }),
    ]
}

fn numbers(json: bool, len: std::ops::Range<usize>) -> impl Strategy<Value = String> {
    prop::collection::vec(number(json), len).prop_map(|v| format!("[{}]", v.join(", ")))
}

/// A string value with awkward characters.
fn string() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-z_]{0,8}".prop_map(|s| format!("\"{s}\"")),
        "[\\x00-\\x1f\\u{7f}-\\u{9f}\"\\\\a-z\u{1F600}]{0,6}".prop_map(|s| format!("{s:?}")),
        Just("\"mm\"".to_string()),
        Just("\"m\"".to_string()),
    ]
}

/// A TOML value of any kind the formats use.
fn toml_value() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => numbers(false, 0..5),
        2 => number(false),
        1 => string(),
        1 => prop::collection::vec(numbers(false, 0..4), 0..8)
            .prop_map(|v| format!("[{}]", v.join(", "))),
        1 => Just("{ x = 1 }".to_string()),
    ]
}

fn table(keys: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop::collection::vec(
        (prop::sample::select(keys.to_vec()), toml_value()),
        0..keys.len() + 2,
    )
    .prop_map(|kv| {
        kv.into_iter()
            .map(|(k, v)| format!("{k} = {v}\n"))
            .collect::<String>()
    })
}

/// Cuts the text at a random character, or inserts a random character, or leaves it.
fn mutate(text: String, how: (u8, usize, char)) -> String {
    let (kind, at, c) = how;
    let n = text.chars().count().max(1);
    let at = at % n;
    match kind % 4 {
        0 => text.chars().take(at).collect(),
        1 => {
            let mut v: Vec<char> = text.chars().collect();
            v.insert(at.min(v.len()), c);
            v.into_iter().collect()
        }
        _ => text,
    }
}

fn edit() -> impl Strategy<Value = (u8, usize, char)> {
    (any::<u8>(), any::<usize>(), any::<char>())
}

const JOINT_KEYS: &[&str] = &["direction", "moment", "point", "axis"];
const OPW_KEYS: &[&str] = &[
    "unit",
    "a1",
    "a2",
    "b",
    "c1",
    "c2",
    "c3",
    "c4",
    "offsets",
    "sign_corrections",
];
const LIMIT_KEYS: &[&str] = &["position", "velocity", "acceleration", "jerk"];

fn robot_text() -> impl Strategy<Value = String> {
    (
        prop::option::of(string()),
        prop::collection::vec(table(JOINT_KEYS), 0..5),
        prop::option::of(table(OPW_KEYS)),
        prop::option::of(table(LIMIT_KEYS)),
        edit(),
    )
        .prop_map(|(name, joints, opw, limits, how)| {
            let mut s = String::new();
            if let Some(n) = name {
                s.push_str(&format!("name = {n}\n"));
            }
            for j in joints {
                s.push_str(&format!("[[joint]]\n{j}"));
            }
            if let Some(o) = opw {
                s.push_str(&format!("[opw]\n{o}"));
            }
            if let Some(l) = limits {
                s.push_str(&format!("[limits]\n{l}"));
            }
            mutate(s, how)
        })
}

/// A well-formed 3C robot: valid more often than random tables are.
fn arm_text() -> impl Strategy<Value = String> {
    (
        prop::collection::vec(
            (numbers(false, 3..4), numbers(false, 3..4), any::<bool>()),
            3,
        ),
        edit(),
    )
        .prop_map(|(joints, how)| {
            let mut s = String::from("name = \"f\"\n");
            for (d, m, point) in joints {
                let key = if point { "point" } else { "moment" };
                s.push_str(&format!("[[joint]]\ndirection = {d}\n{key} = {m}\n"));
            }
            mutate(s, how)
        })
}

#[test]
fn fuzz_robot_files() {
    let target = crate::common::paper_target();
    let state = HyperState::<4>::from_tensor(target).unwrap();
    runner()
        .run(&prop_oneof![robot_text(), arm_text()], |text| {
            match RobotFile::from_toml_str(&text, NAME) {
                Err(e) => check_error(&e, &text)?,
                Ok(RobotFile::Chain3C(r)) => {
                    let chain = r.chain().expect("a loaded robot has a valid chain");
                    let _ = chain.inverse(&state);
                }
                Ok(RobotFile::Opw(r)) => {
                    let arm = r.arm().expect("a loaded OPW robot has an arm");
                    let _ = arm.inverse(&state);
                }
            }
            Ok(())
        })
        .unwrap();
}

fn json_hmd() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (0usize..5).prop_flat_map(|n| (numbers(true, n..n + 1), numbers(true, n..n + 1)))
            .prop_map(|(re, du)| format!("{{\"re\": {re}, \"du\": {du}}}")),
        1 => (numbers(true, 0..4), numbers(true, 0..4))
            .prop_map(|(re, du)| format!("{{\"re\": {re}, \"du\": {du}, \"x\": 1}}")),
        1 => number(true),
    ]
}

fn target_text() -> impl Strategy<Value = String> {
    let tensor =
        prop::collection::vec(prop::collection::vec(json_hmd(), 0..5), 0..5).prop_map(|rows| {
            let rows: Vec<String> = rows
                .into_iter()
                .map(|r| format!("[{}]", r.join(", ")))
                .collect();
            format!("\"target\": [{}]", rows.join(", "))
        });
    let poses = prop::collection::vec(prop::collection::vec(numbers(true, 3..6), 3..6), 0..13)
        .prop_map(|g| {
            let g: Vec<String> = g
                .into_iter()
                .map(|m| format!("[{}]", m.join(", ")))
                .collect();
            format!("\"pose_derivatives\": [{}]", g.join(", "))
        });
    (
        prop::collection::vec(
            prop_oneof![
                3 => tensor,
                2 => poses,
                1 => number(true).prop_map(|n| format!("\"order\": {n}")),
                1 => string().prop_map(|s| format!("\"target\": {s}")),
            ],
            0..3,
        ),
        edit(),
    )
        .prop_map(|(fields, how)| mutate(format!("{{{}}}", fields.join(", ")), how))
}

/// A target as identity rotation with random translation derivatives: often valid.
fn pose_target_text() -> impl Strategy<Value = String> {
    (prop::collection::vec(numbers(true, 3..4), 1..5), edit()).prop_map(|(ts, how)| {
        let mats: Vec<String> = ts
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let t = t.trim_matches(|c| c == '[' || c == ']');
                let p: Vec<&str> = t.split(", ").collect();
                let one = if k == 0 { "1" } else { "0" };
                format!(
                    "[[{one}, 0, 0, {}], [0, {one}, 0, {}], [0, 0, {one}, {}], [0, 0, 0, {one}]]",
                    p[0], p[1], p[2]
                )
            })
            .collect();
        mutate(
            format!("{{\"pose_derivatives\": [{}]}}", mats.join(", ")),
            how,
        )
    })
}

fn solve_target(t: &TargetFile, chain: &Chain3C<f64>) -> Result<(), TestCaseError> {
    macro_rules! at {
        ($k:literal) => {
            match t.hyper_state::<$k>() {
                // Quotes nothing of the input: checked strictly.
                Err(e) => check_error(&e, "")?,
                Ok(s) => {
                    let _ = chain.inverse(&s);
                }
            }
        };
    }
    match t.order {
        0 => at!(1),
        1 => at!(2),
        2 => at!(3),
        3 => at!(4),
        4 => at!(5),
        _ => at!(11),
    }
    Ok(())
}

#[test]
fn fuzz_target_files() {
    let chain = crate::common::paper_chain();
    runner()
        .run(&prop_oneof![target_text(), pose_target_text()], |text| {
            match TargetFile::from_json_str(&text, NAME) {
                Err(e) => check_error(&e, &text)?,
                Ok(t) => solve_target(&t, &chain)?,
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn fuzz_joints_files() {
    let chain = crate::common::paper_chain();
    let text = (
        prop::collection::vec(json_hmd(), 0..8),
        prop::option::of(number(true)),
        edit(),
    )
        .prop_map(|(j, order, how)| {
            let order = order
                .map(|o| format!(", \"order\": {o}"))
                .unwrap_or_default();
            mutate(format!("{{\"joints\": [{}]{order}}}", j.join(", ")), how)
        });
    runner()
        .run(&text, |text| {
            match JointsFile::from_json_str(&text, NAME) {
                Err(e) => check_error(&e, &text)?,
                Ok(j) => match j.order {
                    0 => match j.hmd::<1>() {
                        Err(e) => check_error(&e, &text)?,
                        Ok(q) => {
                            let _ = chain.forward(&q);
                        }
                    },
                    3 => match j.hmd::<4>() {
                        Err(e) => check_error(&e, &text)?,
                        Ok(q) => {
                            let _ = chain.forward(&q);
                        }
                    },
                    _ => {}
                },
            }
            Ok(())
        })
        .unwrap();
}

const START_KEYS: &[&str] = &["joints", "position", "rotation", "axis_angle"];
const SCREW_KEYS: &[&str] = &["direction", "moment", "point", "angle", "distance"];

#[test]
fn fuzz_path_files() {
    let chain = crate::common::paper_chain();
    let text = (
        prop::option::of(number(false)),
        prop::option::of(prop_oneof![
            string(),
            prop::sample::select(vec!["\"linear\"", "\"septic\"", "\"minimum_jerk\""])
                .prop_map(String::from)
        ]),
        prop::option::of(table(START_KEYS)),
        prop::collection::vec(table(SCREW_KEYS), 0..4),
        edit(),
    )
        .prop_map(|(duration, law, start, screws, how)| {
            let mut s = String::new();
            if let Some(d) = duration {
                s.push_str(&format!("duration = {d}\n"));
            }
            if let Some(l) = law {
                s.push_str(&format!("time_law = {l}\n"));
            }
            if let Some(st) = start {
                s.push_str(&format!("[start]\n{st}"));
            }
            for sc in screws {
                s.push_str(&format!("[[screw]]\n{sc}"));
            }
            mutate(s, how)
        });
    runner()
        .run(&text, |text| {
            match PathSpec::from_toml_str(&text, NAME) {
                Err(e) => check_error(&e, &text)?,
                Ok(p) => {
                    for t in [0.0, 0.5 * p.duration, p.duration] {
                        let _ = p.hyper_state::<4>(&chain, t);
                    }
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn fuzz_urdf_import() {
    let kr6 =
        std::fs::read_to_string(crate::common::root().join("examples/kuka_kr6_r700_sixx.urdf"))
            .unwrap();
    // Random values in the attributes of the real file's joints, or random structure.
    let attrs = ["xyz=\"", "rpy=\"", "lower=\"", "upper=\"", "velocity=\""];
    let text = prop_oneof![
        3 => (prop::collection::vec((0usize..5, 0usize..40, "[-+0-9.e naif]{0,12}"), 1..4), edit())
            .prop_map(move |(edits, how)| {
                let mut s = kr6.clone();
                for (a, nth, value) in edits {
                    let key = attrs[a];
                    if let Some((i, _)) = s.match_indices(key).nth(nth) {
                        let start = i + key.len();
                        if let Some(end) = s[start..].find('"') {
                            s.replace_range(start..start + end, &value);
                        }
                    }
                }
                if how.0 % 8 == 0 { mutate(s, how) } else { s }
            }),
        1 => (prop::collection::vec(("[a-z]{1,3}", "[a-z]{1,3}", "[a-z]{1,3}",
                prop::sample::select(vec!["revolute", "fixed", "continuous", "prismatic", "x"])), 0..9), edit())
            .prop_map(|(joints, how)| {
                let mut s = String::from("<robot name=\"r\">\n");
                let mut links = std::collections::BTreeSet::new();
                for (name, parent, child, kind) in &joints {
                    links.insert(parent.clone());
                    links.insert(child.clone());
                    s.push_str(&format!(
                        "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/>\
                         <child link=\"{child}\"/><axis xyz=\"0 0 1\"/>\
                         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n"
                    ));
                }
                for l in links {
                    s.push_str(&format!("<link name=\"{l}\"/>\n"));
                }
                s.push_str("</robot>\n");
                mutate(s, how)
            }),
    ];
    runner()
        .run(&text, |text| {
            if let Err(e) = import_urdf(&text, NAME, None, None) {
                check_error(&e, &text)?;
            }
            Ok(())
        })
        .unwrap();
}

/// The input a CI run drew (2026-12-20): a mutated key that contains `Raw`, which the error
/// quotes. The check must accept it, and still refuse `Raw` that the input lacks.
#[test]
fn an_error_may_quote_the_users_key() {
    let text = "time_lRaw = \"a\"\n";
    let e = PathSpec::from_toml_str(text, NAME).expect_err("an unknown key");
    assert!(e.to_string().contains("time_lRaw"), "{e}");
    check_error(&e, text).expect("the key is the user's own");
    assert!(check_error(&e, "time_law = \"a\"\n").is_err());
}
