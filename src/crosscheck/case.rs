//! A cross-check case file (`fixtures/cases/<name>.toml`), as the Rust side
//! reads it. `Case::load` checks it as strictly as
//! `scripts/crosscheck/bondlab_xc/caseio.py` (the generators' validator) does, in
//! `validate.rs`: a malformed case is refused with the file and the key
//! named, never with a panic in a scene builder.
//!
//! The case format's defaults are caseio.py's alone: it writes them to
//! `scripts/crosscheck/case_defaults.json`, and [`Case::load`] fills every
//! key a case leaves out from that file, so the scene builders read each
//! value as given or resolved and hold no default of their own
//! (`tests/case_defaults.rs` proves the file is what caseio.py says).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The case format's defaults, as `caseio.py --write-defaults` writes them.
const DEFAULTS_JSON: &str = include_str!("../../scripts/crosscheck/case_defaults.json");

/// The parsed [`DEFAULTS_JSON`].
pub fn defaults() -> &'static serde_json::Value {
    static PARSED: OnceLock<serde_json::Value> = OnceLock::new();
    PARSED.get_or_init(|| serde_json::from_str(DEFAULTS_JSON).expect("case_defaults.json is written by caseio.py"))
}

/// A default as TOML (`None` for JSON's null: an optional key with no
/// value).
fn toml_value(v: &serde_json::Value) -> Option<toml::Value> {
    use serde_json::Value as J;
    Some(match v {
        J::Null => return None,
        J::Bool(b) => toml::Value::Boolean(*b),
        J::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64()?),
        },
        J::String(s) => toml::Value::String(s.clone()),
        J::Array(a) => toml::Value::Array(a.iter().filter_map(toml_value).collect()),
        J::Object(o) => toml::Value::Table(
            o.iter()
                .filter_map(|(k, v)| Some((k.clone(), toml_value(v)?)))
                .collect(),
        ),
    })
}

/// Fills the keys `table` leaves out from `defaults` (a JSON object).
fn fill(table: &mut toml::Value, defaults: &serde_json::Value) {
    let (Some(t), Some(d)) = (table.as_table_mut(), defaults.as_object()) else {
        return;
    };
    for (k, v) in d {
        if !t.contains_key(k)
            && let Some(v) = toml_value(v)
        {
            t.insert(k.clone(), v);
        }
    }
}

/// The case `doc` with every default of the case format filled in, for law
/// family `law`: `[simulation]`, each `[[particle]]` and `[[phase]]`,
/// `[output]` and `[law]`. A missing required table stays missing (the
/// reader names it).
pub fn resolve(doc: &mut toml::Value, law: &str) {
    let d = defaults();
    if let Some(t) = doc.as_table_mut()
        && !t.contains_key("output")
    {
        t.insert("output".into(), toml::Value::Table(toml::Table::new()));
    }
    for table in ["simulation", "output"] {
        if let Some(t) = doc.get_mut(table) {
            fill(t, &d[table]);
        }
    }
    if let Some(t) = doc.get_mut("law") {
        fill(t, &d["law"][law]);
    }
    for array in ["particle", "phase"] {
        if let Some(items) = doc.get_mut(array).and_then(|a| a.as_array_mut()) {
            for item in items {
                fill(item, &d[array]);
            }
        }
    }
}

/// A parsed case file.
#[derive(Clone, Debug)]
pub struct Case {
    /// File stem: the name the references are stored under.
    pub name: String,
    /// Where it was read from.
    pub path: PathBuf,
    /// `[case].law`: the law family (`liggghts_hooke`, `yade_frict`, ...).
    pub law: String,
    /// `[case].peers`.
    pub peers: Vec<String>,
    /// The whole document, for the family's scene builder.
    pub doc: toml::Value,
}

/// Reads one key of a case, naming it (and the file) when it is missing or
/// of the wrong kind.
pub(crate) struct Reader<'a> {
    pub(crate) case: &'a Case,
}

