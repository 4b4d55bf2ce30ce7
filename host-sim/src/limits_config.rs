//! A scenario's `[limits]` section: the operational limits and the failsafe action uploaded
//! at start (protocol SPEC.md section 5.4), checked with the firmware's own validator.
//!
//! ```toml
//! [limits]
//! max_depth_m = 300.0
//! min_altitude_m = 5.0
//! max_pitch_rad = 0.6
//! max_vertical_speed_mps = 1.0
//! area = { north_m = [-100.0, 2000.0], east_m = [-200.0, 200.0] }
//! action = "surface"      # or "stop" (the default)
//! surface_rpm = 120.0
//! surface_pitch_rad = 0.3
//! drop_weight = false
//! ```
//! Absent values are the firmware's built-in limits (1000 m, no altitude limit, 1.2 rad,
//! 5 m/s, no area, `stop`, no drop weight).

use firmware::limits::validate_limits;
use protocol::{FailsafeAction, OperatingArea, OperationalLimits};
use serde::{Deserialize, Serialize};

/// The failsafe action of a scenario.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ActionConfig {
    /// Propeller stopped, rudders neutral.
    #[default]
    Stop,
    /// Controlled ascent at `surface_rpm` and pitch `surface_pitch_rad`, heading held.
    Surface,
}

/// An axis-aligned operating box in NED.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AreaConfig {
    /// North bounds [min, max], m.
    pub north_m: [f64; 2],
    /// East bounds [min, max], m.
    pub east_m: [f64; 2],
}

/// The `[limits]` section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LimitsConfig {
    /// Maximum depth, m, (0, 10000].
    pub max_depth_m: f64,
    /// Minimum altitude above the seabed with bottom lock, m, [0, 500]; 0 never trips.
    pub min_altitude_m: f64,
    /// Maximum |pitch|, rad, (0, 1.5].
    pub max_pitch_rad: f64,
    /// Maximum |vertical speed|, m/s, (0, 10].
    pub max_vertical_speed_mps: f64,
    /// Operating area (default: unlimited).
    pub area: Option<AreaConfig>,
    /// Failsafe action: `stop` (default) or `surface`.
    pub action: ActionConfig,
    /// Propeller speed of the `surface` action, rev/min, (0, rpm_max]; given with
    /// `action = "surface"` only.
    pub surface_rpm: Option<f64>,
    /// Pitch reference (nose up) of the `surface` action, rad, (0, max_pitch_rad); given
    /// with `action = "surface"` only.
    pub surface_pitch_rad: Option<f64>,
    /// Set the drop-weight flag in failsafe.
    pub drop_weight: bool,
}

impl Default for LimitsConfig {
    fn default() -> Self {
        let d = firmware::limits::default_limits(&firmware::AutopilotConfig::default());
        Self {
            max_depth_m: f64::from(d.max_depth_m),
            min_altitude_m: f64::from(d.min_altitude_m),
            max_pitch_rad: f64::from(d.max_pitch_rad),
            max_vertical_speed_mps: f64::from(d.max_vertical_speed_mps),
            area: None,
            action: ActionConfig::Stop,
            surface_rpm: None,
            surface_pitch_rad: None,
            drop_weight: false,
        }
    }
}

#[allow(clippy::cast_possible_truncation)] // f64 -> f32 is the wire format's precision
fn f(x: f64) -> f32 {
    x as f32
}

impl LimitsConfig {
    /// The wire form (the `surface` action's missing values as NaN, which the check refuses).
    pub fn to_wire(&self) -> OperationalLimits {
        OperationalLimits {
            max_depth_m: f(self.max_depth_m),
            min_altitude_m: f(self.min_altitude_m),
            max_pitch_rad: f(self.max_pitch_rad),
            max_vertical_speed_mps: f(self.max_vertical_speed_mps),
            area: match self.area {
                None => OperatingArea::Unlimited,
                Some(a) => OperatingArea::Box {
                    north_m: a.north_m.map(f),
                    east_m: a.east_m.map(f),
                },
            },
            action: match self.action {
                ActionConfig::Stop => FailsafeAction::Stop,
                ActionConfig::Surface => FailsafeAction::Surface {
                    rpm: f(self.surface_rpm.unwrap_or(f64::NAN)),
                    pitch_rad: f(self.surface_pitch_rad.unwrap_or(f64::NAN)),
                },
            },
            drop_weight: self.drop_weight,
        }
    }

