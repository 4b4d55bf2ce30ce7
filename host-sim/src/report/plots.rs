//! PNG plots of a run in the spirit of the paper's Fig. 2 (Lapierre-style cross-track case
//! study, Børhaug and Pettersen, IEEE CDC 2005, section VI), drawn with `plotters`.
//!
//! # Design
//! Text is rendered with Noto Sans embedded in the binary (crate `ttf-noto-sans`, through
//! plotters' `ab_glyph` feature), so plots render the same on a machine without system fonts
//! or fontconfig. Every figure is [`WIDTH_PX`] x [`HEIGHT_PX`]. Lines are clipped to each
//! panel's range here, because plotters clamps points outside the range onto the border,
//! which would draw false lines along the edge of a zoomed panel. Yaw angles are unwrapped
//! before plotting so a heading through +-180 deg does not draw a vertical jump; the
//! references are drawn on the branch nearest the unwrapped yaw.

use std::f64::consts::PI;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{ensure, Context, Result};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::register_font;

use super::sample::Sample;

/// Width of every figure, pixels.
pub const WIDTH_PX: u32 = 1200;
/// Height of every figure, pixels.
pub const HEIGHT_PX: u32 = 800;

/// File name of the path-error figure, Fig. 2(a): cross-track y and vertical-track z.
pub const ERRORS_PNG: &str = "tracking_errors.png";
/// File name of the speed figure, Fig. 2(b): u with u_d, v and w.
pub const SPEEDS_PNG: &str = "speeds.png";
/// File name of the attitude figure, Fig. 2(c): pitch and yaw with their references.
pub const ANGLES_PNG: &str = "angles.png";
/// File name of the actuator figure: rudder deflections and propeller RPM.
pub const ACTUATORS_PNG: &str = "actuators.png";
/// File name of the path figure: north-east and north-down views with the way-point line.
pub const PATH_PNG: &str = "path.png";

/// Half-height of the zoomed path-error panel, metres.
const ZOOM_M: f64 = 1.0;
const FONT: &str = "sans-serif";
const TITLE_PX: u32 = 24;
const LABEL_PX: u32 = 16;
const AXIS_DESC_PX: u32 = 18;
const MARGIN_PX: u32 = 14;
const X_LABEL_AREA_PX: u32 = 48;
const Y_LABEL_AREA_PX: u32 = 80;
/// Height taken by a panel title, pixels (for the equal-aspect computation).
const TITLE_AREA_PX: u32 = 40;

