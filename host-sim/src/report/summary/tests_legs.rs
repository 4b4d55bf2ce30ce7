//! The per-leg table against hand-built multi-leg runs with known answers.

use super::test_support::{close, ctx_path};
use super::*;

/// One sample per second: leg index, y, z and yaw in degrees.
fn samples(rows: &[(u32, f64, f64, f64)]) -> Vec<Sample> {
    rows.iter()
        .enumerate()
        .map(|(i, &(leg, y, z, yaw_deg))| Sample {
            t_s: i as f64,
            active_leg: leg,
            cross_track_m: y,
            vertical_track_m: z,
            yaw_rad: yaw_deg.to_radians(),
            ..Sample::default()
        })
        .collect()
}

/// North 100 m, then east 100 m: a 90 deg turn to starboard at t = 10 s.
fn two_leg_run() -> Vec<Sample> {
    let leg0_y = [5.0, 3.0, 1.0, -0.2, -0.4, -0.1, 0.1, 0.05, 0.0, 0.0];
    let leg1_y = [8.0, 4.0, 0.0, -1.5, -2.0, -1.2, -0.6, -0.3, 0.2, 0.1];
    let leg1_z = [1.0, -0.7];
    let leg1_yaw = [0.0, 30.0, 60.0, 90.0, 102.0, 95.0, 90.0];
    let mut rows: Vec<(u32, f64, f64, f64)> = leg0_y.iter().map(|&y| (0, y, 0.0, 0.0)).collect();
    rows.extend((0..20).map(|i| {
        (
            1,
            leg1_y.get(i).copied().unwrap_or(0.0),
            leg1_z.get(i).copied().unwrap_or(0.0),
            leg1_yaw.get(i).copied().unwrap_or(90.0),
        )
    }));
    samples(&rows)
}

fn two_leg_path() -> Vec<[f64; 3]> {
    vec![[0.0, 0.0, 10.0], [100.0, 0.0, 10.0], [100.0, 100.0, 10.0]]
}

#[test]
fn two_leg_run_has_the_hand_computed_leg_figures() {
    let s = summarize(&two_leg_run(), &ctx_path(&[(0.0, 1.5)], two_leg_path()));
    // Whole-run figures would mix the two legs' errors: left out.
    assert_eq!(s.cross_track, None);
    assert_eq!(s.vertical_track, None);
    assert_eq!(s.speed_settling, None);
    assert_eq!(s.legs.len(), 2);
    let (a, b) = (s.legs[0], s.legs[1]);
    assert_eq!((a.leg, a.start_s, a.switch_s), (0, 0.0, Some(10.0)));
    assert_eq!((b.leg, b.start_s, b.switch_s), (1, 10.0, None));

    // Leg 0: arrives from +y, largest excursion to -y is 0.4 m. |y| < 0.5 m from the
    // crossing between t = 2 (1.0 m) and 3 (0.2 m): 2 + 0.5 / 0.8 = 2.625 s. RMS over
    // t = 3..9 (7 samples): sqrt((0.04 + 0.16 + 0.01 + 0.01 + 0.0025) / 7).
    assert_eq!(a.cross_track.at_switch_m, 5.0);
    assert!((a.cross_track.overshoot_m - 0.4).abs() < 1e-12);
    assert!(close(a.cross_track.time_below_0_5m_s, 2.625, 1e-12));
    assert!(close(
        a.cross_track.rms_after_convergence_m,
        (0.2225_f64 / 7.0).sqrt(),
        1e-12
    ));
    // z = 0 on leg 0: converged from the start, no overshoot, RMS 0.
    assert_eq!(a.vertical_track.time_below_0_5m_s, Some(0.0));
    assert_eq!(a.vertical_track.overshoot_m, 0.0);
    assert_eq!(a.vertical_track.rms_after_convergence_m, Some(0.0));
    // No turn onto leg 0.
    assert_eq!((a.course_change_deg, a.heading_overshoot_deg), (None, None));

    // Leg 1: arrives at y = +8 m, overshoots to -2 m. Back under 0.5 m between t = 16
    // (-0.6) and 17 (-0.3): 16 + 0.1 / 0.3 s, i.e. 6.333 s after the switch at 10 s. RMS
    // over t = 17..29 (13 samples: -0.3, 0.2, 0.1 and zeros).
    assert_eq!(b.cross_track.at_switch_m, 8.0);
    assert!((b.cross_track.overshoot_m - 2.0).abs() < 1e-12);
    assert!(close(b.cross_track.time_below_0_5m_s, 19.0 / 3.0, 1e-9));
    assert!(close(
        b.cross_track.rms_after_convergence_m,
        (0.14_f64 / 13.0).sqrt(),
        1e-12
    ));
    // z: +1 m at the switch, -0.7 m next (overshoot), then 0: under 0.5 m at
    // 11 + 0.2 / 0.7 s, 1.2857 s after the switch.
    assert!((b.vertical_track.overshoot_m - 0.7).abs() < 1e-12);
    assert!(close(
        b.vertical_track.time_below_0_5m_s,
        1.0 + 0.2 / 0.7,
        1e-9
    ));
    assert_eq!(b.vertical_track.rms_after_convergence_m, Some(0.0));
    // Turn +90 deg; the heading reaches 102 deg: 12 deg past the new azimuth.
    assert!(close(b.course_change_deg, 90.0, 1e-9));
    assert!(close(b.heading_overshoot_deg, 12.0, 1e-9));
}

