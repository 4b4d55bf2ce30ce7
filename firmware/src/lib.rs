//! 3-D cross-track autopilot for underactuated AUVs: Line-of-Sight guidance and two
//! sliding-mode controllers designed by pole placement and a zero-eigenvalue sliding surface.
//!
//! Method: E. Børhaug and K. Y. Pettersen, "Cross-track control for underactuated autonomous
//! vehicles", Proceedings of the 44th IEEE Conference on Decision and Control (CDC), 2005;
//! how this crate implements it: docs/design.md, deviations from it: docs/deviations.md.
#![no_std]
// `deny`, not `forbid`: `math::sqrt` is the one `allow`ed exception (the FPU's `vsqrt.f32`).
#![deny(unsafe_code)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::cast_possible_truncation,
        clippy::cast_possible_wrap,
        clippy::cast_sign_loss
    )
)]
#![warn(missing_docs)]

pub mod autopilot;
pub mod config;
pub mod control;
pub mod gains;
pub mod guidance;
pub mod link;
pub mod math;
pub mod model;
pub mod navigation;
pub mod pwm;

pub use autopilot::{Autopilot, AutopilotError, Replies};
pub use config::{AutopilotConfig, DEFAULT_TUNING};