const C_BLUE: RGBColor = RGBColor(0, 90, 181);
const C_ORANGE: RGBColor = RGBColor(230, 115, 0);
const C_GREEN: RGBColor = RGBColor(0, 140, 70);
const C_RED: RGBColor = RGBColor(200, 30, 30);
const C_BLACK: RGBColor = RGBColor(0, 0, 0);
const C_GREY: RGBColor = RGBColor(140, 140, 140);
const C_GRID: RGBColor = RGBColor(232, 232, 232);

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws every figure into `dir` (which must exist) and returns the paths written, in the
/// order (a) path errors, (b) speeds, (c) angles, actuators, path views.
///
/// `waypoints_ned_m` are the mission's way-points (north, east, down) in metres; the path
/// views draw the line through them (nothing if empty).
pub fn write_plots(
    dir: &Path,
    samples: &[Sample],
    waypoints_ned_m: &[[f64; 3]],
) -> Result<Vec<PathBuf>> {
    type Draw<'a> = &'a dyn Fn(&Path) -> Result<()>;
    let figures: [(&str, Draw); 5] = [
        (ERRORS_PNG, &|p| plot_tracking_errors(p, samples)),
        (SPEEDS_PNG, &|p| plot_speeds(p, samples)),
        (ANGLES_PNG, &|p| plot_angles(p, samples)),
        (ACTUATORS_PNG, &|p| plot_actuators(p, samples)),
        (PATH_PNG, &|p| plot_path(p, samples, waypoints_ned_m)),
    ];
    let mut written = Vec::with_capacity(figures.len());
    for (name, draw) in figures {
        let path = dir.join(name);
        draw(&path).with_context(|| format!("drawing {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// Fig. 2(a): cross-track error y and vertical-track error z against time, full range on top
/// and zoomed to +-1 m below.
pub fn plot_tracking_errors(path: &Path, samples: &[Sample]) -> Result<()> {
    let lines = || {
        vec![
            Line::solid(
                "cross-track y",
                C_BLUE,
                series(samples, |s| s.cross_track_m),
            ),
            Line::solid(
                "vertical-track z",
                C_ORANGE,
                series(samples, |s| s.vertical_track_m),
            ),
        ]
    };
    figure(path, |root| {
        let (top, bottom) = root.split_vertically(HEIGHT_PX / 2);
        Panel {
            title: "(a) Path errors",
            y_desc: "error [m]",
            hlines: vec![0.0],
            ..Panel::time(lines())
        }
        .draw(&top)?;
        Panel {
            title: "(a) Path errors, zoom to ±1 m",
            y_desc: "error [m]",
            y_range: Some(-ZOOM_M..ZOOM_M),
            hlines: vec![0.0],
            ..Panel::time(lines())
        }
        .draw(&bottom)
    })
}

/// Fig. 2(b): surge speed u with the reference u_d on top, sway v and heave w below.
pub fn plot_speeds(path: &Path, samples: &[Sample]) -> Result<()> {
    figure(path, |root| {
        let (top, bottom) = root.split_vertically(HEIGHT_PX / 2);
        Panel {
            title: "(b) Surge speed",
            y_desc: "speed [m/s]",
            ..Panel::time(vec![
                Line::solid("u", C_BLUE, series(samples, |s| s.u_mps)),
                Line::dashed("u_d", C_BLACK, series(samples, |s| s.u_d_mps)),
            ])
        }
        .draw(&top)?;
        Panel {
            title: "(b) Sway and heave speed",
            y_desc: "speed [m/s]",
            hlines: vec![0.0],
            ..Panel::time(vec![
                Line::solid("v", C_GREEN, series(samples, |s| s.v_mps)),
                Line::solid("w", C_RED, series(samples, |s| s.w_mps)),
            ])
        }
        .draw(&bottom)
    })
}

/// Fig. 2(c): pitch with theta_d and theta_LOS on top, yaw with psi_d and psi_LOS below, in
/// degrees (yaw unwrapped).
pub fn plot_angles(path: &Path, samples: &[Sample]) -> Result<()> {
    let yaw = unwrap(samples.iter().map(|s| s.yaw_rad));
    let near_yaw = |other: fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        samples
            .iter()
            .zip(&yaw)
            .map(|(s, &psi)| (s.t_s, (psi + wrap(other(s) - s.yaw_rad)).to_degrees()))
            .collect()
    };
    let yaw_deg = samples
        .iter()
        .zip(&yaw)
        .map(|(s, psi)| (s.t_s, psi.to_degrees()))
        .collect();
    figure(path, |root| {
        let (top, bottom) = root.split_vertically(HEIGHT_PX / 2);
        Panel {
            title: "(c) Pitch",
            y_desc: "angle [deg]",
            ..Panel::time(vec![
                Line::solid("θ", C_BLUE, series(samples, |s| s.pitch_rad.to_degrees())),
                Line::dashed(
                    "θ_d",
                    C_BLACK,
                    series(samples, |s| s.theta_d_rad.to_degrees()),
                ),
                Line::dashed(
                    "θ_LOS",
                    C_ORANGE,
                    series(samples, |s| s.theta_los_rad.to_degrees()),
                ),
            ])
        }
        .draw(&top)?;
        Panel {
            title: "(c) Yaw (NED, unwrapped)",
            y_desc: "angle [deg]",
            ..Panel::time(vec![
                Line::solid("ψ", C_BLUE, yaw_deg),
                Line::dashed("ψ_d", C_BLACK, near_yaw(|s| s.psi_d_rad)),
                Line::dashed("ψ_LOS", C_ORANGE, near_yaw(|s| s.psi_los_rad)),
            ])
        }
        .draw(&bottom)
    })
}

/// Rudder deflections delta_D and delta_S (degrees) on top, propeller RPM below.
pub fn plot_actuators(path: &Path, samples: &[Sample]) -> Result<()> {
    figure(path, |root| {
        let (top, bottom) = root.split_vertically(HEIGHT_PX / 2);
        Panel {
            title: "Rudders",
            y_desc: "deflection [deg]",
            hlines: vec![0.0],
            ..Panel::time(vec![
                Line::solid(
                    "dive δ_D",
                    C_BLUE,
                    series(samples, |s| s.delta_d_rad.to_degrees()),
                ),
                Line::solid(
                    "steering δ_S",
                    C_ORANGE,
                    series(samples, |s| s.delta_s_rad.to_degrees()),
                ),
            ])
        }
        .draw(&top)?;
        Panel {
            title: "Propeller",
            y_desc: "speed [RPM]",
            ..Panel::time(vec![Line::solid(
                "RPM",
                C_GREEN,
                series(samples, |s| s.rpm),
            )])
        }
        .draw(&bottom)
    })
}

/// North-east view (north up, east right, equal scales) and north-down view (depth
/// increasing downward) of the vehicle's path with the line through the way-points.
pub fn plot_path(path: &Path, samples: &[Sample], waypoints_ned_m: &[[f64; 3]]) -> Result<()> {
    const NE_WIDTH_PX: u32 = 500;
    let start = |x: fn(&Sample) -> f64, y: fn(&Sample) -> f64| {
        samples.first().map(|s| (x(s), y(s))).into_iter().collect()
    };
    let ne = |x: fn(&[f64; 3]) -> f64, y: fn(&[f64; 3]) -> f64| -> Vec<(f64, f64)> {
        waypoints_ned_m.iter().map(|w| (x(w), y(w))).collect()
    };
    let mut north_east = Panel {
        title: "North-east view",
        x_desc: "east [m]",
        y_desc: "north [m]",
        markers: ne(|w| w[1], |w| w[0]),
        start: start(|s| s.east_m, |s| s.north_m),
        ..Panel::new(vec![
            Line::solid(
                "vehicle",
                C_BLUE,
                series2(samples, |s| s.east_m, |s| s.north_m),
            ),
            Line::dashed("way-point path", C_BLACK, ne(|w| w[1], |w| w[0])),
        ])
    };
    // Fit both views to where the vehicle went (the way-point line is clipped): a 2 km leg
    // would otherwise squeeze a 50 m approach into a few pixels.
    let (x_range, y_range) = north_east.fitted_to_vehicle();
    let (plot_w, plot_h) = plot_area_px(NE_WIDTH_PX, HEIGHT_PX);
    let (x_range, y_range) = equal_aspect(x_range, y_range, plot_w, plot_h);
    north_east.x_range = Some(x_range);
    north_east.y_range = Some(y_range);

    // Plotted as (north, -down) with negated tick labels: depth grows downward.
    let north_down = Panel {
        title: "North-down view (vertical scale exaggerated)",
        x_desc: "north [m]",
        y_desc: "down [m]",
        negate_y_labels: true,
        markers: ne(|w| w[0], |w| -w[2]),
        start: start(|s| s.north_m, |s| -s.down_m),
        ..Panel::new(vec![
            Line::solid(
                "vehicle",
                C_BLUE,
                series2(samples, |s| s.north_m, |s| -s.down_m),
            ),
            Line::dashed("way-point path", C_BLACK, ne(|w| w[0], |w| -w[2])),
        ])
    };
    let mut north_down = north_down;
    let (x_range, y_range) = north_down.fitted_to_vehicle();
    north_down.x_range = Some(x_range);
    north_down.y_range = Some(y_range);
    figure(path, |root| {
        let (left, right) = root.split_horizontally(NE_WIDTH_PX);
        north_east.draw(&left)?;
        north_down.draw(&right)
    })
}

/// Creates the bitmap, lets `draw` fill it, and writes the PNG.
fn figure(path: &Path, draw: impl FnOnce(&Area) -> Result<()>) -> Result<()> {
    ensure_font()?;
    let root = BitMapBackend::new(path, (WIDTH_PX, HEIGHT_PX)).into_drawing_area();
    root.fill(&WHITE)?;
    draw(&root)?;
    root.present()?;
    Ok(())
}

/// Registers the embedded font under the family name every text style here uses.
fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| register_font(FONT, FontStyle::Normal, ttf_noto_sans::REGULAR).is_ok());
    ensure!(
        ok,
        "the embedded Noto Sans font (ttf-noto-sans) could not be parsed"
    );
    Ok(())
}

/// One labelled polyline of a panel.
struct Line<'a> {
    label: &'a str,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

impl<'a> Line<'a> {
    fn solid(label: &'a str, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            label,
            color,
            dashed: false,
            points,
        }
    }

    fn dashed(label: &'a str, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            dashed: true,
            ..Self::solid(label, color, points)
        }
    }
}