#[test]
fn heading_overshoot_unwraps_through_180_and_follows_the_turn_direction() {
    // Legs at 170, -170 (a +20 deg turn through south) and 170 deg again (-20 deg).
    let at = |deg: f64, from: [f64; 3]| {
        let r = deg.to_radians();
        [from[0] + 100.0 * r.cos(), from[1] + 100.0 * r.sin(), 10.0]
    };
    let w0 = [0.0, 0.0, 10.0];
    let w1 = at(170.0, w0);
    let w2 = at(-170.0, w1);
    let w3 = at(170.0, w2);
    let rows = [
        (0, 0.0, 0.0, 170.0),
        (0, 0.0, 0.0, 170.0),
        // Leg 1: through 180 to -165 (195 unwrapped): 5 deg past -170 (190).
        (1, 0.0, 0.0, 170.0),
        (1, 0.0, 0.0, 180.0),
        (1, 0.0, 0.0, -165.0),
        (1, 0.0, 0.0, -170.0),
        // Leg 2: back through 180 to 167: 3 deg past 170 turning to port.
        (2, 0.0, 0.0, -170.0),
        (2, 0.0, 0.0, 175.0),
        (2, 0.0, 0.0, 167.0),
        (2, 0.0, 0.0, 170.0),
    ];
    let s = summarize(&samples(&rows), &ctx_path(&[], vec![w0, w1, w2, w3]));
    assert_eq!(s.legs.len(), 3);
    assert!(close(s.legs[1].course_change_deg, 20.0, 1e-9));
    assert!(close(s.legs[1].heading_overshoot_deg, 5.0, 1e-9));
    assert!(close(s.legs[2].course_change_deg, -20.0, 1e-9));
    assert!(close(s.legs[2].heading_overshoot_deg, 3.0, 1e-9));
    assert_eq!(s.legs[1].switch_s, Some(6.0));
}

#[test]
fn heading_that_stops_short_of_the_new_azimuth_has_no_overshoot() {
    // A collinear second leg has no turn (None); a third turning 90 deg to port whose
    // heading only reaches -80 deg has overshoot 0.
    let path = vec![
        [0.0, 0.0, 10.0],
        [100.0, 0.0, 10.0],
        [200.0, 0.0, 20.0],
        [200.0, -100.0, 20.0],
    ];
    let rows = [
        (0, 0.0, 0.0, 0.0),
        (1, 0.0, 0.0, 3.0),
        (1, 0.0, 0.0, -3.0),
        (2, 0.0, 0.0, 0.0),
        (2, 0.0, 0.0, -80.0),
    ];
    let s = summarize(&samples(&rows), &ctx_path(&[], path));
    assert_eq!(s.legs[1].course_change_deg, None);
    assert_eq!(s.legs[1].heading_overshoot_deg, None);
    assert!(close(s.legs[2].course_change_deg, -90.0, 1e-9));
    assert_eq!(s.legs[2].heading_overshoot_deg, Some(0.0));
}

#[test]
fn leg_that_ends_outside_the_band_never_converged() {
    let rows = [(0, 3.0, 0.0, 0.0), (0, 0.2, 0.0, 0.0), (0, 0.9, 0.0, 0.0)];
    let s = summarize(&samples(&rows), &ctx_path(&[], two_leg_path()));
    // One stretch: the whole-run figures are there, and the leg did not converge.
    assert!(s.cross_track.is_some() && s.speed_settling.is_some());
    assert_eq!(s.legs[0].cross_track.time_below_0_5m_s, None);
    assert_eq!(s.legs[0].cross_track.rms_after_convergence_m, None);
    assert_eq!(s.legs[0].switch_s, None);
}

#[test]
fn switch_times_and_stretches() {
    let s = samples(&[
        (0, 0.0, 0.0, 0.0),
        (0, 0.0, 0.0, 0.0),
        (1, 0.0, 0.0, 0.0),
        (3, 0.0, 0.0, 0.0),
        (3, 0.0, 0.0, 0.0),
    ]);
    assert_eq!(legs::leg_stretches(&s), vec![0..2, 2..3, 3..5]);
    assert_eq!(leg_switch_times_s(&s), vec![2.0, 3.0]);
    assert!(legs::leg_stretches(&[]).is_empty());
}

#[test]
fn multi_leg_table_shows_the_legs_and_no_whole_run_block() {
    let s = summarize(&two_leg_run(), &ctx_path(&[(0.0, 1.5)], two_leg_path()));
    let table = print_table(&s);
    println!("{table}");
    assert!(!table.contains("path error"), "{table}");
    assert!(!table.contains("speed step"), "{table}");
    assert!(table.contains("scenario test (dir/test.toml)"), "{table}");
    let leg1 = table
        .lines()
        .find(|l| l.starts_with("1 "))
        .expect("a row for leg 1");
    for cell in ["10.00", "90.0", "12.00", "2.000", "6.33", "0.700", "1.29"] {
        assert!(leg1.contains(cell), "{cell} in {leg1}");
    }
    for block in table.trim_end().split("\n\n").skip(1) {
        let widths: Vec<usize> = block.lines().map(|l| l.chars().count()).collect();
        assert!(widths.windows(2).all(|w| w[0] == w[1]), "{block}");
    }
}
