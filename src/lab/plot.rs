//! PNG plots of a test (temporary stand-in until the plotters version lands).
use super::{Crack, CurvePoint};
use std::path::Path;
/// What the curve plot shows.
pub struct CurvePlot<'a> {
    /// Title.
    pub title: &'a str,
    /// Curve.
    pub curve: &'a [CurvePoint],
    /// Stress axis label.
    pub stress_label: &'a str,
    /// Peak.
    pub peak: Option<(f64, f64)>,
    /// Modulus line.
    pub modulus_line: Option<(f64, f64, f64)>,
    /// Lateral curves.
    pub show_lateral: bool,
}
/// Curve plot.
pub fn curve_png(_path: &Path, _plot: &CurvePlot) -> std::io::Result<()> {
    Ok(())
}
/// Crack plot.
pub fn cracks_png(_path: &Path, _title: &str, _p: &[[f64; 3]], _r: &[f64], _c: &[Crack]) -> std::io::Result<()> {
    Ok(())
}