/// One chart: lines, optional fixed ranges, reference lines and point markers.
struct Panel<'a> {
    title: &'a str,
    x_desc: &'a str,
    y_desc: &'a str,
    lines: Vec<Line<'a>>,
    /// Fixed ranges; `None` fits the data.
    x_range: Option<Range<f64>>,
    y_range: Option<Range<f64>>,
    /// Thin grey horizontal lines (e.g. zero), unlabelled.
    hlines: Vec<f64>,
    /// Way-point markers (crosses).
    markers: Vec<(f64, f64)>,
    /// Start-position marker (circle), at most one point.
    start: Vec<(f64, f64)>,
    /// Label y ticks with the negated value (for a down axis plotted as -down).
    negate_y_labels: bool,
    /// Pad the fitted x range like the y range (spatial views); time axes fit exactly.
    pad_x: bool,
}

impl<'a> Panel<'a> {
    fn new(lines: Vec<Line<'a>>) -> Self {
        Self {
            title: "",
            x_desc: "",
            y_desc: "",
            lines,
            x_range: None,
            y_range: None,
            hlines: Vec::new(),
            markers: Vec::new(),
            start: Vec::new(),
            negate_y_labels: false,
            pad_x: true,
        }
    }

    /// A panel against time, x axis in seconds.
    fn time(lines: Vec<Line<'a>>) -> Self {
        Self {
            x_desc: "time [s]",
            pad_x: false,
            ..Self::new(lines)
        }
    }

