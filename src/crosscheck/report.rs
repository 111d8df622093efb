//! The cross-check report: a table of cases (`report.md`, `report.csv`)
//! and, per case and peer, the compared histories (`histories/<peer>/<case>.csv`)
//! that `scripts/crosscheck/plot.py` draws as PNG overlays.

use super::Outcome;
use std::io::Write;
use std::path::Path;

/// The columns of `report.csv`, with units.
pub const REPORT_HEADER: &str = "case,peer,steps_compared,pair_rows,max_abs_force_N,max_rel,worst_family,worst_step,tolerance_rel,judged_until_step,agrees_until_step,mismatches,pass";

/// The columns of a history file: one row per compared value.
pub const HISTORY_HEADER: &str = "step,time_s,id_a,id_b,quantity,bondlab,peer";

/// Writes the table of `outcomes` (and of `failures`: cases that could not
/// be compared at all, with the reason) and every outcome's history under
/// `dir`. Rows are written as they come, so a failed write keeps the rows
/// before it.
pub fn write(
    dir: &Path,
    outcomes: &[Outcome],
    failures: &[(String, String, String)],
    skipped: &[(String, String)],
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut csv = std::io::BufWriter::new(std::fs::File::create(dir.join("report.csv"))?);
    let mut md = std::io::BufWriter::new(std::fs::File::create(dir.join("report.md"))?);
    writeln!(csv, "{REPORT_HEADER}")?;
    let passed = outcomes.iter().filter(|o| o.passed()).count();
    writeln!(md, "# Cross-check report\n")?;
    writeln!(
        md,
        "{passed} of {} comparisons pass; {} could not be compared; {} skipped (law not mirrored yet).\n",
        outcomes.len() + failures.len(),
        failures.len(),
        skipped.len()
    )?;
    writeln!(
        md,
        "Errors are relative to the larger of the peer's value and 1e-3 of the \
         family's scale (see `docs/crosscheck.md`); force errors absolute in N.\n"
    )?;
    writeln!(
        md,
        "| case | peer | steps judged | largest abs. force error (N) | largest rel. error | in | tolerance | judged to step | within tolerance until step | pass |"
    )?;
    writeln!(md, "|---|---|---:|---:|---:|---|---:|---:|---:|---|")?;
    for o in outcomes {
        let worst = o
            .families
            .iter()
            .max_by(|a, b| a.max_rel.total_cmp(&b.max_rel))
            .map(|f| (f.family, f.at_step))
            .unwrap_or(("-", 0));
        let until = o.agrees_until.map_or("-".to_string(), |s| s.to_string());
        writeln!(
            csv,
            "{},{},{},{},{:e},{:e},{},{},{:e},{},{},{},{}",
            o.case,
            o.peer,
            o.steps_compared,
            o.pair_rows,
            o.max_abs_force(),
            o.max_rel(),
            worst.0,
            worst.1,
            o.tolerance.relative,
            o.compared_until,
            until,
            o.mismatches.len(),
            o.passed()
        )?;
        writeln!(
            md,
            "| {} | {} | {} | {:.2e} | {:.2e} | {} (step {}) | {:.0e} | {} | {} | {} |",
            o.case,
            o.peer,
            o.steps_compared,
            o.max_abs_force(),
            o.max_rel(),
            worst.0,
            worst.1,
            o.tolerance.relative,
            o.compared_until,
            until,
            if o.passed() { "yes" } else { "**no**" }
        )?;
        write_history(dir, o)?;
    }
    for (case, peer, why) in failures {
        writeln!(csv, "{case},{peer},0,0,,,,,,,,false")?;
        writeln!(
            md,
            "| {case} | {peer} | - | - | - | {} | - | - | **no** |",
            why.replace('|', "/")
        )?;
    }
    if !skipped.is_empty() {
        writeln!(md, "\n## Skipped: laws bondlab does not mirror yet\n")?;
        for (case, peer) in skipped {
            writeln!(md, "- {case} ({peer})")?;
        }
    }
    let mismatched: Vec<&Outcome> = outcomes.iter().filter(|o| !o.mismatches.is_empty()).collect();
    if !mismatched.is_empty() {
        writeln!(md, "\n## Mismatches (first five per case)\n")?;
        for o in mismatched {
            for m in o.mismatches.iter().take(5) {
                writeln!(md, "- {} / {}: {m}", o.case, o.peer)?;
            }
        }
    }
    writeln!(md, "\n## Tolerances\n")?;
    let mut seen: Vec<&str> = Vec::new();
    for o in outcomes {
        if !seen.contains(&o.tolerance.why) {
            seen.push(o.tolerance.why);
            writeln!(md, "- {:.0e}: {}", o.tolerance.relative, o.tolerance.why)?;
        }
    }
    csv.flush()?;
    md.flush()
}

/// The columns of a curve file (`curves/<peer>/<case>.csv`, specimen
/// cases): the summed force on the top grip at every step, N, and the intact
/// bonds, in bondlab and in the peer.
pub const CURVE_HEADER: &str =
    "step,time_s,fx_bondlab,fy_bondlab,fz_bondlab,bonds_bondlab,fx_peer,fy_peer,fz_peer,bonds_peer";

fn write_curve(dir: &Path, o: &Outcome) -> std::io::Result<()> {
    let d = dir.join("curves").join(&o.peer);
    std::fs::create_dir_all(&d)?;
    let mut w = std::io::BufWriter::new(std::fs::File::create(d.join(format!("{}.csv", o.case)))?);
    writeln!(w, "{CURVE_HEADER}")?;
    for c in &o.curve {
        // {:?} prints the shortest representation that reads back exactly.
        writeln!(
            w,
            "{},{:?},{:?},{:?},{:?},{},{:?},{:?},{:?},{}",
            c.step,
            c.time,
            c.ours[0],
            c.ours[1],
            c.ours[2],
            c.bonds_ours,
            c.theirs[0],
            c.theirs[1],
            c.theirs[2],
            c.bonds_theirs
        )?;
    }
    w.flush()
}

fn write_history(dir: &Path, o: &Outcome) -> std::io::Result<()> {
    if !o.curve.is_empty() {
        write_curve(dir, o)?;
    }
    let d = dir.join("histories").join(&o.peer);
    std::fs::create_dir_all(&d)?;
    let mut w = std::io::BufWriter::new(std::fs::File::create(d.join(format!("{}.csv", o.case)))?);
    writeln!(w, "{HISTORY_HEADER}")?;
    for s in &o.samples {
        writeln!(
            w,
            "{},{:e},{},{},{},{:e},{:e}",
            s.step, s.time, s.ids.0, s.ids.1, s.quantity, s.ours, s.theirs
        )?;
    }
    w.flush()
}
