//! PNG plots of a test, drawn by bondlab itself: the stress-strain curve
//! with the cumulative crack counts ([`curve_png`]) and the specimen with
//! its cracks coloured by mode ([`cracks_png`]).
//!
//! Drawn with `plotters` on its bitmap backend into an RGB buffer at twice
//! the size, averaged down (plotters draws lines and discs aliased; this
//! antialiases them), encoded with the `png` crate and written atomically
//! ([`super::write_atomic`]). Units on the axes: strains in %, stresses in
//! MPa, positions in mm.
//! The text is drawn with DejaVu Sans, embedded in the binary
//! (`assets/DejaVuSans.ttf`, licence in `assets/DejaVuSans-LICENSE.txt`)
//! and rasterised by `ab_glyph`, so a plot looks the same on a fresh
//! machine without fontconfig or any system font.
//!
//! Neither function panics on empty or non-finite data: non-finite points
//! are skipped, and a plot with nothing to draw is still a valid PNG, with
//! a note saying so.

use super::{Crack, CurvePoint};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::error::Error;
use std::io;
use std::path::Path;

/// The font family name the embedded font is registered under.
const FONT: &str = "sans-serif";

/// DejaVu Sans, embedded.
static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Registers the embedded font with plotters, once per process.
fn init_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // A font that does not parse leaves the family unregistered: the
        // first text drawn then fails with an error, not a panic.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

type DrawResult = Result<(), Box<dyn Error>>;

/// Supersampling: a plot is drawn at this many times its size, then
/// averaged down, so its lines and discs come out antialiased (plotters'
/// bitmap backend draws them aliased).
const SS: u32 = 2;

/// A length in the plot's pixels, in the drawing's (supersampled) pixels.
fn p(v: u32) -> u32 {
    v * SS
}

/// [`p`] for signed coordinates.
fn q(v: i32) -> i32 {
    v * SS as i32
}

/// The embedded font at `size` plot pixels.
fn font(size: u32) -> (&'static str, f64) {
    (FONT, f64::from(p(size)))
}

/// Draws with `draw` on a white canvas of `width` x `height` plot pixels
/// (drawn at [`SS`] times that size), then averages it down and encodes it
/// as a PNG at `path`.
fn render(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> DrawResult,
) -> io::Result<()> {
    init_font();
    let (big_w, big_h) = (p(width), p(height));
    let mut big = vec![255u8; big_w as usize * big_h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut big, (big_w, big_h)).into_drawing_area();
        root.fill(&WHITE).map_err(io::Error::other)?;
        draw(&root).map_err(|e| io::Error::other(e.to_string()))?;
        root.present().map_err(io::Error::other)?;
    }
    let (w, ss) = (width as usize, SS as usize);
    let mut rgb = vec![0u8; w * height as usize * 3];
    for (y, row) in rgb.chunks_exact_mut(w * 3).enumerate() {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..ss {
                    let line = (y * ss + dy) * w * ss * 3;
                    for dx in 0..ss {
                        sum += u32::from(big[line + (x * ss + dx) * 3 + c]);
                    }
                }
                row[x * 3 + c] = ((sum + (ss * ss / 2) as u32) / (ss * ss) as u32) as u8;
            }
        }
    }
    let mut png_bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png_bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(io::Error::other)?;
        writer.write_image_data(&rgb).map_err(io::Error::other)?;
    }
    super::write_atomic(path, &png_bytes)
}