    /// The ranges of the data over lines and markers, y (and x if `pad_x`) padded by 5 %;
    /// unit ranges around 0 or the value when there is no spread.
    fn fitted_ranges(&self) -> (Range<f64>, Range<f64>) {
        let points = self
            .lines
            .iter()
            .flat_map(|l| l.points.iter())
            .chain(&self.markers)
            .chain(&self.start)
            .copied();
        let (x, y) = bounds(points);
        let pad = |r: Range<f64>| {
            let margin = 0.05 * (r.end - r.start);
            r.start - margin..r.end + margin
        };
        (if self.pad_x { pad(x) } else { x }, pad(y))
    }

    /// Like [`Panel::fitted_ranges`] but from the first line (the vehicle) and the start
    /// marker only; falls back to all points when the vehicle line is empty.
    fn fitted_to_vehicle(&self) -> (Range<f64>, Range<f64>) {
        let Some(vehicle) = self.lines.first().filter(|l| !l.points.is_empty()) else {
            return self.fitted_ranges();
        };
        let (x, y) = bounds(vehicle.points.iter().chain(&self.start).copied());
        let pad = |r: Range<f64>| {
            let margin = (0.05 * (r.end - r.start)).max(1.0);
            r.start - margin..r.end + margin
        };
        (pad(x), pad(y))
    }

