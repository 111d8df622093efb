//! Running a scene to completion with its outputs: the loop behind
//! `bondlab run`. Validation happens before the output directory is touched;
//! a run that fails mid-way keeps every row already written and says why in
//! `run.json`.

use crate::error::RunError;
use crate::record::Recorder;
use crate::scene::{Built, Scene};
use serde::Serialize;
use std::path::Path;
use std::time::{Duration, Instant};

/// Options of a run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// No progress bar.
    pub quiet: bool,
    /// Accept a fixed time step above the critical estimate.
    pub force_time_step: bool,
}

/// The content of `run.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    /// bondlab version.
    pub version: &'static str,
    /// The scene file, or "embedded default".
    pub scene: String,
    /// "completed" or "failed".
    pub status: &'static str,
    /// Why the run failed, if it did.
    pub error: Option<String>,
    /// Integrator name.
    pub integrator: &'static str,
    /// Time step, s.
    pub dt: f64,
    /// Critical time-step estimate at step 0, s; null when no free particle
    /// has any stiffness (nothing limits the step).
    pub critical_dt: Option<f64>,
    /// Steps asked for.
    pub steps_requested: u64,
    /// Steps done.
    pub steps_done: u64,
    /// Simulated time at the end, s.
    pub time: f64,
    /// Number of particles.
    pub particles: usize,
    /// Number of walls.
    pub walls: usize,
    /// Bonds at step 0.
    pub bonds: usize,
    /// Bonds broken during the run.
    pub bonds_broken: usize,
    /// Sphere-sphere candidate pairs at the end (within the skin).
    pub neighbor_pairs_at_end: usize,
    /// Touching unbonded sphere-sphere contacts at the end.
    pub contacts_at_end: usize,
    /// How often the broad phase ran (it runs only when something may have
    /// moved beyond the skin).
    pub neighbor_rebuilds: u64,
    /// Contact and bond laws in use.
    pub laws: Vec<String>,
    /// Wall-clock time of the stepping loop, s (output included).
    pub wall_time_s: f64,
    /// particles x steps / wall time.
    pub particle_steps_per_second: f64,
}

fn report(built: &Built, label: &str, steps: u64, wall: Duration, error: Option<&RunError>) -> RunReport {
    let sim = &built.sim;
    let contacts = sim.active_contact_count();
    let mut laws: Vec<String> = sim.contact_laws.iter().map(|l| l.name().to_string()).collect();
    laws.extend(sim.bond_laws.iter().map(|l| l.name().to_string()));
    let secs = wall.as_secs_f64();
    RunReport {
        version: env!("CARGO_PKG_VERSION"),
        scene: label.to_string(),
        status: if error.is_some() { "failed" } else { "completed" },
        error: error.map(|e| e.to_string()),
        integrator: sim.settings.integrator.name(),
        dt: sim.settings.dt,
        critical_dt: built.critical_dt.is_finite().then_some(built.critical_dt),
        steps_requested: built.steps,
        steps_done: steps,
        time: sim.time,
        particles: sim.particles.len(),
        walls: sim.walls.len(),
        bonds: sim.bond_count(),
        bonds_broken: sim.broken_bonds,
        neighbor_pairs_at_end: sim.neighbors.pairs.len(),
        contacts_at_end: contacts,
        neighbor_rebuilds: sim.neighbors.rebuilds,
        laws,
        wall_time_s: secs,
        particle_steps_per_second: if secs > 0.0 {
            (sim.particles.len() as f64 * steps as f64) / secs
        } else {
            0.0
        },
    }
}

fn write_report(out: &Path, r: &RunReport) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(r).map_err(std::io::Error::other)?;
    std::fs::write(out.join("run.json"), text + "\n")
}

/// Validates `scene`, then runs it, writing outputs into `out` (created if
/// needed). `label` names the scene in `run.json`.
pub fn run(scene: &Scene, label: &str, out: &Path, opts: &RunOptions) -> Result<RunReport, RunError> {
    let mut built = scene.build(opts.force_time_step)?;
    std::fs::create_dir_all(out)?;
    let mut rec = Recorder::create(out, &built.output, &built.sim)?;
    let start = Instant::now();
    let total = built.steps;
    let mut bar: Option<indicatif::ProgressBar> = None;
    let result = (|| -> Result<(), RunError> {
        rec.write_step(&built.sim)?;
        for _ in 0..total {
            built.sim.advance()?;
            rec.write_breaks(&mut built.sim.breaks)?;
            let step = built.sim.step;
            if rec.is_record_step(step, total) {
                rec.write_step(&built.sim)?;
            }
            if !opts.quiet && step % 64 == 0 {
                match &bar {
                    Some(b) => b.set_position(step),
                    None if start.elapsed() > Duration::from_secs(1) => {
                        let b = indicatif::ProgressBar::new(total);
                        b.set_style(
                            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps, {per_sec}, eta {eta}")
                                .expect("valid template"),
                        );
                        b.set_position(step);
                        bar = Some(b);
                    }
                    None => {}
                }
            }
        }
        Ok(())
    })();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let steps_done = built.sim.step;
    // Whatever happened, keep what was written and say how it ended.
    let flushed = rec.flush();
    let r = report(&built, label, steps_done, start.elapsed(), result.as_ref().err());
    write_report(out, &r)?;
    result?;
    flushed?;
    Ok(r)
}