// Colours (colour-blind-safe where it matters: tension red against shear blue).
const AXIAL: RGBColor = RGBColor(0, 0, 0);
const LATERAL: RGBColor = RGBColor(0, 128, 128);
const VOLUMETRIC: RGBColor = RGBColor(148, 83, 189);
const TENSION: RGBColor = RGBColor(214, 39, 40);
const SHEAR: RGBColor = RGBColor(31, 119, 180);
const TOTAL: RGBColor = RGBColor(110, 110, 110);
const MODULUS: RGBColor = RGBColor(230, 140, 0);
const GRID: RGBColor = RGBColor(225, 225, 225);
const PARTICLE_FILL: RGBColor = RGBColor(222, 222, 222);
const PARTICLE_EDGE: RGBColor = RGBColor(180, 180, 180);
/// Colours of the modes after tension and shear, in order of appearance.
const OTHER_MODES: [RGBColor; 5] = [
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

/// What the x axis of the curve plot is and which markers to draw.
pub struct CurvePlot<'a> {
    /// Title, e.g. "UCS test — ding_zhang, 2,000 particles".
    pub title: &'a str,
    /// The recorded curve.
    pub curve: &'a [CurvePoint],
    /// Label of the stress axis, e.g. "axial stress (MPa)" (stresses are
    /// plotted in MPa: Pa / 1e6).
    pub stress_label: &'a str,
    /// (axial strain, stress in Pa) of the peak, marked and labelled.
    pub peak: Option<(f64, f64)>,
    /// (E in Pa, strain0, stress0 in Pa): the modulus line, drawn through
    /// (strain0, stress0) (the 50 %-of-peak point) with slope E.
    pub modulus_line: Option<(f64, f64, f64)>,
    /// Draw stress against the lateral and the volumetric strain too, on the
    /// same axes (the classic rock-mechanics plot: lateral strain, negative
    /// when the specimen widens, to the left, axial strain to the right).
    pub show_lateral: bool,
}

/// Strains are plotted in percent.
const STRAIN_SCALE: f64 = 100.0;
/// Stresses are plotted in MPa.
const STRESS_SCALE: f64 = 1e-6;

/// (min, max) of the finite values, or None.
fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// An axis range holding `ext` and 0, padded by `pad` of its span on each
/// side that is not exactly 0 (so an axis of positive values starts at 0),
/// and never empty.
fn axis_range(ext: Option<(f64, f64)>, pad: f64) -> (f64, f64) {
    let (lo, hi) = ext.unwrap_or((0.0, 1.0));
    let (lo, hi) = (lo.min(0.0), hi.max(0.0));
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || span.is_infinite() {
        return (lo - 1.0, hi + 1.0);
    }
    let lo = if lo < 0.0 { lo - pad * span } else { lo };
    let hi = if hi > 0.0 { hi + pad * span } else { hi };
    (lo, hi)
}

/// A tick label: the value with at most 6 decimals, trailing zeros dropped
/// ("40", "0.25", "-1.5"; never "-0").
fn tick(v: &f64) -> String {
    let s = format!("{:.6}", v);
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// A count's tick label: the integer, or nothing between integers.
fn count_tick(v: &f64) -> String {
    if v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        String::new()
    }
}

/// One entry of a legend drawn beside a chart.
struct LegendEntry {
    label: String,
    color: RGBColor,
    /// Line (with this stroke width, dashed or not) or, with 0, a filled dot.
    width: u32,
    dashed: bool,
}