    /// Checks every value with the firmware's validator for a vehicle whose propeller
    /// limit is `rpm_max`: `limits.<field> = <value> is out of range <range>`.
    pub fn check(&self, rpm_max: f32) -> Result<(), String> {
        let given = [
            ("surface_rpm", self.surface_rpm),
            ("surface_pitch_rad", self.surface_pitch_rad),
        ];
        for (key, value) in given {
            match (self.action, value) {
                (ActionConfig::Surface, None) => {
                    return Err(format!(
                        "limits.{key} is required with action = \"surface\""
                    ))
                }
                (ActionConfig::Stop, Some(v)) => {
                    return Err(format!(
                        "limits.{key} = {v} is given but action = \"stop\" does not use it"
                    ))
                }
                _ => {}
            }
        }
        validate_limits(&self.to_wire(), rpm_max).map_err(|e| {
            let text = e.to_string();
            let text = text
                .replace("action.rpm", "surface_rpm")
                .replace("action.pitch_rad", "surface_pitch_rad");
            format!("limits.{text}")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct S {
        limits: LimitsConfig,
    }

    #[test]
    fn parses_both_actions_and_the_area() {
        let s: S = toml::from_str(
            "[limits]\nmin_altitude_m = 5.0\naction = \"surface\"\nsurface_rpm = 700.0\n\
             surface_pitch_rad = 0.3\n\
             area = { north_m = [0.0, 10.0], east_m = [-5.0, 5.0] }\n",
        )
        .unwrap();
        assert_eq!(s.limits.min_altitude_m, 5.0);
        assert_eq!(s.limits.max_depth_m, 1000.0);
        assert_eq!(
            s.limits.to_wire().action,
            FailsafeAction::Surface {
                rpm: 700.0,
                pitch_rad: 0.3
            }
        );
        assert!(s.limits.check(1500.0).is_ok());
        let s: S = toml::from_str("[limits]\naction = \"stop\"\n").unwrap();
        assert_eq!(s.limits.to_wire().action, FailsafeAction::Stop);
        assert!(toml::from_str::<S>("[limits]\naction = \"dive\"\n").is_err());
    }

    #[test]
    fn a_bad_value_names_its_field_and_range() {
        let l = LimitsConfig {
            action: ActionConfig::Surface,
            surface_rpm: Some(700.0),
            surface_pitch_rad: Some(1.3),
            ..LimitsConfig::default()
        };
        assert_eq!(
            l.check(1500.0).unwrap_err(),
            "limits.surface_pitch_rad = 1.3 is out of range (0, 1.2)"
        );
        let l = LimitsConfig {
            action: ActionConfig::Surface,
            surface_rpm: Some(700.0),
            ..LimitsConfig::default()
        };
        assert_eq!(
            l.check(1500.0).unwrap_err(),
            "limits.surface_pitch_rad is required with action = \"surface\""
        );
        let l = LimitsConfig {
            surface_rpm: Some(700.0),
            ..LimitsConfig::default()
        };
        assert_eq!(
            l.check(1500.0).unwrap_err(),
            "limits.surface_rpm = 700 is given but action = \"stop\" does not use it"
        );
        let l = LimitsConfig {
            area: Some(AreaConfig {
                north_m: [10.0, 0.0],
                east_m: [0.0, 1.0],
            }),
            ..LimitsConfig::default()
        };
        assert_eq!(
            l.check(1500.0).unwrap_err(),
            "limits.area.north_m[1] = 0 is out of range (10, 1000000]"
        );
    }
}