    /// The legend corner whose legend-sized box covers the least ink (line length, markers)
    /// of this panel; upper right on ties.
    fn legend_corner(
        &self,
        x: &Range<f64>,
        y: &Range<f64>,
        plot_px: (f64, f64),
    ) -> SeriesLabelPosition {
        let entries = self.lines.len()
            + usize::from(!self.markers.is_empty())
            + usize::from(!self.start.is_empty());
        let chars = self
            .lines
            .iter()
            .map(|l| l.label.chars().count())
            .fold("way-points".len(), usize::max);
        // Legend size at LABEL_PX: a 28 px sample line, the label, padding; plus its margin.
        let box_px = (70.0 + 9.0 * chars as f64, 30.0 + 22.0 * entries as f64);
        let (bw, bh) = (
            (box_px.0 / plot_px.0).min(1.0) * (x.end - x.start),
            (box_px.1 / plot_px.1).min(1.0) * (y.end - y.start),
        );
        let corners = [
            (
                SeriesLabelPosition::UpperRight,
                x.end - bw..x.end,
                y.end - bh..y.end,
            ),
            (
                SeriesLabelPosition::LowerRight,
                x.end - bw..x.end,
                y.start..y.start + bh,
            ),
            (
                SeriesLabelPosition::UpperLeft,
                x.start..x.start + bw,
                y.end - bh..y.end,
            ),
            (
                SeriesLabelPosition::LowerLeft,
                x.start..x.start + bw,
                y.start..y.start + bh,
            ),
        ];
        let ink = |cx: &Range<f64>, cy: &Range<f64>| {
            let inside = |p: (f64, f64)| cx.contains(&p.0) && cy.contains(&p.1);
            let along_lines: usize = self
                .lines
                .iter()
                .flat_map(|l| l.points.windows(2))
                .map(|pair| {
                    let (a, b) = (pair[0], pair[1]);
                    // Sample each segment every ~1 % of the panel so sparse lines count too.
                    let steps = (100.0
                        * ((b.0 - a.0).abs() / (x.end - x.start))
                            .max((b.1 - a.1).abs() / (y.end - y.start)))
                    .ceil()
                    .clamp(1.0, 1000.0) as usize;
                    (0..steps)
                        .map(|k| k as f64 / steps as f64)
                        .filter(|&t| inside((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))))
                        .count()
                })
                .sum();
            let markers = self
                .markers
                .iter()
                .chain(&self.start)
                .filter(|&&p| inside(p))
                .count();
            along_lines + 50 * markers
        };
        corners
            .into_iter()
            .map(|(corner, cx, cy)| (ink(&cx, &cy), corner))
            .min_by_key(|(count, _)| *count)
            .map_or(SeriesLabelPosition::UpperRight, |(_, corner)| corner)
    }

    fn draw(&self, area: &Area) -> Result<()> {
        let (width, height) = area.dim_in_pixel();
        let plot_px = plot_area_px(width, height);
        let (fit_x, fit_y) = self.fitted_ranges();
        let x_range = self.x_range.clone().unwrap_or(fit_x);
        let y_range = self.y_range.clone().unwrap_or(fit_y);
        let mut chart = ChartBuilder::on(area)
            .caption(self.title, (FONT, TITLE_PX))
            .margin(MARGIN_PX)
            .x_label_area_size(X_LABEL_AREA_PX)
            .y_label_area_size(Y_LABEL_AREA_PX)
            .build_cartesian_2d(x_range.clone(), y_range.clone())?;

        let plain = |v: &f64| tick(*v);
        let negated = |v: &f64| tick(-v);
        let y_format: &dyn Fn(&f64) -> String = if self.negate_y_labels {
            &negated
        } else {
            &plain
        };
        chart
            .configure_mesh()
            .x_desc(self.x_desc)
            .y_desc(self.y_desc)
            .label_style((FONT, LABEL_PX))
            .axis_desc_style((FONT, AXIS_DESC_PX))
            .light_line_style(TRANSPARENT)
            .bold_line_style(C_GRID)
            .x_label_formatter(&plain)
            .y_label_formatter(y_format)
            .draw()?;

        for &y in &self.hlines {
            chart.draw_series(LineSeries::new(
                [(x_range.start, y), (x_range.end, y)],
                ShapeStyle::from(C_GREY).stroke_width(1),
            ))?;
        }
        for line in &self.lines {
            let style = ShapeStyle::from(line.color).stroke_width(2);
            let mut pieces = clip(&line.points, &x_range, &y_range);
            if pieces.is_empty() {
                // Keep the legend entry of a line that is entirely out of range.
                pieces.push(Vec::new());
            }
            for (i, piece) in pieces.into_iter().enumerate() {
                let anno = if line.dashed {
                    chart.draw_series(DashedLineSeries::new(piece, 9, 6, style))?
                } else {
                    chart.draw_series(LineSeries::new(piece, style))?
                };
                if i > 0 {
                    continue;
                }
                if line.dashed {
                    anno.label(line.label).legend(move |(x, y)| {
                        DashedPathElement::new(vec![(x, y), (x + 28, y)], 7, 4, style)
                    });
                } else {
                    anno.label(line.label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], style));
                }
            }
        }
        if !self.markers.is_empty() {
            let style = ShapeStyle::from(C_RED).stroke_width(2);
            chart
                .draw_series(
                    // Markers outside the fitted view are left out, not pinned to the border.
                    self.markers
                        .iter()
                        .filter(|p| x_range.contains(&p.0) && y_range.contains(&p.1))
                        .map(|&p| Cross::new(p, 7, style)),
                )?
                .label("way-points")
                .legend(move |(x, y)| Cross::new((x + 14, y), 6, style));
        }
        if !self.start.is_empty() {
            let style = ShapeStyle::from(C_GREEN).filled();
            chart
                .draw_series(self.start.iter().map(|&p| Circle::new(p, 6, style)))?
                .label("start")
                .legend(move |(x, y)| Circle::new((x + 14, y), 5, style));
        }
        chart
            .configure_series_labels()
            .label_font((FONT, LABEL_PX))
            .background_style(WHITE.mix(0.85))
            .border_style(C_GREY)
            .position(self.legend_corner(&x_range, &y_range, plot_px))
            .draw()?;
        Ok(())
    }
}

