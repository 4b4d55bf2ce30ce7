//! Multi-leg missions: circular-arc fillets between legs (firmware `guidance::turn`).
//!
//! Each turn is measured from the switch (the sample where the reported leg index advances,
//! at the wheel-over point) to the next switch, on the new leg's line computed here from the
//! way-points (not from the firmware's own errors): cross-track overshoot past the line,
//! heading overshoot past the new leg's azimuth, and the time after the switch from which
//! |y| stays below 0.5 m.
//!
//! Longer run with plots: `host-sim run host-sim/scenarios/mission-turns.toml`.

use firmware::guidance::{Turn, TurnLimits};
use host_sim::report::Sample;
use host_sim::runner::RunOutput;
use host_sim::scenario::{scenarios_dir, Scenario, WaypointConfig};
use integration_tests::run_captured;
use std::f64::consts::PI;

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

fn azimuth(a: &WaypointConfig, b: &WaypointConfig) -> f64 {
    let (p, q) = (a.position_ned_m, b.position_ned_m);
    (q[1] - p[1]).atan2(q[0] - p[0])
}

/// Figures of one turn.
#[derive(Debug)]
struct TurnFigures {
    /// Index of the new leg.
    leg: usize,
    /// Course change, deg (+ right).
    change_deg: f64,
    switch_s: f64,
    /// Cross-track excursion past the new leg's line (away from the approach side), m.
    cross_overshoot_m: f64,
    /// Heading past the new leg's azimuth in the turn direction, deg.
    heading_overshoot_deg: f64,
    /// From this time after the switch on |y| < 0.5 m until the next switch, s.
    settle_s: f64,
    /// Largest steering-rudder deflection against the turn within 15 s of the switch, deg
    /// (the turn's sign taken from the mean deflection on the arc).
    wrong_way_rudder_deg: f64,
    /// Largest |z| on the new leg from 30 s after the switch, m (firmware-independent:
    /// vertical distance to the leg line).
    late_abs_z_m: f64,
}

fn turn_figures(out: &RunOutput, wps: &[WaypointConfig]) -> Vec<TurnFigures> {
    let s = &out.samples;
    let mut figures = Vec::new();
    for leg in 1..wps.len() - 1 {
        let Some(i0) = s.iter().position(|x| x.active_leg as usize == leg) else {
            continue;
        };
        let i1 = s
            .iter()
            .position(|x| x.active_leg as usize > leg)
            .unwrap_or(s.len());
        let window = &s[i0..i1];
        let (a, b) = (&wps[leg], &wps[leg + 1]);
        let (c_in, c_out) = (azimuth(&wps[leg - 1], a), azimuth(a, b));
        let change = wrap(c_out - c_in);
        let sign = change.signum();
        let p = a.position_ned_m;
        let q = b.position_ned_m;
        let h = (q[0] - p[0]).hypot(q[1] - p[1]);
        // Right normal of the new leg and its depth profile.
        let cross =
            |x: &Sample| (x.north_m - p[0]) * -c_out.sin() + (x.east_m - p[1]) * c_out.cos();
        let depth_err = |x: &Sample| {
            let along = (x.north_m - p[0]) * c_out.cos() + (x.east_m - p[1]) * c_out.sin();
            x.down_m - (p[2] + (q[2] - p[2]) * (along / h).clamp(0.0, 1.0))
        };
        let t0 = window[0].t_s;
        let cross_overshoot_m = window.iter().map(|x| -sign * cross(x)).fold(0.0, f64::max);
        let heading_overshoot_deg = window
            .iter()
            .map(|x| sign * wrap(x.yaw_rad - c_out))
            .fold(0.0, f64::max)
            .to_degrees();
        let settle_s = window
            .iter()
            .rposition(|x| cross(x).abs() >= 0.5)
            .map_or(0.0, |k| {
                window.get(k + 1).map_or(f64::INFINITY, |x| x.t_s - t0)
            });
        let arc: Vec<_> = window.iter().filter(|x| x.t_s - t0 < 15.0).collect();
        let mean_rudder = arc.iter().map(|x| x.delta_s_rad).sum::<f64>() / arc.len() as f64;
        let wrong_way_rudder_deg = arc
            .iter()
            .map(|x| -mean_rudder.signum() * x.delta_s_rad)
            .fold(0.0, f64::max)
            .to_degrees();
        let late_abs_z_m = window
            .iter()
            .filter(|x| x.t_s - t0 > 30.0)
            .map(|x| depth_err(x).abs())
            .fold(0.0, f64::max);
        figures.push(TurnFigures {
            leg,
            change_deg: change.to_degrees(),
            switch_s: t0,
            cross_overshoot_m,
            heading_overshoot_deg,
            settle_s,
            wrong_way_rudder_deg,
            late_abs_z_m,
        });
    }
    figures
}

