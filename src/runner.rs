//! Running a scene to completion with its outputs: the loop behind
//! `bondlab run`. Validation happens before the output directory is touched.
//! `run.json` is written at the start with `status = "running"` and
//! replaced atomically at the end (`completed`, `failed` or
//! `interrupted`); a run that fails mid-way keeps every whole recorded step
//! already written and says why; SIGINT and SIGTERM (through
//! [`RunOptions::stop`]) end it after a whole step. With
//! [`RunOptions::checkpoint`] a checkpoint is written every N steps
//! (`src/checkpoint.rs`), and [`resume`] continues a killed run from it.

use crate::checkpoint::{self, Checkpoint};
use crate::error::RunError;
use crate::record::Recorder;
use crate::scene::{BuildOptions, Built, Limits, Scene};
use crate::stability::{self, Bounds, Monitor};
use crate::timing::{Stage, StageTimes};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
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
    /// Write a checkpoint every so many steps (and when stopped by a signal).
    pub checkpoint: Option<CheckpointPlan>,
}

/// What a run that writes checkpoints needs to know of its scene.
#[derive(Clone, Debug)]
pub struct CheckpointPlan {
    /// Steps between checkpoints (at least 1).
    pub every: u64,
    /// The scene file, which `--resume` reads again.
    pub scene_path: PathBuf,
    /// SHA-256 of the scene file's bytes, hex ([`checkpoint::sha256_hex`]).
    pub scene_sha256: String,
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
    /// Wall time of each stage of the stepping loop, s ([`StageTimes`]):
    /// with `wall_time_s`, where the time went; what is left of
    /// `wall_time_s` is the loop's own bookkeeping and step 0's output.
    /// Null for a scene of fewer than [`crate::timing::TIMED_PARTICLES`]
    /// particles (not timed: the clock would cost more than its steps).
    pub stage_seconds: Option<StageTimes>,
    /// Steps between checkpoints, if the run writes them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint_every: Option<u64>,
    /// The step of the checkpoint this run was resumed from, if it was (its
    /// wall time and rates then count the resumed part only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub resumed_from_step: Option<u64>,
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
    let contacts = sim.active_contact_count();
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
        bonds: sim.bond_count(),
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
        stage_seconds: sim.timing.is_on().then(|| sim.timing.clone()),
        checkpoint_every: None,
        resumed_from_step: None,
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
    let built = scene.build_with(&BuildOptions {
        force_time_step: opts.force_time_step,
        limits: opts.limits,
    })?;
    let writer = match &opts.checkpoint {
        Some(plan) => Some(Checkpointer::new(plan, &built, label, opts.force_time_step)?),
        None => None,
    };
    prepare(out)?;
    // A checkpoint of an earlier run here must not be resumed into this one.
    match std::fs::remove_file(out.join(checkpoint::FILE_NAME)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(RunError::Setup(format!(
                "cannot remove the old {}/{}: {e}",
                out.display(),
                checkpoint::FILE_NAME
            )));
        }
        _ => {}
    }
    let rec = Recorder::create(out, &built.output, &built.sim)
        .map_err(|e| RunError::Setup(format!("cannot create the outputs in {}: {e}", out.display())))?;
    let bounds = Bounds::of(&built.sim);
    let stepping = Stepping {
        label,
        out,
        opts,
        bounds,
        monitor: Monitor::default(),
        resumed_from: None,
        writer,
    };
    stepping.run(built, rec)
}