/// Draws `entries` as a legend column in `area` from pixel `(x, y)` down,
/// under `heading` when it is not empty; returns the y below it.
fn draw_legend(
    area: &DrawingArea<BitMapBackend, Shift>,
    (x, mut y): (i32, i32),
    heading: &str,
    entries: &[LegendEntry],
) -> Result<i32, Box<dyn Error>> {
    let text = TextStyle::from(font(16).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    if entries.is_empty() {
        return Ok(y);
    }
    if !heading.is_empty() {
        area.draw(&Text::new(
            heading.to_string(),
            (x, y),
            text.clone().color(&RGBColor(60, 60, 60)),
        ))?;
        y += q(26);
    }
    for e in entries {
        if e.width == 0 {
            area.draw(&Circle::new((x + q(16), y), q(5), e.color.filled()))?;
        } else if e.dashed {
            area.draw(&DashedPathElement::new(
                vec![(x, y), (x + q(34), y)],
                q(7),
                q(4),
                e.color.stroke_width(p(e.width)),
            ))?;
        } else {
            area.draw(&PathElement::new(
                vec![(x, y), (x + q(34), y)],
                e.color.stroke_width(p(e.width)),
            ))?;
        }
        area.draw(&Text::new(e.label.clone(), (x + q(44), y), text.clone()))?;
        y += q(24);
    }
    Ok(y + q(12))
}

/// Draws the stress-strain curve of a test as a PNG (1000 x 700 px):
/// stress (MPa) against axial strain (%), optionally against the lateral
/// and volumetric strains too, the peak and the modulus line, and the
/// cumulative crack counts (tension, shear, total) on a second y axis,
/// with the legend beside the chart.
pub fn curve_png(path: &Path, plot: &CurvePlot) -> io::Result<()> {
    render(path, (1000, 700), |root| draw_curve(root, plot))
}

fn draw_curve(root: &DrawingArea<BitMapBackend, Shift>, plot: &CurvePlot) -> DrawResult {
    let root = root.margin(p(6), 0, 0, 0).titled(plot.title, font(22))?;
    let (chart_area, legend_area) = root.split_horizontally(root.dim_in_pixel().0 as i32 - q(215));

    let pts = |f: fn(&CurvePoint) -> f64| -> Vec<(f64, f64)> {
        plot.curve
            .iter()
            .map(|p| (f(p) * STRAIN_SCALE, p.axial_stress * STRESS_SCALE))
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect()
    };
    let axial = pts(|p| p.axial_strain);
    let (lateral, volumetric) = if plot.show_lateral {
        (pts(|p| p.lateral_strain), pts(|p| p.volumetric_strain))
    } else {
        (Vec::new(), Vec::new())
    };
    let cracks: Vec<(f64, u64, u64)> = plot
        .curve
        .iter()
        .filter(|p| p.axial_strain.is_finite())
        .map(|p| (p.axial_strain * STRAIN_SCALE, p.cracks_tension, p.cracks_shear))
        .collect();

    let all = || axial.iter().chain(&lateral).chain(&volumetric);
    let (x0, x1) = axis_range(extent(all().map(|p| p.0)), 0.04);
    let (y0, y1) = axis_range(extent(all().map(|p| p.1)), 0.08);
    let max_cracks = cracks.iter().map(|c| c.1 + c.2).max().unwrap_or(0);
    let c1 = ((max_cracks as f64) * 1.08).max(10.0);

    let strain_label = if plot.show_lateral {
        "strain (%)"
    } else {
        "axial strain (%)"
    };
    let mut chart = ChartBuilder::on(&chart_area)
        .margin(p(12))
        .margin_top(p(6))
        .x_label_area_size(p(52))
        .y_label_area_size(p(72))
        .right_y_label_area_size(p(72))
        .build_cartesian_2d(x0..x1, y0..y1)?
        .set_secondary_coord(x0..x1, 0.0..c1);
    draw_mesh(&mut chart, strain_label, plot.stress_label)?;
    chart
        .configure_secondary_axes()
        .y_desc("cumulative cracks (broken bonds)")
        .y_label_formatter(&count_tick)
        .axis_style(BLACK.stroke_width(p(1)))
        .set_all_tick_mark_size(p(5))
        .label_style(font(15))
        .axis_desc_style(font(17))
        .draw()?;

    // A frame around the plot, closing it on the top and the right.
    chart
        .plotting_area()
        .draw(&Rectangle::new([(x0, y1), (x1, y0)], BLACK.stroke_width(p(1))))?;

    // The zero lines, when an axis crosses zero inside the plot.
    let axis_line = RGBColor(150, 150, 150).stroke_width(p(1));
    if x0 < 0.0 && x1 > 0.0 {
        chart.draw_series(std::iter::once(PathElement::new(vec![(0.0, y0), (0.0, y1)], axis_line)))?;
    }
    if y0 < 0.0 && y1 > 0.0 {
        chart.draw_series(std::iter::once(PathElement::new(vec![(x0, 0.0), (x1, 0.0)], axis_line)))?;
    }

    let mut stress_entries = Vec::new();
    let mut crack_entries = Vec::new();

    // Cracks first, under the stress curves.
    if !cracks.is_empty() {
        type Pick = fn(&(f64, u64, u64)) -> u64;
        let series: [(&str, RGBColor, Pick); 3] = [
            ("tension", TENSION, |c| c.1),
            ("shear", SHEAR, |c| c.2),
            ("total", TOTAL, |c| c.1 + c.2),
        ];
        for (label, color, pick) in series {
            let line: Vec<(f64, f64)> = cracks.iter().map(|c| (c.0, pick(c) as f64)).collect();
            chart.draw_secondary_series(DashedLineSeries::new(line, q(8), q(4), color.stroke_width(p(2))))?;
            let last = cracks.last().map(pick).unwrap_or(0);
            crack_entries.push(LegendEntry {
                label: format!("{label} ({last})"),
                color,
                width: 2,
                dashed: true,
            });
        }
    }

    type Curve<'c> = (&'static str, &'c [(f64, f64)], RGBColor);
    let curves: [Curve; 3] = [
        ("volumetric", &volumetric, VOLUMETRIC),
        ("lateral", &lateral, LATERAL),
        ("axial", &axial, AXIAL),
    ];
    for (label, line, color) in curves {
        if line.is_empty() {
            continue;
        }
        chart.draw_series(LineSeries::new(line.iter().copied(), color.stroke_width(p(3))))?;
        stress_entries.push(LegendEntry {
            label: label.to_string(),
            color,
            width: 3,
            dashed: false,
        });
    }
    stress_entries.reverse();

    if let Some((e, eps0, s0)) = plot.modulus_line
        && e.is_finite()
        && e != 0.0
        && eps0.is_finite()
        && s0.is_finite()
    {
        // From zero stress up to the top of the stress axis' data, in plot units.
        let top = extent(axial.iter().map(|p| p.1)).map(|r| r.1).unwrap_or(y1) / STRESS_SCALE;
        let (sa, sb) = (0.0f64.min(top), top.max(0.0));
        let eps_at = |s: f64| (eps0 + (s - s0) / e) * STRAIN_SCALE;
        let line = vec![(eps_at(sa), sa * STRESS_SCALE), (eps_at(sb), sb * STRESS_SCALE)];
        if line.iter().all(|p| p.0.is_finite() && p.1.is_finite()) {
            chart
                .plotting_area()
                .draw(&DashedPathElement::new(line, q(10), q(6), MODULUS.stroke_width(p(2))))?;
            chart.draw_series(std::iter::once(Circle::new(
                (eps0 * STRAIN_SCALE, s0 * STRESS_SCALE),
                q(5),
                MODULUS.filled(),
            )))?;
            stress_entries.push(LegendEntry {
                label: format!("E = {:.1} GPa", e / 1e9),
                color: MODULUS,
                width: 2,
                dashed: true,
            });
        }
    }

    if let Some((eps, s)) = plot.peak
        && eps.is_finite()
        && s.is_finite()
    {
        let (x, y) = (eps * STRAIN_SCALE, s * STRESS_SCALE);
        // Label above the marker (the stress axis has headroom over the
        // peak), centred, or to one side of it near the plot's edges.
        let at = (x - x0) / (x1 - x0);
        let (h, dx) = if at > 0.8 {
            (HPos::Right, q(4))
        } else if at < 0.2 {
            (HPos::Left, -q(4))
        } else {
            (HPos::Center, 0)
        };
        let anchor = Pos::new(h, VPos::Bottom);
        let label = format!("peak {:.2} MPa at {:.3} %", y, x);
        chart.draw_series(std::iter::once(
            EmptyElement::at((x, y))
                + Circle::new((0, 0), q(7), BLACK.stroke_width(p(2)))
                + Text::new(label, (dx, -q(12)), TextStyle::from(font(15).into_font()).pos(anchor)),
        ))?;
    }

    if axial.is_empty() {
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let (px, py) = chart.plotting_area().get_base_pixel();
        let style = TextStyle::from(font(20).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
        root.draw(&Text::new(
            "no data: the curve has no finite point",
            (
                px - root.get_base_pixel().0 + w as i32 / 2,
                py - root.get_base_pixel().1 + h as i32 / 2,
            ),
            style,
        ))?;
    }

    let y = draw_legend(&legend_area, (q(8), q(40)), "stress against", &stress_entries)?;
    if !crack_entries.is_empty() {
        draw_legend(&legend_area, (q(8), y), "cracks (right axis)", &crack_entries)?;
    }
    Ok(())
}

/// How a crack is drawn: its mode's name, colour and count.
struct ModeGroup {
    name: String,
    color: RGBColor,
    cracks: Vec<usize>,
}

/// Groups `cracks` by mode: tension (red), shear (blue), then the other
/// modes in order of appearance.
fn mode_groups(cracks: &[Crack]) -> Vec<ModeGroup> {
    let mut groups = vec![
        ModeGroup {
            name: "tension".into(),
            color: TENSION,
            cracks: Vec::new(),
        },
        ModeGroup {
            name: "shear".into(),
            color: SHEAR,
            cracks: Vec::new(),
        },
    ];
    for (i, c) in cracks.iter().enumerate() {
        match groups.iter_mut().find(|g| g.name == c.mode) {
            Some(g) => g.cracks.push(i),
            None => {
                let color = OTHER_MODES[(groups.len() - 2) % OTHER_MODES.len()];
                groups.push(ModeGroup {
                    name: c.mode.clone(),
                    color,
                    cracks: vec![i],
                });
            }
        }
    }
    groups
}

/// Draws the specimen with its cracks as a PNG (1400 x 760 px): two
/// orthogonal projections side by side, x-z and y-z (the loading axis z
/// vertical, both at the same scale, axes in mm), the particles as light
/// grey discs of their projected radius and the cracks as dots coloured by
/// mode (tension red, shear blue, other modes other colours), a third panel
/// with the number of cracks along z, and a legend with the count per mode.
///
/// `positions` and `radii` are paired up to the shorter of the two; a
/// particle or crack with a non-finite coordinate is not drawn (a crack is
/// still counted in the legend).
pub fn cracks_png(path: &Path, title: &str, positions: &[[f64; 3]], radii: &[f64], cracks: &[Crack]) -> io::Result<()> {
    render(path, (1400, 760), |root| {
        draw_cracks(root, title, positions, radii, cracks)
    })
}

fn finite3(p: &[f64; 3]) -> bool {
    p.iter().all(|v| v.is_finite())
}

fn draw_cracks(
    root: &DrawingArea<BitMapBackend, Shift>,
    title: &str,
    positions: &[[f64; 3]],
    radii: &[f64],
    cracks: &[Crack],
) -> DrawResult {
    const MM: f64 = 1e3;
    let root = root.margin(p(6), 0, 0, 0).titled(title, font(22))?;
    let (w, h) = root.dim_in_pixel();
    let (top, bottom) = root.split_vertically(h as i32 - q(46));

    let particles: Vec<([f64; 3], f64)> = positions
        .iter()
        .zip(radii)
        .filter(|(p, r)| finite3(p) && r.is_finite() && **r >= 0.0)
        .map(|(p, r)| (p.map(|v| v * MM), r * MM))
        .collect();
    let crack_pts: Vec<Option<[f64; 3]>> = cracks
        .iter()
        .map(|c| finite3(&c.position).then(|| c.position.map(|v| v * MM)))
        .collect();

    // Extents in mm over the particles (with their radii) and the cracks.
    let mut ext = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    let mut grow = |p: &[f64; 3], r: f64| {
        for k in 0..3 {
            ext[k].0 = ext[k].0.min(p[k] - r);
            ext[k].1 = ext[k].1.max(p[k] + r);
        }
    };
    particles.iter().for_each(|(p, r)| grow(p, *r));
    crack_pts.iter().flatten().for_each(|p| grow(p, 0.0));
    for e in &mut ext {
        if e.1.is_nan() || e.0.is_nan() || e.1 < e.0 {
            *e = (-1.0, 1.0);
        } else if e.1 - e.0 < 1e-9 {
            *e = (e.0 - 1.0, e.1 + 1.0);
        }
    }

    // Panels: x-z, y-z, the histogram along z.
    let hist_w = q(250);
    let panel_w = (w as i32 - hist_w) / 2;
    let (xz, rest) = top.split_horizontally(panel_w);
    let (yz, hist) = rest.split_horizontally(panel_w);

    // Chart layout of every panel; the plotting area's size in pixels, from
    // a chart built (and not drawn) for it.
    const MARGIN: u32 = 14;
    const X_LABELS: u32 = 48;
    const Y_LABELS: u32 = 64;
    let caption = font(18);
    let xz = xz.titled("x–z projection", caption)?;
    let yz = yz.titled("y–z projection", caption)?;
    let hist = hist.titled("cracks along z", caption)?;
    let (plot_w, plot_h) = {
        let probe = ChartBuilder::on(&xz)
            .margin(p(MARGIN))
            .x_label_area_size(p(X_LABELS))
            .y_label_area_size(p(Y_LABELS))
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
        let (pw, ph) = probe.plotting_area().dim_in_pixel();
        (pw.max(1) as f64, ph.max(1) as f64)
    };
    // One scale (mm per pixel) for both projections, so they line up in z.
    let span = |k: usize| ext[k].1 - ext[k].0;
    let scale = (span(0).max(span(1)) / plot_w).max(span(2) / plot_h) * 1.06;
    let centred = |k: usize, pixels: f64| {
        let mid = 0.5 * (ext[k].0 + ext[k].1);
        (mid - 0.5 * pixels * scale)..(mid + 0.5 * pixels * scale)
    };
    let z_range = centred(2, plot_h);

    let groups = mode_groups(cracks);
    let mut order: Vec<&ModeGroup> = groups.iter().filter(|g| !g.cracks.is_empty()).collect();
    // The largest group first, so the rarer modes stay visible on top.
    order.sort_by_key(|g| std::cmp::Reverse(g.cracks.len()));

    for (area, k, name) in [(&xz, 0usize, "x"), (&yz, 1usize, "y")] {
        let mut chart = ChartBuilder::on(area)
            .margin(p(MARGIN))
            .x_label_area_size(p(X_LABELS))
            .y_label_area_size(p(Y_LABELS))
            .build_cartesian_2d(centred(k, plot_w), z_range.clone())?;
        chart
            .configure_mesh()
            .x_desc(format!("{name} (mm)"))
            .y_desc("z (mm)")
            .label_style(font(14))
            .axis_desc_style(font(16))
            .disable_mesh()
            .axis_style(BLACK.stroke_width(p(1)))
            .set_all_tick_mark_size(p(5))
            .x_labels(6)
            .y_labels(8)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .draw()?;
        let fill = PARTICLE_FILL.filled();
        let edge = PARTICLE_EDGE.stroke_width(p(1));
        // Far particles first (painter's order along the projection axis).
        let depth = 1 - k;
        let mut sorted: Vec<&([f64; 3], f64)> = particles.iter().collect();
        sorted.sort_by(|a, b| a.0[depth].total_cmp(&b.0[depth]));
        let area = chart.plotting_area();
        for (p, r) in sorted {
            let px = (r / scale).round().max(1.0) as i32;
            let at = (p[k], p[2]);
            area.draw(&Circle::new(at, px, fill))?;
            if px >= q(3) {
                area.draw(&Circle::new(at, px, edge))?;
            }
        }
        for g in &order {
            let style = g.color.filled();
            for &i in &g.cracks {
                if let Some(p) = crack_pts[i] {
                    area.draw(&Circle::new((p[k], p[2]), q(3), style))?;
                }
            }
        }
        if particles.is_empty() && crack_pts.iter().all(Option::is_none) {
            let (pw, ph) = area.dim_in_pixel();
            let style = TextStyle::from(font(18).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
            let (bx, by) = (
                area.get_base_pixel().0 - root.get_base_pixel().0,
                area.get_base_pixel().1 - root.get_base_pixel().1,
            );
            root.draw(&Text::new(
                "no particles",
                (bx + pw as i32 / 2, by + ph as i32 / 2),
                style,
            ))?;
        }
    }

    // Histogram: cracks per z bin, per mode group.
    let bins = 24usize;
    let dz = (z_range.end - z_range.start) / bins as f64;
    let mut counts = vec![vec![0u64; bins]; groups.len()];
    for (gi, g) in groups.iter().enumerate() {
        for &i in &g.cracks {
            if let Some(p) = crack_pts[i] {
                let b = ((p[2] - z_range.start) / dz).floor();
                if b >= 0.0 && (b as usize) < bins {
                    counts[gi][b as usize] += 1;
                }
            }
        }
    }
    let totals: Vec<u64> = (0..bins).map(|b| counts.iter().map(|c| c[b]).sum()).collect();
    let cmax = totals.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.1;
    let mut chart = ChartBuilder::on(&hist)
        .margin(p(MARGIN))
        .margin_right(p(24))
        .x_label_area_size(p(X_LABELS))
        .y_label_area_size(p(Y_LABELS))
        .build_cartesian_2d(0.0..cmax, z_range.clone())?;
    chart
        .configure_mesh()
        .x_desc("count per bin")
        .y_desc("z (mm)")
        .label_style(font(14))
        .axis_desc_style(font(16))
        .disable_mesh()
        .axis_style(BLACK.stroke_width(p(1)))
        .set_all_tick_mark_size(p(5))
        .x_labels(4)
        .y_labels(8)
        .x_label_formatter(&count_tick)
        .y_label_formatter(&tick)
        .draw()?;
    let bin_z = |b: usize| z_range.start + b as f64 * dz;
    chart.draw_series(totals.iter().enumerate().filter(|(_, n)| **n > 0).map(|(b, &n)| {
        Rectangle::new(
            [(0.0, bin_z(b)), (n as f64, bin_z(b + 1))],
            RGBColor(200, 200, 200).filled(),
        )
    }))?;
    for (gi, g) in groups.iter().enumerate() {
        if g.cracks.is_empty() {
            continue;
        }
        // A step line per mode over the total's bars, from its first
        // non-empty bin to its last (not along the axis beyond them).
        let first = counts[gi].iter().position(|&n| n > 0);
        let last = counts[gi].iter().rposition(|&n| n > 0);
        let (Some(first), Some(last)) = (first, last) else {
            continue;
        };
        let mut line = vec![(0.0, bin_z(first))];
        for (b, &n) in counts[gi].iter().enumerate().take(last + 1).skip(first) {
            let n = n as f64;
            line.push((n, bin_z(b)));
            line.push((n, bin_z(b + 1)));
        }
        line.push((0.0, bin_z(last + 1)));
        chart.draw_series(LineSeries::new(line, g.color.stroke_width(p(2))))?;
    }

    // Legend strip: a dot and the count per mode.
    let text = TextStyle::from(font(17).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let y = q(20);
    let mut x = q(90);
    bottom.draw(&Text::new(
        format!("{} cracks:", cracks.len()),
        (x - q(70), y),
        text.clone(),
    ))?;
    x += q(50);
    for g in groups
        .iter()
        .filter(|g| !g.cracks.is_empty() || g.name == "tension" || g.name == "shear")
    {
        bottom.draw(&Circle::new((x, y), q(6), g.color.filled()))?;
        let label = format!("{} ({})", g.name, g.cracks.len());
        bottom.draw(&Text::new(label.clone(), (x + q(14), y), text.clone()))?;
        x += q(14) + bottom.estimate_text_size(&label, &text)?.0 as i32 + q(36);
    }
    bottom.draw(&Circle::new((x, y), q(6), PARTICLE_FILL.filled()))?;
    bottom.draw(&Circle::new((x, y), q(6), PARTICLE_EDGE.stroke_width(p(1))))?;
    bottom.draw(&Text::new(
        format!("particles ({})", particles.len()),
        (x + q(14), y),
        text,
    ))?;
    Ok(())
}

/// Lines through (x, y) points, a dot at each: a parametric study's result
/// against one of its parameters, one line per value of the others.
pub struct SeriesPlot<'a> {
    /// Title.
    pub title: &'a str,
    /// Label of the x axis, with its unit.
    pub x_label: &'a str,
    /// Label of the y axis, with its unit.
    pub y_label: &'a str,
    /// Heading of the legend (what tells the lines apart).
    pub legend_heading: &'a str,
    /// (label, points) of each line, drawn as given (non-finite points skipped).
    pub series: &'a [(String, Vec<(f64, f64)>)],
}

/// The grid, ticks and axis labels every chart of a test draws.
fn draw_mesh(
    chart: &mut ChartContext<'_, BitMapBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    x_label: &str,
    y_label: &str,
) -> DrawResult {
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(font(15))
        .axis_desc_style(font(17))
        .bold_line_style(GRID.stroke_width(p(1)))
        .light_line_style(TRANSPARENT)
        .axis_style(BLACK.stroke_width(p(1)))
        .set_all_tick_mark_size(p(5))
        .x_labels(10)
        .y_labels(10)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()?;
    Ok(())
}

/// Writes a [`SeriesPlot`] as a PNG at `path`.
pub fn series_png(path: &Path, plot: &SeriesPlot) -> io::Result<()> {
    render(path, (1000, 700), |root| draw_series(root, plot))
}

fn draw_series(root: &DrawingArea<BitMapBackend, Shift>, plot: &SeriesPlot) -> DrawResult {
    let root = root.margin(p(6), 0, 0, 0).titled(plot.title, font(22))?;
    // The legend as wide as its longest label (about 9 pixels a character).
    let longest = plot.series.iter().map(|(l, _)| l.chars().count()).max().unwrap_or(0) as i32;
    let legend_width = (60 + 9 * longest).clamp(215, 480);
    let (chart_area, legend_area) = root.split_horizontally(root.dim_in_pixel().0 as i32 - q(legend_width));
    let lines: Vec<(&str, Vec<(f64, f64)>)> = plot
        .series
        .iter()
        .map(|(label, pts)| {
            let finite = pts.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite());
            (label.as_str(), finite.collect())
        })
        .collect();
    let all = || lines.iter().flat_map(|(_, pts)| pts.iter());
    let (x0, x1) = axis_range(extent(all().map(|p| p.0)), 0.04);
    let (y0, y1) = axis_range(extent(all().map(|p| p.1)), 0.08);
    let mut chart = ChartBuilder::on(&chart_area)
        .margin(p(12))
        .margin_top(p(6))
        .x_label_area_size(p(52))
        .y_label_area_size(p(72))
        .build_cartesian_2d(x0..x1, y0..y1)?;
    draw_mesh(&mut chart, plot.x_label, plot.y_label)?;
    chart
        .plotting_area()
        .draw(&Rectangle::new([(x0, y1), (x1, y0)], BLACK.stroke_width(p(1))))?;
    let palette = [AXIAL, TENSION, SHEAR, LATERAL, VOLUMETRIC, MODULUS]
        .into_iter()
        .chain(OTHER_MODES)
        .collect::<Vec<_>>();
    let mut entries = Vec::new();
    for (i, (label, pts)) in lines.iter().enumerate() {
        let color = palette[i % palette.len()];
        chart.draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(p(3))))?;
        chart.draw_series(pts.iter().map(|&xy| Circle::new(xy, p(5), color.filled())))?;
        entries.push(LegendEntry {
            label: label.to_string(),
            color,
            width: 3,
            dashed: false,
        });
    }
    if lines.iter().all(|(_, pts)| pts.is_empty()) {
        chart_area.draw(&Text::new(
            "no finite point to plot",
            (q(120), q(120)),
            font(18).into_font(),
        ))?;
    }
    draw_legend(&legend_area, (q(8), q(40)), plot.legend_heading, &entries)?;
    Ok(())
}