fn unwrapped_heading(out: &RunOutput) -> Vec<f64> {
    let mut acc = Vec::with_capacity(out.samples.len());
    let mut last: Option<(f64, f64)> = None;
    for x in &out.samples {
        let u = match last {
            None => x.yaw_rad,
            Some((raw, un)) => un + wrap(x.yaw_rad - raw),
        };
        last = Some((x.yaw_rad, u));
        acc.push(u);
    }
    acc
}

fn mission_turns() -> Scenario {
    Scenario::load(scenarios_dir().join("mission-turns.toml")).expect("shipped scenario loads")
}

#[test]
fn mission_with_turns_both_ways_and_a_climb_arrives_on_each_new_leg() {
    let s = mission_turns();
    let out = run_captured(&s).expect("runs");
    let wps = &s.mission.waypoints;
    let figs = turn_figures(&out, wps);
    for f in &figs {
        println!("{f:?}");
    }
    assert_eq!(figs.len(), 3, "every turn flown");
    assert!(figs.iter().any(|f| f.change_deg > 0.0) && figs.iter().any(|f| f.change_deg < 0.0));
    // Measured: cross-track overshoot 0.005 / 0.005 / 0.005 m, heading overshoot 0.22 / 0.25
    // / 0.38 deg, |y| < 0.5 m from 27.4 / 27.3 / 26.9 s after the switch (the wheel-over
    // point minus the 10.6 m course lead: the arc alone takes 21.8 s at R = 20.8 m).
    for f in &figs {
        assert!(f.cross_overshoot_m <= 2.0, "{f:?}");
        assert!(f.heading_overshoot_deg <= 10.0, "{f:?}");
        assert!(f.settle_s < 30.0, "{f:?}");
        // Not fixed here (the yaw controller's initial wrong-way rudder, its own issue):
        // measured 10.0 deg against the turn in the first seconds (main: 5 deg); a guard.
        assert!(f.wrong_way_rudder_deg < 12.0, "{f:?}");
        // Depth on the new leg from 30 s after the switch (the climb leg is leg 1): measured
        // 0.48 / 0.70 / 0.03 m.
        assert!(f.late_abs_z_m < 1.0, "{f:?}");
    }
    assert_eq!(figs.iter().map(|f| f.leg).collect::<Vec<_>>(), [1, 2, 3]);
    assert!(figs
        .windows(2)
        .all(|w| w[1].switch_s > w[0].switch_s + 60.0));
    // Legs in order, and the mission completes.
    let legs: Vec<u32> = out.samples.iter().map(|x| x.active_leg).collect();
    assert!(
        legs.windows(2).all(|w| w[1] == w[0] || w[1] == w[0] + 1),
        "legs out of order"
    );
    assert_eq!(legs.last().copied(), Some(3));
    assert_eq!(
        out.last_telemetry.map(|t| t.mode),
        Some(protocol::Mode::Complete)
    );
    // No full yaw turn: the planned heading runs from -90 to +90 deg (north, east, north,
    // west); the unwrapped heading stays within that plus the overshoot bound.
    let psi = unwrapped_heading(&out);
    let (lo, hi) = psi
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), x| (l.min(*x), h.max(*x)));
    println!(
        "unwrapped heading {:.1} .. {:.1} deg",
        lo.to_degrees(),
        hi.to_degrees()
    );
    assert!(lo.to_degrees() > -100.0 && hi.to_degrees() < 100.0);
}