impl Case {
    /// Reads `path`.
    pub fn load(path: &Path) -> Result<Case, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let doc: toml::Value = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or_else(|| format!("{}: not a case file name", path.display()))?
            .to_string();
        let mut case = Case {
            name,
            path: path.to_path_buf(),
            law: String::new(),
            peers: Vec::new(),
            doc,
        };
        let r = Reader { case: &case };
        let law = r.str_at(&["case", "law"])?.to_string();
        let peers = r
            .array_at(&["case", "peers"])?
            .iter()
            .map(|p| {
                p.as_str()
                    .map(str::to_string)
                    .ok_or_else(|| r.bad("case.peers", "a list of names"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        case.law = law;
        case.peers = peers;
        // The checks read the case as written (a default filled in would
        // look like a key given where the format forbids it).
        super::validate::check(&case)?;
        resolve(&mut case.doc, &case.law);
        Ok(case)
    }

    /// `fixtures/cases/<name>.toml` under `root`.
    pub fn find(root: &Path, name: &str) -> Result<Case, String> {
        Case::load(&root.join("fixtures/cases").join(format!("{name}.toml")))
    }

    /// Every case file under `root/fixtures/cases`, by name.
    pub fn all(root: &Path) -> Result<Vec<Case>, String> {
        let dir = root.join("fixtures/cases");
        let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(|e| format!("{}: {e}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        paths.sort();
        paths.iter().map(|p| Case::load(p)).collect()
    }

    /// Number of `[[particle]]` tables (0 if the case has none).
    pub fn particle_count(&self) -> usize {
        self.doc.get("particle").and_then(|p| p.as_array()).map_or(0, Vec::len)
    }

    pub(crate) fn reader(&self) -> Reader<'_> {
        Reader { case: self }
    }
}

impl<'a> Reader<'a> {
    pub(crate) fn bad(&self, key: &str, want: &str) -> String {
        format!("{}: `{key}` must be {want}", self.case.path.display())
    }

    /// The value at a path of keys, if present.
    pub(crate) fn get(&self, keys: &[&str]) -> Option<&'a toml::Value> {
        let mut v = &self.case.doc;
        for k in keys {
            v = v.get(k)?;
        }
        Some(v)
    }

    fn required(&self, keys: &[&str]) -> Result<&'a toml::Value, String> {
        self.get(keys)
            .ok_or_else(|| format!("{}: `{}` is required", self.case.path.display(), keys.join(".")))
    }

    pub(crate) fn str_at(&self, keys: &[&str]) -> Result<&'a str, String> {
        self.required(keys)?
            .as_str()
            .ok_or_else(|| self.bad(&keys.join("."), "a string"))
    }

    pub(crate) fn array_at(&self, keys: &[&str]) -> Result<&'a Vec<toml::Value>, String> {
        self.required(keys)?
            .as_array()
            .ok_or_else(|| self.bad(&keys.join("."), "an array"))
    }

    pub(crate) fn num_at(&self, keys: &[&str]) -> Result<f64, String> {
        number(self.required(keys)?).ok_or_else(|| self.bad(&keys.join("."), "a number"))
    }

    pub(crate) fn int_at(&self, keys: &[&str]) -> Result<i64, String> {
        self.required(keys)?
            .as_integer()
            .ok_or_else(|| self.bad(&keys.join("."), "an integer"))
    }

    pub(crate) fn bool_at(&self, keys: &[&str]) -> Result<bool, String> {
        self.required(keys)?
            .as_bool()
            .ok_or_else(|| self.bad(&keys.join("."), "true or false"))
    }

    pub(crate) fn vec3_at(&self, keys: &[&str]) -> Result<[f64; 3], String> {
        self.vec3(&keys.join("."), self.required(keys)?)
    }

