//! The cross-check harness, bondlab's side: a case file of
//! `fixtures/cases/` turned into a bondlab scene that mirrors what the peer
//! computes (its integrator, its set-up, its neighbour rebuilds: named
//! scene options, never special cases in the engine), run, and compared
//! with the peer's reference, recorded step by recorded step.
//!
//! The peer side (generators, runners, conversion to bondlab's schema) is
//! `scripts/crosscheck/`; `docs/crosscheck.md` describes both, the case
//! format and the tolerances.

mod case;
mod compare;
mod lammps;
mod liggghts;
pub mod report;

pub use case::Case;
pub use compare::{FamilyError, Outcome, Sample, replay, replay_with};
pub use lammps::BpmFit;

use case::Reader;

/// A case as a bondlab scene, with what the comparison needs to know.
#[derive(Clone, Debug)]
pub struct Replay {
    /// The scene file's text (TOML).
    pub scene: String,
    /// Steps to run.
    pub steps: u64,
    /// The recording interval of the reference (every `every` steps and the
    /// last).
    pub every: u64,
    /// How far bondlab may be from this peer on this case.
    pub tolerance: Tolerance,
}

/// A relative tolerance and the reason it is that number.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    /// Largest relative error allowed (against the larger of the value and
    /// a floor of 1e-3 of the family's scale: see [`FamilyError`]).
    pub relative: f64,
    /// Why it is that number.
    pub why: &'static str,
}

/// The bondlab scene that mirrors `peer` on `case`.
pub fn scene_for(case: &Case, peer: &str) -> Result<Replay, String> {
    if !case.peers.iter().any(|p| p == peer) {
        return Err(format!(
            "{}: the case does not list the peer {peer} (peers = {:?})",
            case.path.display(),
            case.peers
        ));
    }
    match (peer, case.law.as_str()) {
        ("liggghts", "liggghts_hooke" | "liggghts_hertz") => liggghts::scene(case),
        ("lammps", "lammps_granular" | "lammps_bpm_rotational") => lammps::scene(case),
        _ => Err(format!(
            "{}: law {} in {peer} is not mirrored by bondlab yet",
            case.path.display(),
            case.law
        )),
    }
}

/// A bondlab scene in which a *native* law stands for the peer's on
/// `case`, with the parameter mapping documented in `docs/crosscheck.md`
/// (so far: `parallel_bond` for LAMMPS's `bpm/rotational`, elastic cases).
pub fn native_scene_for(case: &Case, peer: &str, fit: BpmFit) -> Result<Replay, String> {
    match (peer, case.law.as_str()) {
        ("lammps", "lammps_bpm_rotational") => lammps::scene_native(case, fit),
        _ => Err(format!(
            "{}: no native law is mapped onto {} in {peer}",
            case.path.display(),
            case.law
        )),
    }
}

/// Particles grouped into materials by density (the only per-particle
/// material property that the shared law parameters leave): the material
/// index of each particle, and the densities.
fn materials_by_density(r: &Reader) -> Result<(Vec<usize>, Vec<f64>), String> {
    let mut densities: Vec<f64> = Vec::new();
    let mut of = Vec::new();
    for (i, p) in r.particles()?.iter().enumerate() {
        let rho = p
            .get("density")
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
            .ok_or_else(|| r.bad(&format!("particle[{i}].density"), "a number"))?;
        let k = match densities.iter().position(|&d| d == rho) {
            Some(k) => k,
            None => {
                densities.push(rho);
                densities.len() - 1
            }
        };
        of.push(k);
    }
    Ok((of, densities))
}

fn v3(v: [f64; 3]) -> String {
    format!("[{:e}, {:e}, {:e}]", v[0], v[1], v[2])
}

/// `[[particle]]` blocks. A free particle starts with its own velocity and
/// spin; a driven one with zero velocity and `initial_spin(i)`.
fn particle_blocks(
    r: &Reader,
    material_of: &[usize],
    initial_spin: impl Fn(usize) -> Result<[f64; 3], String>,
) -> Result<String, String> {
    let mut s = String::new();
    for (i, p) in r.particles()?.iter().enumerate() {
        let position = r.vec3(
            &format!("particle[{i}].position"),
            p.get("position")
                .ok_or_else(|| r.bad(&format!("particle[{i}].position"), "given"))?,
        )?;
        let radius = p
            .get("radius")
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
            .ok_or_else(|| r.bad(&format!("particle[{i}].radius"), "a number"))?;
        let (v, w) = if r.is_free(p) {
            let get = |k: &str| match p.get(k) {
                None => Ok([0.0; 3]),
                Some(x) => r.vec3(&format!("particle[{i}].{k}"), x),
            };
            (get("velocity")?, get("angular_velocity")?)
        } else {
            ([0.0; 3], initial_spin(i)?)
        };
        s += &format!(
            "\n[[particle]]\nposition = {}\nradius = {radius:e}\nmaterial = \"m{}\"\nvelocity = {}\nangular_velocity = {}\n",
            v3(position),
            material_of[i],
            v3(v),
            v3(w)
        );
    }
    Ok(s)
}

/// One `[[motion]]` per driven particle: a segment per phase, of the
/// phase's steps x dt, at the velocity and spin the phase prescribes.
/// `extra` is added to each block (a driving option).
fn motion_blocks(r: &Reader, dt: f64, extra: &str) -> Result<String, String> {
    let phases = r.phases()?;
    let mut s = String::new();
    for (i, p) in r.particles()?.iter().enumerate() {
        if r.is_free(p) {
            continue;
        }
        let mut segments = Vec::new();
        for (k, ph) in phases.iter().enumerate() {
            let steps = r.phase_steps(k, ph)?;
            segments.push(format!(
                "{{ duration = {:e}, velocity = {}, angular_velocity = {} }}",
                steps as f64 * dt,
                v3(r.phase_vector(k, ph, "velocity", i)?),
                v3(r.phase_vector(k, ph, "angular_velocity", i)?)
            ));
        }
        s += &format!(
            "\n[[motion]]\nparticles = [{i}]\n{extra}segments = [{}]\n",
            segments.join(", ")
        );
    }
    Ok(s)
}

/// The steps at which a phase that starts a new peer `run` begins (its
/// set-up rebuilds the neighbour list there), i.e. every phase but the
/// first that is not `continue_run = true`.
fn run_starts(r: &Reader) -> Result<Vec<u64>, String> {
    let mut out = Vec::new();
    let mut start = 0;
    for (k, ph) in r.phases()?.iter().enumerate() {
        let continues = ph.get("continue_run").and_then(|c| c.as_bool()).unwrap_or(false);
        if k > 0 && !continues {
            out.push(start);
        }
        start += r.phase_steps(k, ph)?;
    }
    Ok(out)
}

/// Every unordered pair of materials (with itself included), for laws that
/// take the same parameters for all of them.
fn material_pairs(count: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for a in 0..count {
        for b in a..count {
            out.push((a, b));
        }
    }
    out
}
