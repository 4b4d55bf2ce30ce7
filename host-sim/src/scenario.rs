//! Scenario files (TOML): vehicle, plant form, way-points (or a survey pattern), speed
//! profile, initial state, current, sensors, rates, duration and tuning.
//!
//! Loading checks every value before anything is simulated (`crate::scenario_check`): the
//! mission and the tuning with the firmware's own validators (on the very upload the run
//! sends), everything else with the host's checks. A refusal names the file, the field with
//! its index, the value and the allowed range, e.g.
//! `scenario missions/x.toml: mission.waypoints[3].speed_mps = 3.5 is out of range (0, 3]`.

use crate::environment::CurrentConfig;
use crate::plant::IntegratorConfig;
use crate::sensors::SensorConfig;
use crate::vehicle::{Mismatch, PlantForm};
use firmware::{AutopilotConfig, DEFAULT_TUNING};
use protocol::ControllerTuning;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Initial plant state.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    /// Position (north, east, down), m, local NED frame (finite).
    pub position_ned_m: [f64; 3],
    /// Attitude (roll, pitch, yaw), rad, zyx Euler angles (finite; pitch in (-pi/2, pi/2)).
    #[serde(default)]
    pub attitude_rad: [f64; 3],
    /// Body velocity (u, v, w), m/s (finite).
    #[serde(default)]
    pub velocity_body_mps: [f64; 3],
}

/// One mission way-point.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WaypointConfig {
    /// Position (north, east, down), m, local NED frame (finite; down within the vehicle's
    /// depth limit).
    pub position_ned_m: [f64; 3],
    /// Speed on the leg ending here, m/s, (0, the vehicle's top speed]. The first way-point ends no leg: its
    /// speed is only checked finite (as the firmware does) and is not used.
    pub speed_mps: f64,
    /// Altitude above the seabed to hold on the leg ending here, m (needs a `[seabed]`; the
    /// leg must be level); absent: the leg follows the way-points' depths.
    #[serde(default)]
    pub altitude_m: Option<f64>,
}

/// The mission uploaded at start: either `waypoints` or a `[mission.survey]` pattern (which
/// the loader expands into `waypoints`), not both.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MissionConfig {
    /// Horizontal look-ahead Delta_y of eq. (9), m (> 0).
    pub lookahead_horizontal_m: f64,
    /// Vertical look-ahead Delta_z of eq. (8), m (> 0).
    pub lookahead_vertical_m: f64,
    /// Sphere-of-acceptance radius: a way-point is reached within this distance, m (> 0).
    pub acceptance_radius_m: f64,
    /// Way-points (any number: streamed to the vehicle in pages; never truncated).
    #[serde(default)]
    pub waypoints: Vec<WaypointConfig>,
    /// A lawnmower survey pattern that expands to the way-points (instead of `waypoints`).
    #[serde(default)]
    pub survey: Option<crate::survey::SurveyConfig>,
}

/// A speed command at a given time (sent as `Command::SetSpeed`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpeedStep {
    /// Simulated time at which the command is sent, s, [0, duration_s), increasing.
    pub t_s: f64,
    /// Desired surge speed, m/s, (0, the vehicle's top speed].
    pub speed_mps: f64,
}

