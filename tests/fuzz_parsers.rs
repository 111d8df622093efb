//! A mutation fuzzer over the two parsers a user feeds: the scene reader
//! (`Scene::parse` and `Scene::build_with`, as `bondlab check` runs them)
//! and the cross-check case reader (`Case::load` and the scene builders of
//! `bondlab crosscheck`). The fixtures are mutated by proptest-generated
//! edits (numbers replaced by extreme or absurd values, items added to
//! lists, lines dropped, duplicated or swapped, the text cut) and each
//! mutant must be accepted or refused with a message: never a panic.
//!
//! Bounded in time: `BONDLAB_FUZZ_SECS` seconds per parser (default 30, so
//! the two take about a minute of `cargo test`); `BONDLAB_FUZZ_SEED` picks
//! another sequence. A mutant that takes more than `BONDLAB_FUZZ_SLOW_SECS`
//! (20 s) counts as a hang. A crash is written to `target/fuzz-crashes/` and
//! belongs, once fixed, in `fixtures/fuzz/` (`scene_*.toml` or
//! `case_<case name>.toml`), which [`the_crashes_found_stay_fixed`] replays.

use bondlab::crosscheck::{self, Case};
use bondlab::scene::{BuildOptions, Limits, Scene};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tomls(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// Values a number is replaced with.
const VALUES: &[&str] = &[
    "0",
    "-0.0",
    "-1",
    "1",
    "5e-324",
    "1e-308",
    "1e308",
    "-1e308",
    "1e300",
    "nan",
    "inf",
    "-inf",
    "18446744073709551615",
    "-9223372036854775808",
    "4294967296",
    "1e20",
    "0.5",
    "\"junk\"",
    "[]",
    "{}",
    "[1, 2, 3, 4]",
    "true",
];

/// One edit of a TOML text.
#[derive(Clone, Debug)]
enum Mutation {
    /// The k-th number (mod their count) becomes VALUES[v].
    Number(usize, usize),
    /// The k-th list gets an extra item VALUES[v].
    ExtraItem(usize, usize),
    /// Line k is removed.
    DropLine(usize),
    /// Line k is repeated.
    DuplicateLine(usize),
    /// Lines k and j change places.
    Swap(usize, usize),
    /// The text is cut at a fraction (in thousandths) of its length.
    Cut(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let n = VALUES.len();
    prop_oneof![
        4 => (any::<usize>(), 0..n).prop_map(|(k, v)| Mutation::Number(k, v)),
        2 => (any::<usize>(), 0..n).prop_map(|(k, v)| Mutation::ExtraItem(k, v)),
        1 => any::<usize>().prop_map(Mutation::DropLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(k, j)| Mutation::Swap(k, j)),
        1 => (0usize..1000).prop_map(Mutation::Cut),
    ]
}

/// Byte ranges of the numbers in `text` (outside comments).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut in_comment = false;
    while i < b.len() {
        let c = b[i];
        if c == b'#' {
            in_comment = true;
        } else if c == b'\n' {
            in_comment = false;
        }
        let starts = !in_comment
            && (c.is_ascii_digit() || (c == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.'));
        if starts {
            let s = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'.' | b'-' | b'+' | b'_')) {
                i += 1;
            }
            out.push((s, i));
            continue;
        }
        i += 1;
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    match *m {
        Mutation::Number(k, v) => {
            let ns = numbers(text);
            if ns.is_empty() {
                return text.to_string();
            }
            let (s, e) = ns[k % ns.len()];
            format!("{}{}{}", &text[..s], VALUES[v], &text[e..])
        }
        Mutation::ExtraItem(k, v) => {
            let closes: Vec<usize> = text.match_indices(']').map(|(i, _)| i).collect();
            if closes.is_empty() {
                return text.to_string();
            }
            let at = closes[k % closes.len()];
            format!("{}, {}{}", &text[..at], VALUES[v], &text[at..])
        }
        Mutation::DropLine(k) | Mutation::DuplicateLine(k) => {
            let mut lines: Vec<&str> = text.lines().collect();
            if lines.is_empty() {
                return String::new();
            }
            let k = k % lines.len();
            if matches!(m, Mutation::DropLine(_)) {
                lines.remove(k);
            } else {
                lines.insert(k, lines[k]);
            }
            lines.join("\n")
        }
        Mutation::Swap(k, j) => {
            let mut lines: Vec<&str> = text.lines().collect();
            if lines.is_empty() {
                return String::new();
            }
            let n = lines.len();
            lines.swap(k % n, j % n);
            lines.join("\n")
        }
        Mutation::Cut(f) => {
            let mut at = text.len() * f / 1000;
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            text[..at].to_string()
        }
    }
}

/// A budget that keeps each mutant's build small and quick.
fn options() -> BuildOptions {
    BuildOptions {
        force_time_step: false,
        limits: Limits {
            max_memory: 64 << 20,
            max_steps: 100_000_000,
        },
    }
}

/// What `bondlab check` does with a scene text. Errors are fine.
fn scene_target(text: &str) {
    if let Ok(s) = Scene::parse(text) {
        let _ = s.build_with(&options());
    }
}

/// What `bondlab crosscheck` does with a case text up to the run: load,
/// build the mirroring scene, check it.
fn case_target(name: &str, text: &str, dir: &Path) {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    if let Ok(case) = Case::load(&path) {
        for peer in case.peers.clone() {
            if let Ok(r) = crosscheck::scene_for(&case, &peer) {
                let _ = r.scene.build_with(&options());
            }
        }
    }
}

fn budget() -> Duration {
    let secs = std::env::var("BONDLAB_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30.0);
    Duration::from_secs_f64(secs)
}

/// A mutant that takes longer than this (`BONDLAB_FUZZ_SLOW_SECS`, default
/// 20 s) is a hang.
fn slow() -> Duration {
    let secs = std::env::var("BONDLAB_FUZZ_SLOW_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20.0);
    Duration::from_secs_f64(secs)
}

/// The first mutant run (`BONDLAB_FUZZ_SKIP_TO`, default 1): the ones
/// before it are generated, not run, to reproduce one of a long sequence.
fn skip_to() -> u64 {
    std::env::var("BONDLAB_FUZZ_SKIP_TO")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

/// Saves a mutant that crashed or hung into `target/fuzz-crashes/`.
fn save(kind: &str, name: &str, n: u64, text: &str) -> PathBuf {
    let dir = root().join("target/fuzz-crashes");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{kind}_{name}_{n}.toml"));
    std::fs::write(&file, text).unwrap();
    file
}

fn runner() -> TestRunner {
    let seed: u64 = std::env::var("BONDLAB_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
}

/// Mutates the `seeds` (name, text) for the time budget, calling `target`
/// on each mutant; returns the number tried. A panic saves the mutant and
/// fails the test.
fn fuzz(kind: &str, seeds: &[(String, String)], target: impl Fn(&str, &str)) -> u64 {
    let strategy = (0..seeds.len(), proptest::collection::vec(mutation(), 1..4));
    let mut runner = runner();
    let start = Instant::now();
    let mut tried = 0;
    let quiet = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    while start.elapsed() < budget() {
        let (k, edits) = strategy.new_tree(&mut runner).unwrap().current();
        let (name, seed) = &seeds[k];
        let text = edits.iter().fold(seed.clone(), |t, m| apply(&t, m));
        tried += 1;
        if tried < skip_to() {
            continue;
        }
        let one = Instant::now();
        let panicked = std::panic::catch_unwind(AssertUnwindSafe(|| target(name, &text))).is_err();
        if one.elapsed() > slow() {
            std::panic::set_hook(quiet);
            let file = save(kind, name, tried, &text);
            panic!(
                "{kind} parser took {:.0} s on a mutant of {name} ({edits:?}), saved as {}",
                one.elapsed().as_secs_f64(),
                file.display()
            );
        }
        if panicked {
            std::panic::set_hook(quiet);
            let file = save(kind, name, tried, &text);
            panic!(
                "{kind} parser panicked on a mutant of {name} ({edits:?}), saved as {}",
                file.display()
            );
        }
    }
    std::panic::set_hook(quiet);
    eprintln!(
        "{kind}: {tried} mutants in {:.0} s, no panic",
        start.elapsed().as_secs_f64()
    );
    tried
}

fn seeds(paths: &[PathBuf]) -> Vec<(String, String)> {
    paths
        .iter()
        .map(|p| {
            (
                p.file_stem().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(p).unwrap(),
            )
        })
        .collect()
}

#[test]
fn mutated_scenes_never_panic_the_scene_reader() {
    let mut paths = tomls(&root().join("fixtures"));
    paths.extend(tomls(&root().join("fixtures/lab")));
    let tried = fuzz("scene", &seeds(&paths), |_, t| scene_target(t));
    assert!(tried > 0);
}

#[test]
fn mutated_cases_never_panic_the_case_reader() {
    let dir = tempfile::tempdir().unwrap();
    let tried = fuzz("case", &seeds(&tomls(&root().join("fixtures/cases"))), |n, t| {
        case_target(n, t, dir.path())
    });
    assert!(tried > 0);
}

/// Every input that ever crashed a parser (`fixtures/fuzz/`) is now
/// accepted or refused without a panic.
#[test]
fn the_crashes_found_stay_fixed() {
    let dir = tempfile::tempdir().unwrap();
    let found = tomls(&root().join("fixtures/fuzz"));
    assert!(!found.is_empty());
    for p in found {
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(&p).unwrap();
        match name.strip_prefix("case_") {
            Some(case) => case_target(case, &text, dir.path()),
            None => scene_target(&text),
        }
    }
}