/// Largest |y| on the line of leg `leg` between `from_m` and `to_m` along it, and the
/// cross-track overshoot past the line anywhere on it.
fn line_errors(
    out: &RunOutput,
    wps: &[WaypointConfig],
    leg: usize,
    from_m: f64,
    to_m: f64,
) -> (f64, f64) {
    let (p, q) = (wps[leg].position_ned_m, wps[leg + 1].position_ned_m);
    let c = (q[1] - p[1]).atan2(q[0] - p[0]);
    let approach = wrap(c - azimuth(&wps[leg - 1], &wps[leg])).signum();
    let mut worst = (0.0f64, 0.0f64);
    for x in out.samples.iter().filter(|x| x.active_leg as usize == leg) {
        let along = (x.north_m - p[0]) * c.cos() + (x.east_m - p[1]) * c.sin();
        let y = (x.north_m - p[0]) * -c.sin() + (x.east_m - p[1]) * c.cos();
        if (from_m..to_m).contains(&along) {
            worst.0 = worst.0.max(y.abs());
        }
        worst.1 = worst.1.max(-approach * y);
    }
    worst
}

#[test]
fn lawnmower_lines_50_m_apart_start_on_the_line() {
    // Two 90 deg turns 50 m apart at each end of 300 m lines, at 1.5 m/s and at 4 kn.
    // Measured (main, 1.5 m/s: the first 60-90 m of each line up to 15 m off):
    // - 1.5 m/s: R = 20.8 m fits (T = 20.8 m <= 25 m); from T to 90 m along each line
    //   |y| <= 0.281 m, overshoot 0.006 m.
    // - 2.058 m/s: R = 28.6 m does not fit and shrinks to 25 m (T = half the 50 m leg, no
    //   straight between the arcs): the vehicle lags the tighter arc and reaches the line
    //   late: |y| <= 4.40 m from T to 90 m, no overshoot, |y| < 0.5 m 34 s after the
    //   second turn's switch.
    for (speed, max_y_bound) in [(1.5, 0.5), (2.058, 5.0)] {
        let mut s = mission_turns();
        s.initial.velocity_body_mps = [speed, 0.0, 0.0];
        s.duration_s = 1400.0 / speed;
        let pts = [
            [0.0, 0.0],
            [300.0, 0.0],
            [300.0, 50.0],
            [0.0, 50.0],
            [0.0, 100.0],
            [300.0, 100.0],
        ];
        s.mission.waypoints = pts
            .iter()
            .map(|p| WaypointConfig {
                position_ned_m: [p[0], p[1], 100.0],
                speed_mps: speed,
                altitude_m: None,
            })
            .collect();
        let out = run_captured(&s).expect("runs");
        let wps = &s.mission.waypoints;
        for f in turn_figures(&out, wps) {
            println!("{speed} m/s: {f:?}");
        }
        // The long lines after the two turns: legs 2 and 4. The planned fillet's tangent
        // length (firmware geometry) marks where the line itself starts.
        let limits = TurnLimits::from_config(&firmware::AutopilotConfig::default());
        let p = |k: usize| wps[k].position_ned_m.map(|x| x as f32);
        let turn = Turn::new(p(1), p(2), p(3), limits.radius_m(speed as f32)).expect("fillet");
        let t_m = f64::from(turn.tangent_m);
        println!("{speed} m/s: R {:.2} m, T {t_m:.2} m", turn.radius_m);
        for leg in [2, 4] {
            let (max_y, over) = line_errors(&out, wps, leg, t_m, 90.0);
            println!(
                "{speed} m/s, line {leg}: max |y| T..90 m {max_y:.3} m, overshoot {over:.3} m"
            );
            assert!(
                max_y < max_y_bound && over < 0.5,
                "{speed} m/s leg {leg}: {max_y} {over}"
            );
        }
        assert_eq!(
            out.last_telemetry.map(|t| t.mode),
            Some(protocol::Mode::Complete)
        );
    }
}