/// A complete scenario.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name (reports and plots carry it).
    pub name: String,
    /// What the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Vehicle file (the nominal model the firmware is given), relative to the scenario file
    /// or absolute.
    pub vehicle: PathBuf,
    /// Truth-plant form: `"realistic"` (speed-dependent lift) or `"paper_form"` (the paper's
    /// constant coefficients).
    #[serde(default)]
    pub plant_form: PlantForm,
    /// Truth plant differs from the firmware's nominal model by these factors (default: no
    /// mismatch).
    #[serde(default)]
    pub mismatch: Mismatch,
    /// Simulated duration, s, (0, 1e6]; the run also ends when the mission completes.
    pub duration_s: f64,
    /// Control (sensor-frame) rate, Hz, [2, 100]; default 10.
    #[serde(default = "default_rate")]
    pub control_rate_hz: f64,
    /// Plant integrator (default: 5 RK4 sub-steps per control period).
    #[serde(default)]
    pub integrator: IntegratorConfig,
    /// Initial state.
    pub initial: InitialState,
    /// Mission.
    pub mission: MissionConfig,
    /// Speed commands over time: times in [0, duration_s), strictly increasing; speeds in
    /// (0, max] (a speed of 0, which the firmware reads as "clear the override", is refused).
    #[serde(default)]
    pub speed_profile: Vec<SpeedStep>,
    /// Ocean current (default: none).
    #[serde(default)]
    pub current: CurrentConfig,
    /// Sensor errors (default: ideal sensors).
    #[serde(default)]
    pub sensors: SensorConfig,
    /// Controller tuning uploaded at start (default: the firmware's `DEFAULT_TUNING`).
    #[serde(default, deserialize_with = "crate::formats::remote::optional_tuning")]
    #[schemars(with = "Option<crate::formats::remote::TuningDef>")]
    pub tuning: Option<ControllerTuning>,
    /// Injected link and sensor faults (default: none).
    #[serde(default)]
    pub faults: crate::faults::FaultConfig,
    /// The seabed (default: none, an infinitely deep sea without DVL altitude).
    #[serde(default)]
    pub seabed: Option<crate::seabed::SeabedConfig>,
    /// The DVL's altitude model (used with a `[seabed]`).
    #[serde(default)]
    pub dvl: crate::dvl::DvlConfig,
    /// Operational limits uploaded at start (default: the firmware's built-in limits).
    #[serde(default)]
    pub limits: Option<crate::limits_config::LimitsConfig>,
    /// The seabed loaded and checked by the loader.
    #[serde(skip)]
    pub seabed_grid: Option<std::sync::Arc<crate::seabed::SeabedGrid>>,
    /// Directory the relative paths are resolved against (set by the loader).
    #[serde(skip)]
    pub base_dir: PathBuf,
    /// Set by [`Scenario::case_study`]: the scenario is the copy embedded in the binary, so
    /// its `vehicle` is looked up in the embedded vehicle files first
    /// ([`Scenario::nominal_vehicle`]), not on disk.
    #[serde(skip)]
    pub embedded: bool,
    /// The file the scenario was loaded from, as given to [`Scenario::load`]; `None` for a
    /// scenario parsed from text (the compiled-in case study).
    #[serde(skip)]
    pub source_path: Option<PathBuf>,
}

fn default_rate() -> f64 {
    10.0
}

/// A scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The TOML is malformed or has unknown fields.
    #[error("scenario {path}: {source}")]
    Parse {
        /// File.
        path: PathBuf,
        /// Cause.
        source: toml::de::Error,
    },
    /// A value is out of range or inconsistent (the message names field, value and range).
    #[error("scenario {path}: {message}")]
    Invalid {
        /// File.
        path: PathBuf,
        /// What is wrong, e.g. `mission.waypoints[3].speed_mps = 3.5 is out of range (0, 3]`.
        message: String,
    },
}

/// The scenario shipped as the paper's case study (section VI).
pub const CASE_STUDY_TOML: &str = include_str!("../scenarios/hugin-case-study.toml");

/// Vehicle files embedded in the binary: the path the embedded case study names one with,
/// the name errors give it, and its text.
const EMBEDDED_VEHICLES: &[(&str, &str, &str)] = &[(
    "../../vehicles/hugin-1000.toml",
    "vehicles/hugin-1000.toml (embedded)",
    crate::vehicle::HUGIN_1000_TOML,
)];

/// Directory of the shipped scenarios in the source tree this crate was built from (for
/// tests and examples; the binary's default scenario does not depend on it).
pub fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

