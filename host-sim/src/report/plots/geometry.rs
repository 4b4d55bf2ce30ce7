//! Geometry of the plots: point series, ranges, equal aspect, clipping and tick labels.

use std::ops::Range;

use super::{Sample, MARGIN_PX, TITLE_AREA_PX, X_LABEL_AREA_PX, Y_LABEL_AREA_PX};

/// `(t_s, value)` points of a sample field.
pub(super) fn series(samples: &[Sample], value: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    series2(samples, |s| s.t_s, value)
}

/// `(t_s, value)` points of a field measured against the active leg, with a NaN point at
/// each leg switch: the lines break there instead of drawing the jump onto the new leg's line.
pub(super) fn series_by_leg(samples: &[Sample], value: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(samples.len() + 8);
    let mut previous_leg = None;
    for s in samples {
        if previous_leg.is_some_and(|leg| leg != s.active_leg) {
            out.push((s.t_s, f64::NAN));
        }
        previous_leg = Some(s.active_leg);
        out.push((s.t_s, value(s)));
    }
    out
}

/// `(x, y)` points of two sample fields.
pub(super) fn series2(
    samples: &[Sample],
    x: impl Fn(&Sample) -> f64,
    y: impl Fn(&Sample) -> f64,
) -> Vec<(f64, f64)> {
    samples.iter().map(|s| (x(s), y(s))).collect()
}

/// Bounding ranges of the finite points; an axis without spread gets +-1 around its value
/// (or 0..1 without points).
pub(super) fn bounds(points: impl Iterator<Item = (f64, f64)>) -> (Range<f64>, Range<f64>) {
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
pub(super) fn plot_area_px(width: u32, height: u32) -> (f64, f64) {
    let w = width.saturating_sub(Y_LABEL_AREA_PX + 2 * MARGIN_PX).max(1);
    let h = height
        .saturating_sub(X_LABEL_AREA_PX + TITLE_AREA_PX + 2 * MARGIN_PX)
        .max(1);
    (f64::from(w), f64::from(h))
}

/// Widens the shorter range about its centre so one metre spans the same pixels on both axes.
pub(super) fn equal_aspect(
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
pub(super) fn clip(points: &[(f64, f64)], x: &Range<f64>, y: &Range<f64>) -> Vec<Vec<(f64, f64)>> {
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
pub(super) fn clip_segment(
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

/// A tick label: the value rounded to 1e-3, without a fraction when integral, never "-0".
pub(super) fn tick(v: f64) -> String {
    let rounded = (v * 1000.0).round() / 1000.0 + 0.0;
    format!("{rounded}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_leg_series_break_at_the_switches() {
        let samples: Vec<Sample> = [0_u32, 0, 1, 1, 2]
            .iter()
            .enumerate()
            .map(|(i, &leg)| Sample {
                t_s: i as f64,
                active_leg: leg,
                cross_track_m: 10.0 * f64::from(leg) + i as f64,
                ..Sample::default()
            })
            .collect();
        let points = series_by_leg(&samples, |s| s.cross_track_m);
        let ys: Vec<f64> = points.iter().map(|p| p.1).collect();
        assert_eq!(points.len(), 7);
        assert!(ys[2].is_nan() && ys[5].is_nan());
        assert_eq!(
            [ys[0], ys[1], ys[3], ys[4], ys[6]],
            [0.0, 1.0, 12.0, 13.0, 24.0]
        );
        // Clipped to any box, the line falls apart into the legs (the last a single point).
        let pieces = clip(&points, &(-1.0..10.0), &(-100.0..100.0));
        assert_eq!(
            pieces,
            vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(2.0, 12.0), (3.0, 13.0)]]
        );
    }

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
    fn ticks_are_short() {
        assert_eq!(tick(-20.0), "-20");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(12.5), "12.5");
        assert_eq!(tick(0.1 + 0.2), "0.3");
    }
}
