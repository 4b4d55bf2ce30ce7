//! The 6-DOF truth plant: state, model, actuators and current, integrated by fixed-step RK4.
//!
//! - [`kinematics`]: `eta_dot = J(eta) nu`, Euler zyx (Fossen (2011) eq. (2.40)).
//! - [`dynamics`]: `M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau` and the pure
//!   [`dynamics::derivative`].
//! - [`Plant`]: one control period = `substeps` RK4 steps with the actuators advanced at each
//!   sub-step.
//!
//! # Design
//! - Timing contract: [`Plant::step`] takes the demand that holds for the whole control
//!   period (zero-order hold, as the autopilot's command does) and the period length; the
//!   plant owns simulated time.
//! - Within a sub-step of length h the actuator positions are linear between their exact
//!   values at the sub-step ends (exact for a slewing rudder, second order for the propeller
//!   lag), and the current is sampled at each RK4 stage time, so RK4 keeps its order on
//!   smooth segments.
//! - Default 5 sub-steps at 10 Hz (h = 20 ms): the fastest plant mode is roll
//!   (-0.82 +- 2.55i /s at 4 kn, |lambda h| = 0.05, far inside RK4's stability limit of
//!   about 2.8). Measured (`tests/plant_integration.rs`): a 100 s open-loop manoeuvre changes
//!   by 5e-9 m when h is halved, and even 1 sub-step is within 3e-6 m; the default leaves
//!   margin for closed-loop rudder activity (every command is a new slew corner, where the
//!   input is only piecewise smooth) at about 3 ms of wall time per 150 s run.
//! - Yaw and roll are integrated unwrapped (continuous); the sensor model wraps them.
#![warn(missing_docs)]

pub mod dynamics;
pub mod kinematics;

use firmware::model::VehicleParams;
use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::actuators::{ActuatorDemand, ActuatorLimits, ActuatorPosition, Actuators};
use crate::environment::{CurrentConfig, CurrentError, CurrentSample, OceanCurrent};
pub use crate::vehicle::PlantForm;
use dynamics::{derivative, Model, SingularMass};
use kinematics::EulerTrig;

/// Plant state: pose and ground-relative body velocity (Fossen's eta and nu).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// `(north, east, down)` in m (NED) and `(roll, pitch, yaw)` in rad (zyx Euler).
    pub eta: Vector6<f64>,
    /// `(u, v, w)` in m/s and `(p, q, r)` in rad/s, body frame, relative to the ground.
    pub nu: Vector6<f64>,
}

impl State {
    /// From plain arrays `eta = [n, e, d, phi, theta, psi]`, `nu = [u, v, w, p, q, r]`.
    pub fn from_arrays(eta: [f64; 6], nu: [f64; 6]) -> Self {
        Self {
            eta: Vector6::from(eta),
            nu: Vector6::from(nu),
        }
    }

    /// At rest at `position_ned_m` with level attitude and heading `yaw_rad`.
    pub fn at_rest(position_ned_m: [f64; 3], yaw_rad: f64) -> Self {
        let [n, e, d] = position_ned_m;
        Self::from_arrays([n, e, d, 0.0, 0.0, yaw_rad], [0.0; 6])
    }

    /// Position (north, east, down), m.
    pub fn position_ned(&self) -> Vector3<f64> {
        self.eta.fixed_rows::<3>(0).into_owned()
    }

    /// Attitude (roll, pitch, yaw), rad, unwrapped.
    pub fn attitude(&self) -> Vector3<f64> {
        self.eta.fixed_rows::<3>(3).into_owned()
    }

    /// Ground velocity in NED, m/s (`R(Theta) (u, v, w)`, Fossen (2011) eq. (2.18)).
    pub fn velocity_ned(&self) -> Vector3<f64> {
        EulerTrig::from_eta(&self.eta).rotation() * self.nu.fixed_rows::<3>(0)
    }

    /// Kinetic energy `0.5 nu^T M nu` for mass matrix `mass`, J (the energy from which Fossen
    /// (2011) Theorem 3.2 derives C).
    pub fn kinetic_energy(&self, mass: &nalgebra::Matrix6<f64>) -> f64 {
        0.5 * self.nu.dot(&(mass * self.nu))
    }

