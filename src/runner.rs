//! Running a scene to completion with its outputs: the loop behind
//! `bondlab run`. Validation happens before the output directory is touched.
//! `run.json` is written at the start with `status = "running"` and
//! replaced atomically at the end (`completed`, `failed` or
//! `interrupted`); a run that fails mid-way keeps every whole recorded step
//! already written and says why; SIGINT and SIGTERM (through
//! [`RunOptions::stop`]) end it after a whole step.

use crate::error::RunError;
use crate::record::Recorder;
use crate::scene::{BuildOptions, Built, Limits, Scene};
use crate::stability::{self, Bounds, Monitor};
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Options of a run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// No progress bar.
    pub quiet: bool,
    /// Accept a fixed time step above the critical estimate.
    pub force_time_step: bool,
    /// The budget the scene must fit.
    pub limits: Limits,
    /// Set (by a signal handler) to stop the run after the current step.
    pub stop: Option<Arc<AtomicBool>>,
}

/// Where the check that stopped an unstable run fired.
#[derive(Clone, Debug, Serialize)]
pub struct Instability {
    /// Step at which it fired (not written).
    pub step: u64,
    /// `non_finite`, `speed`, `kinetic_energy_growth` or `overlap`.
    pub check: &'static str,
    /// The particle or pair.
    pub culprit: String,
    /// The value and the bound.
    pub detail: String,
}

/// The content of `run.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    /// bondlab version.
    pub version: &'static str,
    /// The scene file, or "embedded default".
    pub scene: String,
    /// "running" (written at the start), then "completed", "failed" or
    /// "interrupted".
    pub status: &'static str,
    /// Why the run failed or stopped, if it did.
    pub error: Option<String>,
    /// The stability check that stopped the run, if one did.
    pub instability: Option<Instability>,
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
    /// Steps done per second of the stepping loop.
    pub steps_per_second: f64,
    /// particles x steps / wall time.
    pub particle_steps_per_second: f64,
}

fn report(
    built: &Built,
    label: &str,
    status: &'static str,
    stepped: u64,
    wall: Duration,
    error: Option<&RunError>,
) -> RunReport {
    let sim = &built.sim;
    let contacts = sim
        .neighbors
        .pairs
        .iter()
        .filter(|c| {
            sim.contact_laws[c.law as usize].is_active(&sim.pair_kinematics(c.a as usize, c.b as usize), &c.state)
        })
        .count();
    let mut laws: Vec<String> = sim.contact_laws.iter().map(|l| l.name().to_string()).collect();
    laws.extend(sim.bond_laws.iter().map(|l| l.name().to_string()));
    let secs = wall.as_secs_f64();
    RunReport {
        version: env!("CARGO_PKG_VERSION"),
        scene: label.to_string(),
        status,
        error: error.map(|e| e.to_string()),
        instability: match error {
            Some(RunError::Unstable {
                step,
                check,
                culprit,
                detail,
            }) => Some(Instability {
                step: *step,
                check,
                culprit: culprit.clone(),
                detail: detail.clone(),
            }),
            _ => None,
        },
        integrator: sim.settings.integrator.name(),
        dt: sim.settings.dt,
        critical_dt: built.critical_dt.is_finite().then_some(built.critical_dt),
        steps_requested: built.steps,
        steps_done: sim.step,
        time: sim.time,
        particles: sim.particles.len(),
        walls: sim.walls.len(),
        bonds: sim.bonds.len(),
        bonds_broken: sim.broken_bonds,
        neighbor_pairs_at_end: sim.neighbors.pairs.len(),
        contacts_at_end: contacts,
        neighbor_rebuilds: sim.neighbors.rebuilds,
        laws,
        wall_time_s: secs,
        steps_per_second: if secs > 0.0 { stepped as f64 / secs } else { 0.0 },
        particle_steps_per_second: if secs > 0.0 {
            (sim.particles.len() as f64 * stepped as f64) / secs
        } else {
            0.0
        },
    }
}

/// Bytes the first `run.json` is padded to (with trailing spaces, which
/// JSON allows): the final report can overwrite it in place when the disk
/// is too full for a new file.
const REPORT_RESERVE: usize = 4096;

