//! Figures and panels: the bitmap with its embedded font, and one chart with its lines,
//! reference lines, markers and legend.

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use anyhow::{ensure, Result};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::register_font;

use super::geometry::{bounds, clip, plot_area_px, tick};
use super::*;

/// Creates the bitmap, lets `draw` fill it, and writes the PNG.
pub(super) fn figure(path: &Path, draw: impl FnOnce(&Area) -> Result<()>) -> Result<()> {
    ensure_font()?;
    let root = BitMapBackend::new(path, (WIDTH_PX, HEIGHT_PX)).into_drawing_area();
    root.fill(&WHITE)?;
    draw(&root)?;
    root.present()?;
    Ok(())
}

/// Registers the embedded font under the family name every text style here uses.
pub(super) fn ensure_font() -> Result<()> {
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
pub(super) struct Line<'a> {
    label: &'a str,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

impl<'a> Line<'a> {
    /// A solid line.
    pub(super) fn solid(label: &'a str, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            label,
            color,
            dashed: false,
            points,
        }
    }

    /// A dashed line.
    pub(super) fn dashed(label: &'a str, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            dashed: true,
            ..Self::solid(label, color, points)
        }
    }
}

/// One chart: lines, optional fixed ranges, reference lines and point markers.
pub(super) struct Panel<'a> {
    pub(super) title: &'a str,
    pub(super) x_desc: &'a str,
    pub(super) y_desc: &'a str,
    pub(super) lines: Vec<Line<'a>>,
    /// Fixed ranges; `None` fits the data.
    pub(super) x_range: Option<Range<f64>>,
    pub(super) y_range: Option<Range<f64>>,
    /// Thin grey horizontal lines (e.g. zero), unlabelled.
    pub(super) hlines: Vec<f64>,
    /// Dashed grey vertical lines at these x values (leg switches), one legend entry.
    pub(super) vlines: Vec<f64>,
    /// Way-point markers (crosses).
    pub(super) markers: Vec<(f64, f64)>,
    /// Start-position marker (circle), at most one point.
    pub(super) start: Vec<(f64, f64)>,
    /// Label y ticks with the negated value (for a down axis plotted as -down).
    pub(super) negate_y_labels: bool,
    /// Pad the fitted x range like the y range (spatial views); time axes fit exactly.
    pub(super) pad_x: bool,
}

impl<'a> Panel<'a> {
    /// A panel of `lines` with fitted ranges and nothing else.
    pub(super) fn new(lines: Vec<Line<'a>>) -> Self {
        Self {
            title: "",
            x_desc: "",
            y_desc: "",
            lines,
            x_range: None,
            y_range: None,
            hlines: Vec::new(),
            vlines: Vec::new(),
            markers: Vec::new(),
            start: Vec::new(),
            negate_y_labels: false,
            pad_x: true,
        }
    }

    /// A panel against time, x axis in seconds, with the leg switches at `switch_times_s`.
    pub(super) fn time(switch_times_s: &[f64], lines: Vec<Line<'a>>) -> Self {
        Self {
            x_desc: "time [s]",
            pad_x: false,
            vlines: switch_times_s.to_vec(),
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
    pub(super) fn fitted_to_vehicle(&self) -> (Range<f64>, Range<f64>) {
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

    /// Draws the panel into `area`.
    pub(super) fn draw(&self, area: &Area) -> Result<()> {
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
        let switch_style = ShapeStyle::from(C_GREY).stroke_width(1);
        for (i, &x) in self
            .vlines
            .iter()
            .filter(|x| x_range.contains(x))
            .enumerate()
        {
            let anno = chart.draw_series(DashedLineSeries::new(
                [(x, y_range.start), (x, y_range.end)],
                6,
                4,
                switch_style,
            ))?;
            if i == 0 {
                anno.label("leg switch").legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 28, y)], 5, 3, switch_style)
                });
            }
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

#[cfg(test)]
#[path = "panel_tests.rs"]
mod tests;
