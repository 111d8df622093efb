//! The case format's defaults have one source, `scripts/crosscheck/bondlab_xc/caseio.py`;
//! the Rust reader takes them from `scripts/crosscheck/case_defaults.json`,
//! which caseio.py writes. These tests run python3 (no peer) and prove that
//! the two readers agree on every default.

use bondlab::crosscheck::{Case, case_defaults};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `python3 -c code args...` in the repository and parses its output as JSON.
fn python_json(code: &str, args: &[&Path]) -> Value {
    let out = Command::new("python3")
        .current_dir(root())
        .arg("-c")
        .arg(code)
        .args(args)
        .output()
        .expect("python3 runs (the cross-check scripts need it)");
    assert!(
        out.status.success(),
        "python3 failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("python3 printed JSON")
}

#[test]
fn case_defaults_json_is_what_caseio_py_says() {
    let python = python_json(
        "import sys, json; sys.path.insert(0, 'scripts/crosscheck'); from bondlab_xc import caseio; print(caseio.defaults_json())",
        &[],
    );
    assert_eq!(
        &python,
        case_defaults(),
        "scripts/crosscheck/case_defaults.json is stale: run `python3 scripts/crosscheck/bondlab_xc/caseio.py --write-defaults`"
    );
}

/// A number as f64 (TOML integers and floats, Python ints and floats
/// compare by value), anything else as it is.
fn normalise(v: Value) -> Value {
    match v {
        Value::Number(n) => serde_json::json!(n.as_f64().unwrap()),
        Value::Array(a) => Value::Array(a.into_iter().map(normalise).collect()),
        Value::Object(o) => Value::Object(o.into_iter().map(|(k, v)| (k, normalise(v))).collect()),
        v => v,
    }
}

fn json_of(v: &toml::Value) -> Value {
    normalise(serde_json::to_value(v).unwrap())
}

/// Every committed case with every key that has a default removed (the
/// key then rests on the readers' defaults alone), read by caseio.py and by
/// the Rust reader: both resolve every removed key to the same value.
#[test]
fn both_readers_resolve_every_left_out_key_alike() {
    let defaults = case_defaults();
    let dir = tempfile::tempdir().unwrap();
    let mut stripped = Vec::new();
    let mut removed = 0;
    for case in Case::all(&root()).unwrap() {
        let mut doc: toml::Value = toml::from_str(&std::fs::read_to_string(&case.path).unwrap()).unwrap();
        let mut strip = |t: &mut toml::Value, d: &Value| {
            for (k, v) in d.as_object().unwrap() {
                if !v.is_null() && t.as_table_mut().unwrap().remove(k).is_some() {
                    removed += 1;
                }
            }
        };
        for table in ["simulation", "output"] {
            if let Some(t) = doc.get_mut(table) {
                strip(t, &defaults[table]);
            }
        }
        strip(doc.get_mut("law").unwrap(), &defaults["law"][&case.law]);
        for array in ["particle", "phase"] {
            for t in doc.get_mut(array).unwrap().as_array_mut().unwrap() {
                strip(t, &defaults[array]);
            }
        }
        let path = dir.path().join(format!("{}.toml", case.name));
        std::fs::write(&path, toml::to_string(&doc).unwrap()).unwrap();
        stripped.push(path);
    }
    assert!(
        removed > 100,
        "only {removed} keys removed: the test would prove little"
    );
    let paths: Vec<&Path> = stripped.iter().map(PathBuf::as_path).collect();
    // What caseio.py resolves: the values of every key that has a default.
    let python = python_json(
        r#"
import sys, json
sys.path.insert(0, 'scripts/crosscheck')
from bondlab_xc import caseio
d = caseio.defaults()
out = {}
for p in sys.argv[1:]:
    c = caseio.load(p)
    out[c.name] = {
        "simulation": {"gravity": c.gravity, "local_damping": c.local_damping, "damp_gravity": c.damp_gravity,
                       "drive": c.drive},
        "law": {k: c.params[k] for k, v in d["law"][c.law].items() if v is not None},
        "particle": [{k: q[k] for k in d["particle"]} for q in c.particles],
        "phase": [{"continue_run": ph["continue_run"], "stage": ph["stage"]} for ph in c.phases],
        "output": {"every": c.every, "pairs": c.output_pairs,
                   "particles": "all" if c.output_particles is None else c.output_particles},
    }
print(json.dumps(out))
"#,
        &paths,
    );
    for path in &stripped {
        let case = Case::load(path).unwrap();
        let pick = |table: &toml::Value, d: &Value| -> Value {
            Value::Object(
                d.as_object()
                    .unwrap()
                    .iter()
                    .filter(|(_, v)| !v.is_null())
                    .map(|(k, _)| {
                        let v = table
                            .get(k)
                            .unwrap_or_else(|| panic!("{}: `{k}` not filled in", case.name));
                        (k.clone(), json_of(v))
                    })
                    .collect(),
            )
        };
        let array = |name: &str, keys: &Value| -> Value {
            Value::Array(
                case.doc[name]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|t| pick(t, keys))
                    .collect(),
            )
        };
        let rust = serde_json::json!({
            "simulation": pick(&case.doc["simulation"], &defaults["simulation"]),
            "law": pick(&case.doc["law"], &defaults["law"][&case.law]),
            "particle": array("particle", &defaults["particle"]),
            "phase": array("phase", &serde_json::json!({"continue_run": false, "stage": false})),
            "output": pick(&case.doc["output"], &defaults["output"]),
        });
        assert_eq!(rust, normalise(python[&case.name].clone()), "{}", case.name);
    }
}