/// `(t_s, value)` points of a sample field.
fn series(samples: &[Sample], value: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    series2(samples, |s| s.t_s, value)
}

/// `(x, y)` points of two sample fields.
fn series2(
    samples: &[Sample],
    x: impl Fn(&Sample) -> f64,
    y: impl Fn(&Sample) -> f64,
) -> Vec<(f64, f64)> {
    samples.iter().map(|s| (x(s), y(s))).collect()
}

/// Bounding ranges of the finite points; an axis without spread gets +-1 around its value
/// (or 0..1 without points).
fn bounds(points: impl Iterator<Item = (f64, f64)>) -> (Range<f64>, Range<f64>) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = x;
    for (px, py) in points.filter(|(a, b)| a.is_finite() && b.is_finite()) {
        x = (x.0.min(px), x.1.max(px));
        y = (y.0.min(py), y.1.max(py));
    }
    let widen = |(lo, hi): (f64, f64)| {
        if lo > hi {
            0.0..1.0
        } else if hi - lo < 1e-9 {
            lo - 1.0..hi + 1.0
        } else {
            lo..hi
        }
    };
    (widen(x), widen(y))
}

/// Pixel size of a panel's plotting area inside a `width` x `height` drawing area.
fn plot_area_px(width: u32, height: u32) -> (f64, f64) {
    let w = width.saturating_sub(Y_LABEL_AREA_PX + 2 * MARGIN_PX).max(1);
    let h = height
        .saturating_sub(X_LABEL_AREA_PX + TITLE_AREA_PX + 2 * MARGIN_PX)
        .max(1);
    (f64::from(w), f64::from(h))
}

/// Widens the shorter range about its centre so one metre spans the same pixels on both axes.
fn equal_aspect(
    x: Range<f64>,
    y: Range<f64>,
    width_px: f64,
    height_px: f64,
) -> (Range<f64>, Range<f64>) {
    let m_per_px = ((x.end - x.start) / width_px).max((y.end - y.start) / height_px);
    let centred = |r: Range<f64>, px: f64| {
        let (mid, half) = (0.5 * (r.start + r.end), 0.5 * m_per_px * px);
        mid - half..mid + half
    };
    (centred(x, width_px), centred(y, height_px))
}

