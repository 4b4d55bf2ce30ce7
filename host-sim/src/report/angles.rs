//! Angle helpers shared by the summary and the plots.

use std::f64::consts::PI;

/// Wraps an angle to [-pi, pi), radians.
pub fn wrap(angle_rad: f64) -> f64 {
    (angle_rad + PI).rem_euclid(2.0 * PI) - PI
}

/// Removes the 2 pi jumps between consecutive angles (radians): each output differs from the
/// previous one by the wrapped difference of the inputs. A non-finite angle is passed through
/// and restarts the unwrapping at the next finite one.
pub fn unwrap(angles_rad: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    let mut previous: Option<(f64, f64)> = None; // (raw, unwrapped)
    for a in angles_rad {
        let u = match previous {
            Some((raw, unwrapped)) if a.is_finite() && unwrapped.is_finite() => {
                unwrapped + wrap(a - raw)
            }
            _ => a,
        };
        out.push(u);
        previous = Some((a, u));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrapping_removes_jumps_and_wrap_is_periodic() {
        let raw = [3.0, 3.1, -3.1, -3.0, 3.1];
        let u = unwrap(raw.iter().copied());
        let expected = [3.0, 3.1, 2.0 * PI - 3.1, 2.0 * PI - 3.0, 3.1];
        for (a, b) in u.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12, "{u:?}");
        }
        for k in -3..=3 {
            let a = 0.3 + f64::from(k) * 2.0 * PI;
            assert!((wrap(a) - 0.3).abs() < 1e-12);
        }
        assert!((wrap(PI) + PI).abs() < 1e-12);
    }
}