/// Writes `run.json` atomically: a temporary file written and synced, then
/// renamed over the old one. If that fails (a full disk), the old file is
/// overwritten in place within the space it holds.
pub fn write_report(out: &Path, r: &RunReport, reserve: bool) -> std::io::Result<()> {
    let mut text = serde_json::to_string_pretty(r).map_err(std::io::Error::other)? + "\n";
    if reserve && text.len() < REPORT_RESERVE {
        text.push_str(&" ".repeat(REPORT_RESERVE - 1 - text.len()));
        text.push('\n');
    }
    let (path, tmp) = (out.join("run.json"), out.join("run.json.tmp"));
    let atomic = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, &path)?;
        // The rename itself reaches the disk with the directory.
        std::fs::File::open(out).and_then(|d| d.sync_all()).or(Ok(()))
    })();
    if atomic.is_ok() {
        return atomic;
    }
    let _ = std::fs::remove_file(&tmp);
    let mut f = std::fs::OpenOptions::new().write(true).open(&path)?;
    let old = f.metadata()?.len() as usize;
    if text.len() < old {
        text.push_str(&" ".repeat(old - 1 - text.len()));
        text.push('\n');
    }
    f.write_all(text.as_bytes())?;
    f.sync_all()?;
    atomic.or(Ok(()))
}

/// Creates the output directory, refusing a path that is a file.
fn prepare(out: &Path) -> Result<(), RunError> {
    if out.exists() && !out.is_dir() {
        return Err(RunError::Setup(format!(
            "--out {}: is a file, not a directory; nothing was written",
            out.display()
        )));
    }
    std::fs::create_dir_all(out).map_err(|e| {
        RunError::Setup(format!(
            "cannot create the output directory {}: {e}; nothing was written",
            out.display()
        ))
    })
}

/// The progress bar, drawn after a second, its rate and ETA from the steps
/// of the stepping loop and its time alone.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    start: Instant,
    first_step: u64,
    total: u64,
}

impl Progress {
    fn new(first_step: u64, total: u64) -> Self {
        Self {
            bar: None,
            start: Instant::now(),
            first_step,
            total,
        }
    }

    fn update(&mut self, step: u64) {
        let elapsed = self.start.elapsed();
        if self.bar.is_none() {
            if elapsed < Duration::from_secs(1) {
                return;
            }
            let b = indicatif::ProgressBar::new(self.total);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps, {msg}").expect("valid template"),
            );
            self.bar = Some(b);
        }
        let rate = (step - self.first_step) as f64 / elapsed.as_secs_f64();
        let eta = (self.total - step) as f64 / rate;
        if let Some(b) = &self.bar {
            b.set_position(step);
            b.set_message(format!(
                "{rate:.0} steps/s, eta {}",
                indicatif::HumanDuration(Duration::from_secs_f64(eta.min(1e9)))
            ));
        }
    }

    fn finish(self) {
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
    }
}

/// Validates `scene`, then runs it, writing outputs into `out` (created if
/// needed). `label` names the scene in `run.json`.
pub fn run(scene: &Scene, label: &str, out: &Path, opts: &RunOptions) -> Result<RunReport, RunError> {
    let mut built = scene.build_with(&BuildOptions {
        force_time_step: opts.force_time_step,
        limits: opts.limits,
    })?;
    prepare(out)?;
    let mut rec = Recorder::create(out, &built.output, &built.sim)
        .map_err(|e| RunError::Setup(format!("cannot create the outputs in {}: {e}", out.display())))?;
    let running = report(&built, label, "running", 0, Duration::ZERO, None);
    write_report(out, &running, true)
        .map_err(|e| RunError::Setup(format!("cannot write {}/run.json: {e}", out.display())))?;
    let first_step = built.sim.step;
    let total = built.steps;
    let bounds = Bounds::of(&built.sim);
    let mut monitor = Monitor::default();
    let mut progress = Progress::new(first_step, total);
    let start = Instant::now();
    let result = (|| -> Result<(), RunError> {
        rec.write_step(&built.sim)?;
        rec.commit()?;
        while built.sim.step < total {
            if opts.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)) {
                return Err(RunError::Interrupted { step: built.sim.step });
            }
            built.sim.advance()?;
            let sim = &built.sim;
            stability::check_particles(sim, &bounds, &mut monitor)?;
            let step = sim.step;
            let recorded = rec.is_record_step(step, total);
            if recorded || step.is_multiple_of(stability::PAIR_CHECK_EVERY) {
                stability::check_overlaps(sim)?;
            }
            if !built.sim.breaks.is_empty() {
                rec.write_breaks(&mut built.sim.breaks)?;
                rec.commit()?;
            }
            if recorded {
                rec.write_step(&built.sim)?;
                rec.commit()?;
            }
            if !opts.quiet && step.is_multiple_of(64) {
                progress.update(step);
            }
        }
        Ok(())
    })();
    progress.finish();
    let wall = start.elapsed();
    if matches!(result, Err(RunError::Io(_))) {
        // No file may end on a partial row.
        let _ = rec.rollback();
    }
    let status = match &result {
        Ok(()) => "completed",
        Err(RunError::Interrupted { .. }) => "interrupted",
        Err(_) => "failed",
    };
    let r = report(
        &built,
        label,
        status,
        built.sim.step - first_step,
        wall,
        result.as_ref().err(),
    );
    let written = write_report(out, &r, false);
    result?;
    written?;
    Ok(r)
}
