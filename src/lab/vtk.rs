//! VTK output (temporary stand-in until it lands).
use super::Crack;
use crate::Vec3;
use crate::engine::Simulation;
use std::path::Path;
/// Particles.
pub fn write_particles(_path: &Path, _sim: &Simulation, _reference: &[Vec3]) -> std::io::Result<()> {
    Ok(())
}
/// Bonds.
pub fn write_bonds(_path: &Path, _sim: &Simulation, _intact_only: bool) -> std::io::Result<()> {
    Ok(())
}
/// Cracks.
pub fn write_cracks(_path: &Path, _cracks: &[Crack]) -> std::io::Result<()> {
    Ok(())
}
/// Collection.
pub fn write_collection(_path: &Path, _entries: &[(f64, String)]) -> std::io::Result<()> {
    Ok(())
}