/// Continues the run in `dir` from its checkpoint: each output file is cut
/// back to the length the checkpoint recorded, the state restored, and the
/// run goes on, so its outputs are those of a run never interrupted. The
/// scene is read again from `scene` (by default the path the checkpoint
/// names) and refused if it changed. Any problem with the checkpoint or
/// the scene is a [`RunError::Setup`] naming it, before any file is touched.
pub fn resume(dir: &Path, scene: Option<&Path>, opts: &RunOptions) -> Result<RunReport, RunError> {
    let refuse = |why: String| RunError::Setup(format!("cannot resume the run in {}: {why}", dir.display()));
    let c = checkpoint::read(dir).map_err(refuse)?;
    let path = scene.map_or_else(|| PathBuf::from(&c.scene_path), Path::to_path_buf);
    let text = std::fs::read(&path).map_err(|e| refuse(format!("cannot read the scene {}: {e}", path.display())))?;
    let sha = checkpoint::sha256_hex(&text);
    if sha != c.scene_sha256 {
        return Err(refuse(format!(
            "the scene {} has changed since the checkpoint at step {} (SHA-256 {} then, {sha} now); run it afresh",
            path.display(),
            c.sim.step,
            c.scene_sha256
        )));
    }
    let text = std::str::from_utf8(&text).map_err(|_| refuse(format!("{} is not UTF-8 text", path.display())))?;
    let built = Scene::parse(text).map_err(RunError::Scene)?.build_with(&BuildOptions {
        force_time_step: c.force_time_step,
        limits: opts.limits,
    })?;
    let build_sha = checkpoint::fingerprint(&built.sim).map_err(refuse)?;
    if build_sha != c.build_sha256 || built.steps != c.steps {
        return Err(refuse(format!(
            "the scene {} builds another simulation than the checkpointed run's (a file it reads, or bondlab itself, changed)",
            path.display()
        )));
    }
    let from = c.sim.step;
    if from > built.steps {
        return Err(refuse(format!(
            "the checkpoint is at step {from}, beyond the run's {} steps",
            built.steps
        )));
    }
    // The bounds of the scene at step 0, as the interrupted run had them.
    let bounds = Bounds::of(&built.sim);
    let mut built = built;
    let outputs = c.outputs.clone();
    let monitor = Monitor::resumed(c.previous_kinetic);
    let mut c = c;
    let state = std::mem::replace(&mut c.sim, checkpoint::SimState::none());
    let writer = Checkpointer::from_checkpoint(&c, opts.checkpoint.as_ref().map(|p| p.every));
    state
        .restore(&mut built.sim)
        .map_err(|e| refuse(format!("the checkpoint does not fit its scene: {e}")))?;
    let rec = Recorder::reopen(dir, &built.output, &outputs).map_err(|e| refuse(e.to_string()))?;
    // A checkpoint being written when the run was killed is left half-done.
    let _ = std::fs::remove_file(dir.join(format!("{}.tmp", checkpoint::FILE_NAME)));
    let stepping = Stepping {
        label: &c.label,
        out: dir,
        opts,
        bounds,
        monitor,
        resumed_from: Some(from),
        writer: Some(writer),
    };
    stepping.run(built, rec)
}

/// Writes the checkpoints of a run.
struct Checkpointer {
    /// Everything but the state, which each checkpoint fills in (and empties
    /// again: no copy of the state is held between checkpoints).
    template: Checkpoint,
}

impl Checkpointer {
    fn new(plan: &CheckpointPlan, built: &Built, label: &str, force_time_step: bool) -> Result<Self, RunError> {
        if plan.every == 0 {
            return Err(RunError::Setup("--checkpoint-every must be at least 1".into()));
        }
        let setup = |e: String| RunError::Setup(format!("cannot prepare the checkpoints: {e}"));
        let scene_path =
            std::path::absolute(&plan.scene_path).map_err(|e| setup(format!("{}: {e}", plan.scene_path.display())))?;
        Ok(Self {
            template: Checkpoint {
                scene_path: scene_path.to_string_lossy().into_owned(),
                label: label.to_string(),
                scene_sha256: plan.scene_sha256.clone(),
                build_sha256: checkpoint::fingerprint(&built.sim).map_err(setup)?,
                force_time_step,
                every: plan.every,
                steps: built.steps,
                outputs: Vec::new(),
                previous_kinetic: None,
                sim: checkpoint::SimState::none(),
            },
        })
    }

    /// Goes on writing the checkpoints of `c`'s run (whose state has been
    /// taken out), every `every` steps if given, else as it did.
    fn from_checkpoint(c: &Checkpoint, every: Option<u64>) -> Self {
        let mut template = c.clone();
        template.every = every.filter(|&e| e > 0).unwrap_or(c.every);
        Self { template }
    }

