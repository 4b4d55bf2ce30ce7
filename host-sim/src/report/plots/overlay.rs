//! Two runs' path errors on one figure: the paper reproduction against the realistic plant.

use std::path::Path;

use anyhow::Result;

use super::geometry::series;
use super::panel::{figure, Line, Panel};
use super::{C_BLUE, C_ORANGE, HEIGHT_PX, ZOOM_M};
use crate::report::Sample;

/// Draws y and z of run `a` (solid) and run `b` (dashed) against time, full range on top and
/// zoomed to +-1 m below; `a.0` and `b.0` name the runs in the legend.
pub fn plot_error_overlay(path: &Path, a: (&str, &[Sample]), b: (&str, &[Sample])) -> Result<()> {
    let labels = [
        format!("y, {}", a.0),
        format!("z, {}", a.0),
        format!("y, {}", b.0),
        format!("z, {}", b.0),
    ];
    let lines = || {
        vec![
            Line::solid(&labels[0], C_BLUE, series(a.1, |s| s.cross_track_m)),
            Line::solid(&labels[1], C_ORANGE, series(a.1, |s| s.vertical_track_m)),
            Line::dashed(&labels[2], C_BLUE, series(b.1, |s| s.cross_track_m)),
            Line::dashed(&labels[3], C_ORANGE, series(b.1, |s| s.vertical_track_m)),
        ]
    };
    figure(path, |root| {
        let (top, bottom) = root.split_vertically(HEIGHT_PX / 2);
        Panel {
            title: "Path errors: cross-track y and vertical-track z",
            y_desc: "error [m]",
            hlines: vec![0.0],
            ..Panel::time(&[], lines())
        }
        .draw(&top)?;
        Panel {
            title: "Path errors, zoom to ±1 m",
            y_desc: "error [m]",
            y_range: Some(-ZOOM_M..ZOOM_M),
            hlines: vec![0.0],
            ..Panel::time(&[], lines())
        }
        .draw(&bottom)
    })
}
