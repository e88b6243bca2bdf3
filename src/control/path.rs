//! The path along the surface once in contact: a straight line in the nominal tangent
//! plane, travelled from rest up to a cruise speed and back to rest. Each change of speed
//! is a quintic blend, `v(t) = V (10 u^3 - 15 u^4 + 6 u^5)` with `u = t / T_b`, so that
//! the acceleration starts and ends at zero and the jerk stays bounded: the path itself
//! excites the force loop as little as a path can.

use nalgebra::Vector3;

/// A straight path and its time law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Path {
    /// Unit direction, in the nominal tangent plane, world.
    pub direction: Vector3<f64>,
    /// Length, m.
    pub distance: f64,
    /// Cruise speed, m/s.
    pub speed: f64,
    /// Duration of each blend, s.
    pub blend: f64,
    /// Start, s after first contact.
    pub start: f64,
}

/// Where the tool should be along a path at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathPoint {
    /// Displacement from where the motion started, world, m.
    pub offset: Vector3<f64>,
    /// Its rate, m/s.
    pub velocity: Vector3<f64>,
    /// Its acceleration, m/s^2.
    pub acceleration: Vector3<f64>,
}

impl Path {
    /// Arc length, speed and acceleration along the path at `t` s after first contact.
    pub fn profile(&self, t: f64) -> (f64, f64, f64) {
        let (v, tb) = (self.speed, self.blend);
        let cruise = self.distance / v - tb;
        let t = t - self.start;
        // the blend from rest: s = V T_b (5/2 u^4 - 3 u^5 + u^6)
        let up = |u: f64| {
            let u = u.clamp(0.0, 1.0);
            let (u2, u3) = (u * u, u * u * u);
            (
                v * tb * u2 * u2 * (2.5 - 3.0 * u + u2),
                v * u3 * (10.0 - 15.0 * u + 6.0 * u2),
                v / tb * 30.0 * u2 * (1.0 - u) * (1.0 - u),
            )
        };
        if t <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if t < tb {
            up(t / tb)
        } else if t <= tb + cruise {
            (v * tb / 2.0 + v * (t - tb), v, 0.0)
        } else {
            // the blend to rest mirrors the blend from rest about the path's end
            let (s, sd, sdd) = up((2.0 * tb + cruise - t) / tb);
            (self.distance - s, sd, -sdd)
        }
    }

    /// The displacement, velocity and acceleration at `t` s after first contact.
    pub fn at(&self, t: f64) -> PathPoint {
        let (s, sd, sdd) = self.profile(t);
        PathPoint {
            offset: self.direction * s,
            velocity: self.direction * sd,
            acceleration: self.direction * sdd,
        }
    }

    /// The cruise at constant speed, `(from, to)` in s after first contact.
    pub fn cruise(&self) -> (f64, f64) {
        let from = self.start + self.blend;
        (from, self.start + self.distance / self.speed)
    }

    /// When the tool is at rest again at the path's end, s after first contact.
    pub fn end(&self) -> f64 {
        self.cruise().1 + self.blend
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_and_ends_at_rest_and_its_derivatives_agree() {
        let p = Path {
            direction: Vector3::x(),
            distance: 0.1,
            speed: 0.05,
            blend: 0.2,
            start: 0.5,
        };
        assert_eq!(p.profile(0.3), (0.0, 0.0, 0.0));
        let end = 0.5 + 0.1 / 0.05 + 0.2;
        let (s, sd, sdd) = p.profile(end);
        assert!((s - 0.1).abs() < 1e-15 && sd.abs() < 1e-15 && sdd.abs() < 1e-12);
        assert_eq!(p.profile(end + 1.0), p.profile(end));
        assert_eq!(p.cruise(), (0.7, 2.5));
        assert_eq!(p.end(), end);
        let (s, sd, sdd) = p.profile(1.6);
        assert!((s - (0.05 * 0.1 + 0.05 * 0.9)).abs() < 1e-15 && (sd, sdd) == (0.05, 0.0));
        // the derivatives are those of the position, across every joint of the pieces
        let h = 1e-6;
        for t in [0.55, 0.6, 0.7, 0.7 + 1e-3, 1.5, 2.5 - 1e-3, 2.5, 2.6, 2.65] {
            let (_, sd, sdd) = p.profile(t);
            let d1 = (p.profile(t + h).0 - p.profile(t - h).0) / (2.0 * h);
            let d2 = (p.profile(t + h).1 - p.profile(t - h).1) / (2.0 * h);
            assert!((d1 - sd).abs() < 1e-8, "{t}: {d1} vs {sd}");
            assert!((d2 - sdd).abs() < 1e-5, "{t}: {d2} vs {sdd}");
        }
        // the acceleration is continuous: zero at both ends of each blend
        for t in [0.5, 0.7, 2.5, 2.7] {
            assert!(p.profile(t).2.abs() < 1e-12, "{t}");
        }
    }
}
