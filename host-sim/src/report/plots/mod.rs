//! PNG plots of a run in the spirit of the paper's Fig. 2 (the cross-track case study of its
//! section VI), drawn with `plotters`.
//!
//! # Design
//! Text is rendered with Noto Sans embedded in the binary (crate `ttf-noto-sans`, through
//! plotters' `ab_glyph` feature), so plots render the same on a machine without system fonts
//! or fontconfig. Every figure is [`WIDTH_PX`] x [`HEIGHT_PX`]. Lines are clipped to each
//! panel's range here, because plotters clamps points outside the range onto the border,
//! which would draw false lines along the edge of a zoomed panel. Yaw angles are unwrapped
//! before plotting so a heading through +-180 deg does not draw a vertical jump; the
//! references are drawn on the branch nearest the unwrapped yaw. Every time panel marks the
//! leg switches (the samples where [`Sample::active_leg`] changes) with dashed vertical lines;
//! the path views draw [`PlannedPath::planned_path_ned_m`] as the planned path and the
//! way-points as markers.

mod geometry;
mod overlay;
mod panel;

pub use overlay::plot_error_overlay;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::angles::{unwrap, wrap};
use super::context::PlannedPath;
use super::sample::Sample;
use super::summary::leg_switch_times_s;
use geometry::{equal_aspect, plot_area_px, series, series2, series_by_leg};
use panel::{figure, Line, Panel};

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
/// File name of the path figure: north-east and north-down views with the planned path.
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
const C_BROWN: RGBColor = RGBColor(140, 90, 40);
const C_GRID: RGBColor = RGBColor(232, 232, 232);

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws every figure into `dir` (which must exist) and returns the paths written, in the
/// order (a) path errors, (b) speeds, (c) angles, actuators, path views.
///
/// `path` gives the way-points (markers) and the planned path (a line) of the path views;
/// an empty list draws nothing.
pub fn write_plots(dir: &Path, samples: &[Sample], path: &PlannedPath) -> Result<Vec<PathBuf>> {
    type Draw<'a> = &'a dyn Fn(&Path) -> Result<()>;
    let figures: [(&str, Draw); 5] = [
        (ERRORS_PNG, &|p| plot_tracking_errors(p, samples)),
        (SPEEDS_PNG, &|p| plot_speeds(p, samples)),
        (ANGLES_PNG, &|p| plot_angles(p, samples)),
        (ACTUATORS_PNG, &|p| plot_actuators(p, samples)),
        (PATH_PNG, &|p| plot_path(p, samples, path)),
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
    let switches = leg_switch_times_s(samples);
    let lines = || {
        vec![
            Line::solid(
                "cross-track y",
                C_BLUE,
                series_by_leg(samples, |s| s.cross_track_m),
            ),
            Line::solid(
                "vertical-track z",
                C_ORANGE,
                series_by_leg(samples, |s| s.vertical_track_m),
            ),
        ]
    };
    figure(path, |root| {
        let (top, bottom) = root.split_vertically(HEIGHT_PX / 2);
        Panel {
            title: "(a) Path errors",
            y_desc: "error [m]",
            hlines: vec![0.0],
            ..Panel::time(&switches, lines())
        }
        .draw(&top)?;
        Panel {
            title: "(a) Path errors, zoom to ±1 m",
            y_desc: "error [m]",
            y_range: Some(-ZOOM_M..ZOOM_M),
            hlines: vec![0.0],
            ..Panel::time(&switches, lines())
        }
        .draw(&bottom)
    })
}

/// Fig. 2(b): surge speed u with the reference u_d on top, sway v and heave w below.
pub fn plot_speeds(path: &Path, samples: &[Sample]) -> Result<()> {
    let switches = leg_switch_times_s(samples);
    figure(path, |root| {
        let (top, bottom) = root.split_vertically(HEIGHT_PX / 2);
        Panel {
            title: "(b) Surge speed",
            y_desc: "speed [m/s]",
            ..Panel::time(
                &switches,
                vec![
                    Line::solid("u", C_BLUE, series(samples, |s| s.u_mps)),
                    Line::dashed("u_d", C_BLACK, series(samples, |s| s.u_d_mps)),
                ],
            )
        }
        .draw(&top)?;
        Panel {
            title: "(b) Sway and heave speed",
            y_desc: "speed [m/s]",
            hlines: vec![0.0],
            ..Panel::time(
                &switches,
                vec![
                    Line::solid("v", C_GREEN, series(samples, |s| s.v_mps)),
                    Line::solid("w", C_RED, series(samples, |s| s.w_mps)),
                ],
            )
        }
        .draw(&bottom)
    })
}

/// Fig. 2(c): pitch with theta_d and theta_LOS on top, yaw with psi_d and psi_LOS below, in
/// degrees (yaw unwrapped).
pub fn plot_angles(path: &Path, samples: &[Sample]) -> Result<()> {
    let switches = leg_switch_times_s(samples);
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
            ..Panel::time(
                &switches,
                vec![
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
                ],
            )
        }
        .draw(&top)?;
        Panel {
            title: "(c) Yaw (NED, unwrapped)",
            y_desc: "angle [deg]",
            ..Panel::time(
                &switches,
                vec![
                    Line::solid("ψ", C_BLUE, yaw_deg),
                    Line::dashed("ψ_d", C_BLACK, near_yaw(|s| s.psi_d_rad)),
                    Line::dashed("ψ_LOS", C_ORANGE, near_yaw(|s| s.psi_los_rad)),
                ],
            )
        }
        .draw(&bottom)
    })
}

