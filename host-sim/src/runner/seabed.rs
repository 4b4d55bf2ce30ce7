//! The seabed under the vehicle during a run: its depth there, and the end of the run as a
//! failure on contact or when the vehicle leaves the grid.

use crate::seabed::SeabedGrid;
use anyhow::{bail, Result};

/// Depth of the seabed under the vehicle at `eta` (NED position, Euler angles) at time `t_s`,
/// m; an error (the run fails) on contact (the vehicle's origin at or below the seabed) or
/// outside the grid.
pub(super) fn under(grid: &SeabedGrid, t_s: f64, eta: &[f64; 6]) -> Result<f64> {
    let (n, e, d) = (eta[0], eta[1], eta[2]);
    let depth = match grid.depth_at(n, e) {
        Ok(z) => z,
        Err(err) => bail!("seabed: the vehicle left the seabed grid at t = {t_s:.1} s: {err}"),
    };
    if d >= depth {
        bail!(
            "seabed contact at t = {t_s:.1} s: the vehicle at north {n:.1} m, east {e:.1} m, \
             depth {d:.2} m reached the seabed ({depth:.2} m deep there)"
        );
    }
    Ok(depth)
}