    fn is_finite(&self) -> bool {
        self.eta.iter().chain(self.nu.iter()).all(|x| x.is_finite())
    }

    /// `self + h * d` (RK4 stage).
    fn add_scaled(&self, d: &StateDot, h: f64) -> Self {
        Self {
            eta: self.eta + d.eta * h,
            nu: self.nu + d.nu * h,
        }
    }
}

/// Time derivative of a [`State`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StateDot {
    /// `eta_dot`: NED position rates, m/s, and Euler angle rates, rad/s.
    pub eta: Vector6<f64>,
    /// `nu_dot`: body accelerations, m/s^2 and rad/s^2.
    pub nu: Vector6<f64>,
}

/// One classical RK4 step of length `h` (Runge-Kutta 4th order; Fossen (2011) appendix B):
/// `f` receives the stage index 0 (t), 1 and 2 (t + h/2), 3 (t + h) and the stage state.
pub fn rk4_step(state: &State, h: f64, mut f: impl FnMut(usize, &State) -> StateDot) -> State {
    let k1 = f(0, state);
    let k2 = f(1, &state.add_scaled(&k1, 0.5 * h));
    let k3 = f(2, &state.add_scaled(&k2, 0.5 * h));
    let k4 = f(3, &state.add_scaled(&k3, h));
    State {
        eta: state.eta + (k1.eta + (k2.eta + k3.eta) * 2.0 + k4.eta) * (h / 6.0),
        nu: state.nu + (k1.nu + (k2.nu + k3.nu) * 2.0 + k4.nu) * (h / 6.0),
    }
}

/// Most RK4 sub-steps per control period.
pub const MAX_SUBSTEPS: u32 = 1000;

/// Integrator settings (serde; scenario files may embed it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct IntegratorConfig {
    /// RK4 sub-steps per control period (1..=1000; default 5).
    pub substeps: u32,
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        Self { substeps: 5 }
    }
}

