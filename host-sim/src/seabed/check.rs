//! A scenario's seabed, DVL and altitude legs, checked by the loader before the run: the
//! grid loads, the start, every way-point and every leg (sampled eight times per cell) lie
//! inside it over data, the start and every depth way-point are above the seabed, and
//! altitude legs only appear with a seabed. Each message names the field, the value and the
//! seabed's own error (file, row and column, extent).

use super::SeabedGrid;
use crate::scenario::Scenario;
use std::sync::Arc;

/// Checks and loads the seabed into `s.seabed_grid` (module doc).
pub fn prepare(s: &mut Scenario) -> Result<(), String> {
    s.dvl.check()?;
    let Some(cfg) = &s.seabed else {
        if let Some((i, a)) = s
            .mission
            .waypoints
            .iter()
            .enumerate()
            .find_map(|(i, w)| w.altitude_m.map(|a| (i, a)))
        {
            return Err(format!(
                "mission.waypoints[{i}].altitude_m = {a} needs a [seabed] (the DVL measures \
                 the altitude over it)"
            ));
        }
        return Ok(());
    };
    let grid = cfg.load(&s.base_dir).map_err(|e| match e {
        super::SeabedError::Source { .. } => e.to_string(),
        _ => format!("seabed: {e}"),
    })?;
    let p = s.initial.position_ned_m;
    above(&grid, "initial.position_ned_m", p)?;
    for (i, w) in s.mission.waypoints.iter().enumerate() {
        let field = format!("mission.waypoints[{i}].position_ned_m");
        let depth = depth(&grid, &field, w.position_ned_m)?;
        if w.altitude_m.is_none() && w.position_ned_m[2] >= depth {
            return Err(format!(
                "{field}[2] = {} is at or below the seabed ({depth} m deep there)",
                w.position_ned_m[2]
            ));
        }
    }
    for (i, leg) in s.mission.waypoints.windows(2).enumerate() {
        let (a, b) = (leg[0].position_ned_m, leg[1].position_ned_m);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        // Eight samples per cell: a leg cannot cross a cell's neighbourhood unseen.
        let n = (8.0 * len / grid.cell_size_m()).ceil().max(1.0) as usize;
        for k in 1..n {
            let t = k as f64 / n as f64;
            let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), 0.0];
            let field = format!("mission leg {i} (waypoints[{i}] to [{}])", i + 1);
            depth(&grid, &field, q)?;
        }
    }
    s.seabed_grid = Some(Arc::new(grid));
    Ok(())
}

fn depth(grid: &SeabedGrid, field: &str, p: [f64; 3]) -> Result<f64, String> {
    grid.depth_at(p[0], p[1])
        .map_err(|e| format!("{field} = [{}, {}, {}]: seabed {e}", p[0], p[1], p[2]))
}

fn above(grid: &SeabedGrid, field: &str, p: [f64; 3]) -> Result<(), String> {
    let d = depth(grid, field, p)?;
    if p[2] >= d {
        return Err(format!(
            "{field}[2] = {} is at or below the seabed ({d} m deep there)",
            p[2]
        ));
    }
    Ok(())
}
