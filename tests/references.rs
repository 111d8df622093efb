//! The committed peer references (`reference/<peer>/`) stay in step with
//! their case descriptions (`fixtures/cases/`) and with bondlab's output
//! schema: a case edited without regenerating its references, a reference
//! made by uncommitted generator code, or a file in the wrong schema fails
//! here, before any comparison is believed.

use sha2::{Digest, Sha256};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const CONTACT_COLUMNS: &str = "step,time,id_a,id_b,state,fx,fy,fz,mx,my,mz,fn,fs,mt,mb,overlap";
const PARTICLE_COLUMNS: &str = "step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn provenance_files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for peer in std::fs::read_dir(root().join("reference")).unwrap() {
        let peer = peer.unwrap().path();
        if !peer.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&peer).unwrap() {
            let f = f.unwrap().path();
            if f.to_string_lossy().ends_with(".provenance.json") {
                out.push(f);
            }
        }
    }
    out.sort();
    out
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn sha256_hex(path: &Path) -> String {
    let digest = Sha256::digest(std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())));
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// The peers a case file lists (`peers = [...]` under `[case]`).
fn listed_peers(case: &Path) -> Vec<String> {
    let value: toml::Value = toml::from_str(&std::fs::read_to_string(case).unwrap()).unwrap();
    value["case"]["peers"]
        .as_array()
        .unwrap_or_else(|| panic!("{}: no [case] peers", case.display()))
        .iter()
        .map(|p| p.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn every_reference_was_made_from_its_case_file_as_committed() {
    let files = provenance_files();
    // 59 cases, one peer each, when this test was written.
    assert!(files.len() >= 59, "only {} references", files.len());
    for p in files {
        let prov = json(&p);
        let case = root().join(prov["case_file"].as_str().unwrap());
        assert_eq!(
            prov["case_sha256"].as_str().unwrap(),
            sha256_hex(&case),
            "{}: the case file changed since the reference was made; run scripts/crosscheck/regenerate.sh",
            p.display()
        );
        assert_eq!(
            prov["generator"]["uncommitted_changes"],
            serde_json::Value::Bool(false),
            "{}: made by uncommitted generator code",
            p.display()
        );
        let peer = p.parent().unwrap().file_name().unwrap().to_str().unwrap();
        assert_eq!(prov["peer"].as_str().unwrap(), peer, "{}", p.display());
        assert!(prov["peer_version"].as_str().is_some_and(|v| !v.is_empty()));
    }
}

#[test]
fn every_case_has_a_reference_for_each_peer_it_lists_and_nothing_else() {
    let mut expected = BTreeSet::new();
    for f in std::fs::read_dir(root().join("fixtures/cases")).unwrap() {
        let f = f.unwrap().path();
        if f.extension().is_some_and(|e| e == "toml") {
            let name = f.file_stem().unwrap().to_str().unwrap().to_string();
            for peer in listed_peers(&f) {
                expected.insert((peer, name.clone()));
            }
        }
    }
    let found: BTreeSet<(String, String)> = provenance_files()
        .iter()
        .map(|p| {
            let peer = p.parent().unwrap().file_name().unwrap().to_str().unwrap().to_string();
            let name = p
                .file_name()
                .unwrap()
                .to_str()
                .unwrap()
                .trim_end_matches(".provenance.json")
                .to_string();
            (peer, name)
        })
        .collect();
    assert_eq!(expected, found);
}

#[test]
fn every_reference_is_in_bondlabs_schema_with_finite_numbers() {
    for p in provenance_files() {
        let stem = p.to_str().unwrap().trim_end_matches(".provenance.json").to_string();
        for (suffix, columns) in [(".contacts.csv", CONTACT_COLUMNS), (".particles.csv", PARTICLE_COLUMNS)] {
            let path = PathBuf::from(format!("{stem}{suffix}"));
            let mut r = csv::Reader::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
            assert_eq!(header.join(","), columns, "{}", path.display());
            let mut rows = 0;
            for (i, row) in r.records().enumerate() {
                let row = row.unwrap();
                rows += 1;
                for (name, field) in header.iter().zip(row.iter()) {
                    if name == "state" {
                        assert!(
                            ["bonded", "broken", "contact", "none"].contains(&field),
                            "{} row {i}: state {field}",
                            path.display()
                        );
                    } else {
                        let v: f64 = field
                            .parse()
                            .unwrap_or_else(|_| panic!("{} row {i}: {name} = {field}", path.display()));
                        assert!(v.is_finite(), "{} row {i}: {name} = {v}", path.display());
                    }
                }
            }
            // A case that records no pairs (`[output] pairs = "none"`: the
            // specimen-scale cases) has a header-only contacts file.
            let name = Path::new(&stem).file_name().unwrap().to_str().unwrap();
            let case = std::fs::read_to_string(
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("fixtures/cases")
                    .join(format!("{name}.toml")),
            )
            .unwrap();
            let no_pairs = case.lines().any(|l| l.trim().replace(' ', "") == "pairs=\"none\"");
            if suffix == ".contacts.csv" && no_pairs {
                assert_eq!(rows, 0, "{}: pairs = \"none\" but rows were recorded", path.display());
            } else {
                assert!(rows > 0, "{} is empty", path.display());
            }
        }
    }
}