/// Rudder deflections delta_D and delta_S (degrees) on top, propeller RPM below.
pub fn plot_actuators(path: &Path, samples: &[Sample]) -> Result<()> {
    let switches = leg_switch_times_s(samples);
    figure(path, |root| {
        let (top, bottom) = root.split_vertically(HEIGHT_PX / 2);
        Panel {
            title: "Rudders",
            y_desc: "deflection [deg]",
            hlines: vec![0.0],
            ..Panel::time(
                &switches,
                vec![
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
                ],
            )
        }
        .draw(&top)?;
        Panel {
            title: "Propeller",
            y_desc: "speed [RPM]",
            ..Panel::time(
                &switches,
                vec![Line::solid("RPM", C_GREEN, series(samples, |s| s.rpm))],
            )
        }
        .draw(&bottom)
    })
}

/// North-east view (north up, east right, equal scales) and north-down view (depth
/// increasing downward) of the vehicle's path with the planned path and the way-points; with
/// a seabed, the north-down view draws the seabed's depth under the vehicle.
pub fn plot_path(path: &Path, samples: &[Sample], plan: &PlannedPath) -> Result<()> {
    const NE_WIDTH_PX: u32 = 500;
    let start = |x: fn(&Sample) -> f64, y: fn(&Sample) -> f64| {
        samples.first().map(|s| (x(s), y(s))).into_iter().collect()
    };
    type Axis = fn(&[f64; 3]) -> f64;
    let project = |points: &[[f64; 3]], x: Axis, y: Axis| -> Vec<(f64, f64)> {
        points.iter().map(|w| (x(w), y(w))).collect()
    };
    let ne = |x: Axis, y: Axis| project(&plan.waypoints_ned_m, x, y);
    let planned = |x: Axis, y: Axis| project(&plan.planned_path_ned_m, x, y);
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
            Line::dashed("planned path", C_BLACK, planned(|w| w[1], |w| w[0])),
        ])
    };
    // Fit both views to where the vehicle went (the planned path is clipped): a 2 km leg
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
            Line::dashed("planned path", C_BLACK, planned(|w| w[0], |w| -w[2])),
        ])
    };
    let mut north_down = north_down;
    let (x_range, mut y_range) = north_down.fitted_to_vehicle();
    // With a seabed: its profile under the vehicle, and the view extended down to it.
    let seabed = series2(samples, |s| s.north_m, |s| -s.seabed_down_m);
    let deepest = seabed.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    if deepest.is_finite() {
        y_range.start = y_range.start.min(deepest - 0.05 * (y_range.end - deepest));
        north_down
            .lines
            .push(Line::solid("seabed under the vehicle", C_BROWN, seabed));
    }
    north_down.x_range = Some(x_range);
    north_down.y_range = Some(y_range);
    figure(path, |root| {
        let (left, right) = root.split_horizontally(NE_WIDTH_PX);
        north_east.draw(&left)?;
        north_down.draw(&right)
    })
}
