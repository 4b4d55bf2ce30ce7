//! Survey patterns that expand to way-points: a lawnmower ("rows"), as DUNE's `Rows`
//! manoeuvre flies it.
//!
//! ```toml
//! [mission.survey]
//! origin_ne_m = [0.0, 0.0]   # start of the first line (north, east), m
//! heading_deg = 0.0          # direction of the first line, deg clockwise from north
//! line_length_m = 1000.0
//! line_spacing_m = 50.0
//! lines = 6
//! depth_m = 50.0
//! speed_mps = 1.5
//! first_turn = "right"       # side the pattern steps to after the first line
//! ```
//!
//! Line `i` (from 0) is offset `i * line_spacing_m` to the `first_turn` side of the first
//! line; even lines run along `heading_deg`, odd lines back. Each line gives two way-points
//! (its start and its end), so the legs alternate line, cross-over (one spacing long), line.
//! With heading `h`, the line direction is `(cos h, sin h)` (north, east) and the right-hand
//! side `(-sin h, cos h)`. Every way-point has `speed_mps` and depth `depth_m`.

use crate::scenario::WaypointConfig;
use serde::Deserialize;

/// Way-points per line.
pub const WAYPOINTS_PER_LINE: usize = 2;

/// Most lines in one pattern (a sanity bound: the mission is streamed to the vehicle in pages,
/// so its length is not limited by the vehicle's window).
pub const MAX_LINES: u32 = 10_000;

/// The side the pattern steps to after the first line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TurnSide {
    /// Clockwise from the line direction (seen from above).
    Right,
    /// Counter-clockwise.
    Left,
}

/// A lawnmower pattern (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SurveyConfig {
    /// Start of the first line (north, east), m.
    pub origin_ne_m: [f64; 2],
    /// Direction of the first line, degrees clockwise from north, [0, 360).
    pub heading_deg: f64,
    /// Line length, m (> 0).
    pub line_length_m: f64,
    /// Distance between neighbouring lines, m (> 0).
    pub line_spacing_m: f64,
    /// Number of lines, 1..=10000 (`MAX_LINES`).
    pub lines: u32,
    /// Depth of every way-point, m, [0, the vehicle's depth limit].
    pub depth_m: f64,
    /// Speed on every leg, m/s, (0, the vehicle's top speed].
    pub speed_mps: f64,
    /// Side of the first cross-over.
    pub first_turn: TurnSide,
}

/// A survey parameter is out of range.
#[derive(Debug, Clone, PartialEq)]
pub struct SurveyError {
    /// Field name in `[mission.survey]`, with index for `origin_ne_m`.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The allowed range, e.g. `(0, 3]`; `None` for a value that only has to be finite.
    pub range: Option<String>,
}

impl std::fmt::Display for SurveyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (field, value) = (self.field, self.value);
        match &self.range {
            Some(r) => write!(f, "{field} = {value} is out of range {r}"),
            None => write!(f, "{field} = {value} is not finite"),
        }
    }
}

impl std::error::Error for SurveyError {}

/// Limits that come from the vehicle's configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurveyLimits {
    /// Top leg speed, m/s.
    pub max_speed_mps: f64,
    /// Deepest allowed way-point, m.
    pub max_depth_m: f64,
}

fn check(field: &'static str, value: f64, ok: bool, range: String) -> Result<(), SurveyError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(SurveyError {
            field,
            value,
            range: Some(range),
        })
    }
}

fn finite(field: &'static str, value: f64) -> Result<(), SurveyError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SurveyError {
            field,
            value,
            range: None,
        })
    }
}

impl SurveyConfig {
    /// Checks every parameter (module doc) against `limits`.
    pub fn validate(&self, limits: &SurveyLimits) -> Result<(), SurveyError> {
        let [n, e] = self.origin_ne_m;
        finite("origin_ne_m[0]", n)?;
        finite("origin_ne_m[1]", e)?;
        let h = self.heading_deg;
        check(
            "heading_deg",
            h,
            (0.0..360.0).contains(&h),
            "[0, 360)".into(),
        )?;
        let l = self.line_length_m;
        check("line_length_m", l, l > 0.0, "(0, inf)".into())?;
        let s = self.line_spacing_m;
        check("line_spacing_m", s, s > 0.0, "(0, inf)".into())?;
        let k = self.lines;
        let lines_range = format!("[1, {MAX_LINES}]");
        check(
            "lines",
            f64::from(k),
            (1..=MAX_LINES).contains(&k),
            lines_range,
        )?;
        let d = self.depth_m;
        let dmax = limits.max_depth_m;
        check(
            "depth_m",
            d,
            (0.0..=dmax).contains(&d),
            format!("[0, {dmax}]"),
        )?;
        let u = self.speed_mps;
        let umax = limits.max_speed_mps;
        check("speed_mps", u, u > 0.0 && u <= umax, format!("(0, {umax}]"))?;
        Ok(())
    }