/// Splits a polyline into the pieces inside the box, cutting segments where they cross its
/// edges (Liang-Barsky); non-finite points break the line.
fn clip(points: &[(f64, f64)], x: &Range<f64>, y: &Range<f64>) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut flush = |current: &mut Vec<(f64, f64)>| {
        if current.len() > 1 {
            pieces.push(std::mem::take(current));
        } else {
            current.clear();
        }
    };
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if !finite(&a) || !finite(&b) {
            flush(&mut current);
            continue;
        }
        match clip_segment(a, b, x, y) {
            Some((ca, cb)) => {
                if current.last() != Some(&ca) {
                    flush(&mut current);
                    current.push(ca);
                }
                current.push(cb);
                if cb != b {
                    flush(&mut current);
                }
            }
            None => flush(&mut current),
        }
    }
    flush(&mut current);
    pieces
}

/// The part of segment a-b inside the box, or `None` (Liang-Barsky line clipping).
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    x: &Range<f64>,
    y: &Range<f64>,
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - x.start),
        (dx, x.end - a.0),
        (-dy, a.1 - y.start),
        (dy, y.end - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + t * dx, a.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

/// Wraps an angle to [-pi, pi).
fn wrap(angle_rad: f64) -> f64 {
    (angle_rad + PI).rem_euclid(2.0 * PI) - PI
}

/// Removes 2 pi jumps between consecutive angles.
fn unwrap(angles_rad: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    let mut previous: Option<(f64, f64)> = None; // (raw, unwrapped)
    for a in angles_rad {
        let u = match previous {
            Some((raw, unwrapped)) if a.is_finite() && unwrapped.is_finite() => {
                unwrapped + wrap(a - raw)
            }
            _ => a,
        };
        out.push(u);
        previous = Some((a, u));
    }
    out
}

/// A tick label: the value rounded to 1e-3, without a fraction when integral, never "-0".
fn tick(v: f64) -> String {
    let rounded = (v * 1000.0).round() / 1000.0 + 0.0;
    format!("{rounded}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_cuts_at_the_box_edges() {
        let x = 0.0..10.0;
        let y = -1.0..1.0;
        // Inside, out through y = 1 between t = 1 and 2, back in between t = 3 and 4.
        let pts = [
            (0.0, 0.0),
            (1.0, 0.5),
            (2.0, 1.5),
            (3.0, 2.0),
            (4.0, 0.0),
            (5.0, 0.0),
        ];
        let pieces = clip(&pts, &x, &y);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.0, 0.0), (1.0, 0.5), (1.5, 1.0)]);
        assert_eq!(pieces[1], vec![(3.5, 1.0), (4.0, 0.0), (5.0, 0.0)]);
        // A segment that passes through the box with both ends outside keeps its middle.
        let through = clip(&[(1.0, -3.0), (1.0, 3.0)], &x, &y);
        assert_eq!(through.len(), 1);
        let [(x0, y0), (x1, y1)] = [through[0][0], through[0][1]];
        assert!(x0 == 1.0 && x1 == 1.0 && (y0 + 1.0).abs() < 1e-12 && (y1 - 1.0).abs() < 1e-12);
        assert_eq!(through[0].len(), 2);
        // NaN breaks the line; nothing of length < 2 points is kept.
        let broken = clip(
            &[(0.0, 0.0), (1.0, f64::NAN), (2.0, 0.0), (3.0, 0.0)],
            &x,
            &y,
        );
        assert_eq!(broken, vec![vec![(2.0, 0.0), (3.0, 0.0)]]);
    }

    #[test]
    fn unwrapping_removes_jumps_and_wrap_is_periodic() {
        let raw = [3.0, 3.1, -3.1, -3.0, 3.1];
        let u = unwrap(raw.iter().copied());
        let expected = [3.0, 3.1, 2.0 * PI - 3.1, 2.0 * PI - 3.0, 3.1];
        for (a, b) in u.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12, "{u:?}");
        }
        for k in -3..=3 {
            let a = 0.3 + f64::from(k) * 2.0 * PI;
            assert!((wrap(a) - 0.3).abs() < 1e-12);
        }
        assert!((wrap(PI) + PI).abs() < 1e-12);
    }

    #[test]
    fn equal_aspect_gives_equal_metres_per_pixel() {
        let (x, y) = equal_aspect(0.0..50.0, 0.0..200.0, 400.0, 600.0);
        let (mx, my) = ((x.end - x.start) / 400.0, (y.end - y.start) / 600.0);
        assert!((mx - my).abs() < 1e-12);
        // The data still fits, centred.
        assert!(x.start <= 0.0 && x.end >= 50.0 && (x.start + x.end - 50.0).abs() < 1e-9);
        assert!((y.start - 0.0).abs() < 1e-9 && (y.end - 200.0).abs() < 1e-9);
    }

    #[test]
    fn bounds_ignore_non_finite_and_widen_flat_data() {
        let (x, y) = bounds([(0.0, 5.0), (f64::NAN, 100.0), (2.0, 5.0)].into_iter());
        assert_eq!(x, 0.0..2.0);
        assert_eq!(y, 4.0..6.0);
        assert_eq!(bounds(std::iter::empty()), (0.0..1.0, 0.0..1.0));
    }

    #[test]
    fn embedded_font_draws_text_with_greek_and_degree_signs() {
        // Dark pixels of a label drawn into a white buffer; with no usable font plotters
        // fails or draws nothing.
        let dark_pixels = |text: &str| -> Result<usize> {
            ensure_font()?;
            let (w, h) = (240_u32, 60_u32);
            let mut buffer = vec![255_u8; 3 * (w * h) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
                root.draw(&Text::new(text, (5, 10), (FONT, 28).into_font()))?;
                root.present()?;
            }
            Ok(buffer
                .chunks(3)
                .filter(|px| px.iter().all(|&c| c < 128))
                .count())
        };
        let greek = dark_pixels("θ_LOS ψ_d δ_S 20°").unwrap();
        assert!(greek > 200, "only {greek} dark pixels");
        // A longer string covers more pixels: glyphs are really drawn, not a fixed box.
        let short = dark_pixels("θ").unwrap();
        assert!(short > 10 && short * 3 < greek, "{short} vs {greek}");
        assert_eq!(dark_pixels("").unwrap(), 0);
    }

    #[test]
    fn legend_goes_to_the_emptiest_corner() {
        let x = 0.0..100.0;
        let y = 0.0..10.0;
        let panel = |points: Vec<(f64, f64)>| Panel::new(vec![Line::solid("a", C_BLUE, points)]);
        let plot_px = (1000.0, 300.0);
        // A two-point line along the top edge: the upper corners are inked, so lower right.
        let top = panel(vec![(0.0, 9.9), (100.0, 9.9)]);
        assert_eq!(
            top.legend_corner(&x, &y, plot_px),
            SeriesLabelPosition::LowerRight
        );
        // A decay from the upper left to the lower right: upper right is free.
        let decay = panel(
            (0..=100)
                .map(|i| (f64::from(i), 10.0 * (-f64::from(i) / 10.0).exp()))
                .collect(),
        );
        assert_eq!(
            decay.legend_corner(&x, &y, plot_px),
            SeriesLabelPosition::UpperRight
        );
        // A rise from the lower left to a plateau at the top: lower right is free.
        let rise = panel(
            (0..=100)
                .map(|i| (f64::from(i), 9.9 * (1.0 - (-f64::from(i) / 5.0).exp())))
                .collect(),
        );
        assert_eq!(
            rise.legend_corner(&x, &y, plot_px),
            SeriesLabelPosition::LowerRight
        );
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(-20.0), "-20");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(12.5), "12.5");
        assert_eq!(tick(0.1 + 0.2), "0.3");
    }
}