impl Scenario {
    /// Loads and checks a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut s = Self::parse(&text, path, base)?;
        s.source_path = Some(path.to_path_buf());
        Ok(s)
    }

    /// The shipped case study, embedded with its vehicle file: it loads and runs without the
    /// source tree (a relative path given to it later resolves against the current
    /// directory).
    pub fn case_study() -> Result<Self, ScenarioError> {
        Self::parse_as(
            CASE_STUDY_TOML,
            Path::new("hugin-case-study.toml (embedded)"),
            PathBuf::new(),
            true,
        )
    }

    /// The firmware's nominal vehicle: the embedded file for the embedded case study's own
    /// vehicle path, otherwise the file at [`Scenario::vehicle_path`].
    pub fn nominal_vehicle(
        &self,
    ) -> Result<firmware::model::VehicleParams, crate::vehicle::VehicleError> {
        let embedded = EMBEDDED_VEHICLES
            .iter()
            .find(|(p, _, _)| self.embedded && self.vehicle == Path::new(p));
        match embedded {
            Some((_, name, text)) => crate::vehicle::parse_vehicle(text, Path::new(name)),
            None => crate::vehicle::load_vehicle(self.vehicle_path()),
        }
    }

    /// Parses scenario text; `path` names it in errors, `base_dir` resolves relative paths.
    pub fn parse(text: &str, path: &Path, base_dir: PathBuf) -> Result<Self, ScenarioError> {
        Self::parse_as(text, path, base_dir, false)
    }

    /// [`Scenario::parse`], `embedded` telling whether the text is a copy built into the
    /// binary (its vehicle is then the embedded one, [`Scenario::nominal_vehicle`]).
    fn parse_as(
        text: &str,
        path: &Path,
        base_dir: PathBuf,
        embedded: bool,
    ) -> Result<Self, ScenarioError> {
        let mut s: Scenario = toml::from_str(text).map_err(|source| ScenarioError::Parse {
            path: path.to_path_buf(),
            source,
        })?;
        s.base_dir = base_dir;
        s.embedded = embedded;
        crate::scenario_check::prepare(&mut s).map_err(|message| ScenarioError::Invalid {
            path: path.to_path_buf(),
            message,
        })?;
        Ok(s)
    }

    /// Absolute path of the vehicle file.
    pub fn vehicle_path(&self) -> PathBuf {
        if self.vehicle.is_absolute() {
            self.vehicle.clone()
        } else {
            self.base_dir.join(&self.vehicle)
        }
    }

    /// Control period, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.control_rate_hz
    }

    /// The whole mission as wire way-points (f32), in order.
    pub fn mission_waypoints(&self) -> Vec<protocol::Waypoint> {
        self.mission
            .waypoints
            .iter()
            .map(|w| protocol::Waypoint {
                position_ned_m: w.position_ned_m.map(|x| x as f32),
                speed_mps: w.speed_mps as f32,
                vertical: match w.altitude_m {
                    Some(a) => protocol::VerticalReference::Altitude(a as f32),
                    None => protocol::VerticalReference::Depth,
                },
            })
            .collect()
    }

    /// The mission as a stream of an upload and pages (protocol SPEC.md section 5.3).
    pub fn mission_stream(&self) -> crate::mission_stream::MissionStream {
        crate::mission_stream::MissionStream::new(
            self.mission_waypoints(),
            crate::mission_stream::Geometry {
                lookahead_horizontal_m: self.mission.lookahead_horizontal_m as f32,
                lookahead_vertical_m: self.mission.lookahead_vertical_m as f32,
                acceptance_radius_m: self.mission.acceptance_radius_m as f32,
            },
        )
    }

    /// The firmware configuration the run boots the vehicle with (its loop period is the
    /// scenario's control period).
    pub fn autopilot_config(&self) -> AutopilotConfig {
        AutopilotConfig {
            loop_period_s: self.period_s() as f32,
            ..AutopilotConfig::default()
        }
    }

    /// The tuning uploaded at start.
    pub fn tuning(&self) -> ControllerTuning {
        self.tuning.unwrap_or(DEFAULT_TUNING)
    }

    /// The speed steps as (t, u_d) pairs for the summary, starting with the first leg speed.
    pub fn speed_steps(&self) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = self
            .speed_profile
            .iter()
            .map(|s| (s.t_s, s.speed_mps))
            .collect();
        if v.first().is_none_or(|s| s.0 > 0.0) {
            if let Some(w) = self.mission.waypoints.get(1) {
                v.insert(0, (0.0, w.speed_mps));
            }
        }
        v
    }
}