    /// The way-points of the pattern (module doc), after [`SurveyConfig::validate`].
    pub fn expand(&self, limits: &SurveyLimits) -> Result<Vec<WaypointConfig>, SurveyError> {
        self.validate(limits)?;
        let (sin_h, cos_h) = self.heading_deg.to_radians().sin_cos();
        let along = [cos_h, sin_h];
        let side = match self.first_turn {
            TurnSide::Right => [-sin_h, cos_h],
            TurnSide::Left => [sin_h, -cos_h],
        };
        let [n0, e0] = self.origin_ne_m;
        let point = |offset_m: f64, along_m: f64| WaypointConfig {
            altitude_m: None,
            position_ned_m: [
                n0 + offset_m * side[0] + along_m * along[0],
                e0 + offset_m * side[1] + along_m * along[1],
                self.depth_m,
            ],
            speed_mps: self.speed_mps,
        };
        let mut out = Vec::with_capacity(WAYPOINTS_PER_LINE * self.lines as usize);
        for i in 0..self.lines {
            let offset = f64::from(i) * self.line_spacing_m;
            let (a, b) = if i % 2 == 0 {
                (0.0, self.line_length_m)
            } else {
                (self.line_length_m, 0.0)
            };
            out.push(point(offset, a));
            out.push(point(offset, b));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: SurveyLimits = SurveyLimits {
        max_speed_mps: 3.0,
        max_depth_m: 1000.0,
    };

    fn north(lines: u32, first_turn: TurnSide) -> SurveyConfig {
        SurveyConfig {
            origin_ne_m: [10.0, -20.0],
            heading_deg: 0.0,
            line_length_m: 1000.0,
            line_spacing_m: 50.0,
            lines,
            depth_m: 40.0,
            speed_mps: 1.5,
            first_turn,
        }
    }

    fn positions(s: &SurveyConfig) -> Vec<[f64; 3]> {
        s.expand(&LIMITS)
            .unwrap()
            .iter()
            .map(|w| w.position_ned_m)
            .collect()
    }

    fn assert_close(got: &[[f64; 3]], want: &[[f64; 3]]) {
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            for k in 0..3 {
                assert!((g[k] - w[k]).abs() < 1e-9, "{got:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn north_pattern_turning_right_steps_east() {
        let want = [
            [10.0, -20.0, 40.0],
            [1010.0, -20.0, 40.0],
            [1010.0, 30.0, 40.0],
            [10.0, 30.0, 40.0],
            [10.0, 80.0, 40.0],
            [1010.0, 80.0, 40.0],
        ];
        assert_close(&positions(&north(3, TurnSide::Right)), &want);
        let w = north(3, TurnSide::Right).expand(&LIMITS).unwrap();
        assert!(w.iter().all(|w| w.speed_mps == 1.5));
    }

    #[test]
    fn north_pattern_turning_left_steps_west() {
        let want = [
            [10.0, -20.0, 40.0],
            [1010.0, -20.0, 40.0],
            [1010.0, -70.0, 40.0],
            [10.0, -70.0, 40.0],
        ];
        assert_close(&positions(&north(2, TurnSide::Left)), &want);
    }

    #[test]
    fn pattern_at_45_degrees() {
        // Lines of 100 sqrt(2) m toward north-east; 10 sqrt(2) m apart. Right of north-east is
        // south-east: the second line starts 10 m south and 10 m east of the first one's end.
        let r2 = std::f64::consts::SQRT_2;
        let mut s = north(3, TurnSide::Right);
        s.origin_ne_m = [0.0, 0.0];
        s.heading_deg = 45.0;
        s.line_length_m = 100.0 * r2;
        s.line_spacing_m = 10.0 * r2;
        let d = 40.0;
        let right = [
            [0.0, 0.0, d],
            [100.0, 100.0, d],
            [90.0, 110.0, d],
            [-10.0, 10.0, d],
            [-20.0, 20.0, d],
            [80.0, 120.0, d],
        ];
        assert_close(&positions(&s), &right);
        s.first_turn = TurnSide::Left;
        let left = [
            [0.0, 0.0, d],
            [100.0, 100.0, d],
            [110.0, 90.0, d],
            [10.0, -10.0, d],
            [20.0, -20.0, d],
            [120.0, 80.0, d],
        ];
        assert_close(&positions(&s), &left);
    }

    #[test]
    fn one_line_is_one_leg() {
        let want = [[10.0, -20.0, 40.0], [1010.0, -20.0, 40.0]];
        assert_close(&positions(&north(1, TurnSide::Left)), &want);
    }

    #[test]
    fn largest_pattern_has_two_way_points_a_line() {
        let w = north(MAX_LINES, TurnSide::Right).expand(&LIMITS).unwrap();
        assert_eq!(w.len(), 2 * MAX_LINES as usize);
    }

    type Case = (fn(&mut SurveyConfig), &'static str);

    #[test]
    fn bad_parameters_are_named() {
        let cases: [Case; 9] = [
            (|s| s.lines = 0, "lines = 0 is out of range [1, 10000]"),
            (
                |s| s.lines = 10_001,
                "lines = 10001 is out of range [1, 10000]",
            ),
            (
                |s| s.line_length_m = 0.0,
                "line_length_m = 0 is out of range (0, inf)",
            ),
            (
                |s| s.line_spacing_m = -5.0,
                "line_spacing_m = -5 is out of range (0, inf)",
            ),
            (
                |s| s.heading_deg = 360.0,
                "heading_deg = 360 is out of range [0, 360)",
            ),
            (
                |s| s.heading_deg = f64::NAN,
                "heading_deg = NaN is out of range [0, 360)",
            ),
            (
                |s| s.depth_m = 1200.0,
                "depth_m = 1200 is out of range [0, 1000]",
            ),
            (
                |s| s.speed_mps = 0.0,
                "speed_mps = 0 is out of range (0, 3]",
            ),
            (
                |s| s.origin_ne_m[1] = f64::INFINITY,
                "origin_ne_m[1] = inf is not finite",
            ),
        ];
        for (edit, text) in cases {
            let mut s = north(2, TurnSide::Right);
            edit(&mut s);
            assert_eq!(s.expand(&LIMITS).unwrap_err().to_string(), text);
        }
    }
}