/// The plant could not be built or stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// The model could not be built.
    #[error(transparent)]
    Mass(#[from] SingularMass),
    /// The current configuration is invalid.
    #[error(transparent)]
    Current(#[from] CurrentError),
    /// `substeps` is outside 1..=1000.
    #[error("integrator `substeps` = {0} is out of range (1..=1000)")]
    Substeps(u32),
    /// The control period is not finite and positive (or longer than 10 s).
    #[error("control period {0} s is out of range (0, 10]")]
    Period(f64),
    /// The initial state has a NaN or infinite component.
    #[error("initial state is not finite: {0:?}")]
    InitialState(State),
    /// Pitch reached +-90 deg, where the Euler-angle kinematics are singular.
    #[error("pitch {pitch_rad} rad at t = {time_s} s: Euler kinematics singular at +-90 deg")]
    PitchSingularity {
        /// Simulated time, s.
        time_s: f64,
        /// Pitch, rad.
        pitch_rad: f64,
    },
    /// The state became non-finite (diverged).
    #[error("plant state became non-finite at t = {time_s} s")]
    Diverged {
        /// Simulated time, s.
        time_s: f64,
    },
}

/// The truth plant: model, state, actuators, current and simulated time.
#[derive(Debug, Clone)]
pub struct Plant {
    model: Model,
    state: State,
    actuators: Actuators,
    current: OceanCurrent,
    last_current: CurrentSample,
    substeps: u32,
    time_s: f64,
}

impl Plant {
    /// Builds a plant at time 0 from checked vehicle parameters (`vehicle::load_vehicle`),
    /// the model form, integrator settings, the current and the initial state. Actuators
    /// start at rest; see [`Plant::set_actuator_position`].
    pub fn new(
        params: &VehicleParams,
        form: PlantForm,
        integrator: &IntegratorConfig,
        current: &CurrentConfig,
        initial: State,
    ) -> Result<Self, PlantError> {
        let model = Model::new(params, form)?;
        let current = OceanCurrent::new(current)?;
        Self::from_parts(
            model,
            ActuatorLimits::from_params(params),
            integrator,
            current,
            initial,
        )
    }

    /// Builds a plant from an explicit model (e.g. a reduced model in a test).
    pub fn from_parts(
        model: Model,
        limits: ActuatorLimits,
        integrator: &IntegratorConfig,
        mut current: OceanCurrent,
        initial: State,
    ) -> Result<Self, PlantError> {
        if !(1..=MAX_SUBSTEPS).contains(&integrator.substeps) {
            return Err(PlantError::Substeps(integrator.substeps));
        }
        if !initial.is_finite() {
            return Err(PlantError::InitialState(initial));
        }
        let last_current = current.sample(0.0);
        Ok(Self {
            model,
            state: initial,
            actuators: Actuators::new(limits),
            current,
            last_current,
            substeps: integrator.substeps,
            time_s: 0.0,
        })
    }

    /// Integrates one control period of `period_s` with `demand` held (zero-order hold).
    /// On error the plant keeps the state of the last good sub-step.
    pub fn step(&mut self, demand: &ActuatorDemand, period_s: f64) -> Result<(), PlantError> {
        if !(period_s.is_finite() && period_s > 0.0 && period_s <= 10.0) {
            return Err(PlantError::Period(period_s));
        }
        self.actuators.set_demand(demand);
        let h = period_s / f64::from(self.substeps);
        let t_start = self.time_s;
        for k in 0..self.substeps {
            let t0 = t_start + f64::from(k) * h;
            let a0 = self.actuators.position();
            let a1 = self.actuators.advance(h);
            let acts = [a0, a0.lerp(&a1, 0.5), a1];
            let cur = self.current.step_samples(t0, h);
            let model = &self.model;
            // Stage 0 at t0, stages 1-2 at t0 + h/2, stage 3 at t0 + h.
            let stage_time = |i: usize| i.div_ceil(2).min(2);
            let next = rk4_step(&self.state, h, |i, s| {
                let j = stage_time(i);
                derivative(model, s, &acts[j], &cur[j])
            });
            self.time_s = t0 + h;
            self.last_current = cur[2];
            if !next.is_finite() {
                return Err(PlantError::Diverged {
                    time_s: self.time_s,
                });
            }
            if next.eta[4].cos().abs() < 1e-3 {
                return Err(PlantError::PitchSingularity {
                    time_s: self.time_s,
                    pitch_rad: next.eta[4],
                });
            }
            self.state = next;
        }
        self.time_s = t_start + period_s;
        Ok(())
    }

    /// The current state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Replaces the state (e.g. a scenario's initial condition after construction).
    pub fn set_state(&mut self, state: State) -> Result<(), PlantError> {
        if !state.is_finite() {
            return Err(PlantError::InitialState(state));
        }
        self.state = state;
        Ok(())
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The model in use.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Actuator positions now.
    pub fn actuator_position(&self) -> ActuatorPosition {
        self.actuators.position()
    }

    /// The actuators (positions, accepted demand, non-finite demand counters).
    pub fn actuators(&self) -> &Actuators {
        &self.actuators
    }

    /// Sets the actuator positions directly (initial condition, e.g. cruising RPM).
    pub fn set_actuator_position(&mut self, p: ActuatorPosition) {
        self.actuators.set_position(p);
    }

    /// The current over ground at the present time, m/s NED.
    pub fn current_ned(&self) -> Vector3<f64> {
        self.last_current.velocity_ned_mps
    }

    /// Water-relative body velocity `nu_r` now (Fossen (2011) section 8.3).
    pub fn relative_velocity(&self) -> Vector6<f64> {
        let rot = EulerTrig::from_eta(&self.state.eta).rotation();
        dynamics::relative_velocity(&rot, &self.state.nu, &self.last_current.velocity_ned_mps)
    }

    /// Thrust now, N (`T = K_n n|n|`).
    pub fn thrust_n(&self) -> f64 {
        crate::actuators::thrust_n(self.model.thrust_per_rpm2, self.actuators.position().rpm)
    }
}