    fn every(&self) -> u64 {
        self.template.every
    }

    /// Writes the checkpoint of the run now: the output files first reach
    /// the disk, so the lengths it records are there.
    fn write(&mut self, out: &Path, built: &Built, rec: &mut Recorder, monitor: &Monitor) -> Result<(), RunError> {
        rec.sync()?;
        let t = &mut self.template;
        t.outputs = rec.committed().iter().map(|&(n, l)| (n.to_string(), l)).collect();
        t.previous_kinetic = monitor.previous_kinetic;
        t.sim = checkpoint::SimState::of(&built.sim).map_err(|e| RunError::Io(std::io::Error::other(e)))?;
        let written = checkpoint::write(out, t);
        // The state is not held between checkpoints.
        t.sim = checkpoint::SimState::none();
        written?;
        Ok(())
    }
}

/// The stepping loop of a run, fresh or resumed.
struct Stepping<'a> {
    label: &'a str,
    out: &'a Path,
    opts: &'a RunOptions,
    bounds: Bounds,
    monitor: Monitor,
    resumed_from: Option<u64>,
    writer: Option<Checkpointer>,
}

impl Stepping<'_> {
    fn run(mut self, mut built: Built, mut rec: Recorder) -> Result<RunReport, RunError> {
        let (out, label, opts) = (self.out, self.label, self.opts);
        let annotate = |mut r: RunReport, w: &Option<Checkpointer>| {
            r.checkpoint_every = w.as_ref().map(Checkpointer::every);
            r.resumed_from_step = self.resumed_from;
            r
        };
        let running = annotate(report(&built, label, "running", 0, Duration::ZERO, None), &self.writer);
        write_report(out, &running, true)
            .map_err(|e| RunError::Setup(format!("cannot write {}/run.json: {e}", out.display())))?;
        let first_step = built.sim.step;
        let total = built.steps;
        let mut progress = Progress::new(first_step, total);
        // The stages count the stepping loop only, as `wall_time_s` does.
        built.sim.timing = StageTimes::for_particles(built.sim.particles.len());
        let start = Instant::now();
        let result = (|| -> Result<(), RunError> {
            if self.resumed_from.is_none() {
                rec.write_step(&built.sim)?;
                rec.commit()?;
            }
            while built.sim.step < total {
                if opts.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)) {
                    // Every file ends on a whole step here: a checkpoint
                    // lets the run be resumed from where it stopped.
                    if let Some(w) = &mut self.writer {
                        w.write(out, &built, &mut rec, &self.monitor)?;
                    }
                    return Err(RunError::Interrupted { step: built.sim.step });
                }
                built.sim.advance()?;
                let t = built.sim.timing.start();
                let sim = &built.sim;
                stability::check_particles(sim, &self.bounds, &mut self.monitor)?;
                let step = sim.step;
                let recorded = rec.is_record_step(step, total);
                if recorded || step.is_multiple_of(stability::PAIR_CHECK_EVERY) {
                    stability::check_overlaps(sim)?;
                }
                built.sim.timing.add(Stage::Stability, t);
                let t = built.sim.timing.start();
                if !built.sim.breaks.is_empty() {
                    rec.write_breaks(&mut built.sim.breaks)?;
                    rec.commit()?;
                }
                if recorded {
                    rec.write_step(&built.sim)?;
                    rec.commit()?;
                }
                if let Some(w) = &mut self.writer
                    && step.is_multiple_of(w.every())
                    && step < total
                {
                    w.write(out, &built, &mut rec, &self.monitor)?;
                }
                if !opts.quiet && step.is_multiple_of(64) {
                    progress.update(step);
                }
                built.sim.timing.add(Stage::Output, t);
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
        let r = annotate(
            report(
                &built,
                label,
                status,
                built.sim.step - first_step,
                wall,
                result.as_ref().err(),
            ),
            &self.writer,
        );
        let written = write_report(out, &r, false);
        result?;
        written?;
        Ok(r)
    }
}