    /// An optional number, `None` when absent.
    pub(crate) fn opt_str(&self, keys: &[&str]) -> Result<Option<&'a str>, String> {
        match self.get(keys) {
            None => Ok(None),
            Some(v) => v
                .as_str()
                .map(Some)
                .ok_or_else(|| self.bad(&keys.join("."), "a string")),
        }
    }

    pub(crate) fn opt_num(&self, keys: &[&str]) -> Result<Option<f64>, String> {
        match self.get(keys) {
            None => Ok(None),
            Some(v) => number(v).map(Some).ok_or_else(|| self.bad(&keys.join("."), "a number")),
        }
    }

    pub(crate) fn vec3(&self, key: &str, v: &toml::Value) -> Result<[f64; 3], String> {
        let a = v.as_array().filter(|a| a.len() == 3);
        let a = a.ok_or_else(|| self.bad(key, "a 3-vector"))?;
        let mut out = [0.0; 3];
        for (o, x) in out.iter_mut().zip(a) {
            *o = number(x).ok_or_else(|| self.bad(key, "a 3-vector of numbers"))?;
        }
        Ok(out)
    }

    /// The `[[particle]]` tables.
    pub(crate) fn particles(&self) -> Result<&'a Vec<toml::Value>, String> {
        let p = self.array_at(&["particle"])?;
        // The builders index particles 0 and 1 (a case made in memory is not
        // checked by `Case::load`).
        if p.len() < 2 {
            return Err(self.bad("particle", "at least two [[particle]] tables"));
        }
        Ok(p)
    }

    /// The `[[phase]]` tables.
    pub(crate) fn phases(&self) -> Result<&'a Vec<toml::Value>, String> {
        let p = self.array_at(&["phase"])?;
        // The builders read phase 0's velocities.
        if p.is_empty() {
            return Err(self.bad("phase", "at least one [[phase]] table"));
        }
        Ok(p)
    }

    /// Steps of phase `k`.
    pub(crate) fn phase_steps(&self, k: usize, phase: &toml::Value) -> Result<u64, String> {
        phase
            .get("steps")
            .and_then(|s| s.as_integer())
            .filter(|&s| s > 0)
            .map(|s| s as u64)
            .ok_or_else(|| self.bad(&format!("phase[{k}].steps"), "a positive integer"))
    }

    /// Total steps over all phases.
    pub(crate) fn total_steps(&self) -> Result<u64, String> {
        let mut n = 0;
        for (k, ph) in self.phases()?.iter().enumerate() {
            n += self.phase_steps(k, ph)?;
        }
        Ok(n)
    }

    /// `[output].every`.
    pub(crate) fn every(&self) -> Result<u64, String> {
        self.required(&["output", "every"])?
            .as_integer()
            .filter(|&e| e > 0)
            .map(|e| e as u64)
            .ok_or_else(|| self.bad("output.every", "a positive integer"))
    }

    /// Whether phase `k` continues the peer's previous `run` rather than
    /// starting one.
    pub(crate) fn continues_run(&self, k: usize, phase: &toml::Value) -> Result<bool, String> {
        phase
            .get("continue_run")
            .and_then(|c| c.as_bool())
            .ok_or_else(|| self.bad(&format!("phase[{k}].continue_run"), "true or false"))
    }

    /// `[output].pairs = "none"`: the reference lists no pair rows (a
    /// specimen-scale case), so pairs are not compared.
    pub(crate) fn records_no_pairs(&self) -> bool {
        self.get(&["output", "pairs"]).and_then(|v| v.as_str()) == Some("none")
    }

    /// `[output].curve`: the particles whose summed force the reference
    /// records at every step (`<case>.curve.csv`), if any.
    pub(crate) fn curve_ids(&self) -> Result<Option<Vec<usize>>, String> {
        match self.get(&["output", "curve"]) {
            None => Ok(None),
            Some(v) => v
                .as_array()
                .and_then(|a| {
                    a.iter()
                        .map(|x| x.as_integer().filter(|&i| i >= 0).map(|i| i as usize))
                        .collect::<Option<Vec<_>>>()
                })
                .map(Some)
                .ok_or_else(|| self.bad("output.curve", "a list of particle ids")),
        }
    }

    /// Whether particle `i` is integrated by the peer (`motion = "free"`)
    /// rather than driven by the phases.
    pub(crate) fn is_free(&self, p: &toml::Value) -> bool {
        p.get("motion").and_then(|m| m.as_str()) == Some("free")
    }

    /// Whether particle table `p` is `motion = "frozen"`: its own velocity
    /// and spin, seen by the laws, and no motion (a LIGGGHTS atom in no
    /// integrating fix).
    pub(crate) fn is_frozen(&self, p: &toml::Value) -> bool {
        p.get("motion").and_then(|m| m.as_str()) == Some("frozen")
    }

    /// The velocity or spin a phase prescribes for particle `i` (the case
    /// format's `phase_unnamed_particle` when it names none).
    pub(crate) fn phase_vector(
        &self,
        k: usize,
        phase: &toml::Value,
        table: &str,
        i: usize,
    ) -> Result<[f64; 3], String> {
        match phase.get(table).and_then(|t| t.get(i.to_string())) {
            None => toml_value(&defaults()["phase_unnamed_particle"])
                .ok_or_else(|| self.bad("phase_unnamed_particle", "in case_defaults.json"))
                .and_then(|v| self.vec3("phase_unnamed_particle", &v)),
            Some(v) => self.vec3(&format!("phase[{k}].{table}.{i}"), v),
        }
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}
