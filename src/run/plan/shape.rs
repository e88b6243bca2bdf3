//! The surface's shape as the tool meets it: the height of the undeformed surface under
//! the tool's centre, along the path.
//!
//! - A sphere of radius `r` crossing a step of height `h` rolls over its corner:
//!   climbing, its centre rises on a circle of radius `r` about the corner, from
//!   `sqrt(2 r h - h^2)` before the line to the line; falling, it rolls down the same arc
//!   after the line.
//! - On a convex cylinder of radius `R` whose top the path starts on, the sphere's centre
//!   moves on a circle of radius `R + r` about the cylinder's axis: `s` along the path
//!   from the top, it lies `R + r - sqrt((R + r)^2 - s^2)` lower.
//!
//! A tool of any other shape gets no profile (the plan leaves the shape out of the
//! prediction).

/// The surface under the tool along the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SurfaceProfile {
    /// A step.
    Step(EdgeProfile),
    /// A convex cylinder whose top the path starts on.
    Cylinder {
        /// Its radius, m.
        radius: f64,
        /// The tool's radius, m.
        tool: f64,
    },
}

impl SurfaceProfile {
    /// The height of the surface under the tool at path position `s`, and its first and
    /// second derivatives along the path (`z`, `dz/ds`, `d2z/ds2`).
    pub fn at(&self, s: f64) -> (f64, f64, f64) {
        match self {
            Self::Step(e) => e.at(s),
            Self::Cylinder { radius, tool } => {
                let a = radius + tool;
                let q = (a * a - s * s).max(f64::MIN_POSITIVE);
                (q.sqrt() - a, -s / q.sqrt(), -a * a / (q * q.sqrt()))
            }
        }
    }
}

/// A step of `height` (m, negative: down) `at` m along the path, met by a sphere of
/// `radius`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeProfile {
    /// m; negative: a step down.
    pub height: f64,
    /// The line's distance along the path, m.
    pub at: f64,
    /// The tool's radius, m.
    pub radius: f64,
}

impl EdgeProfile {
    /// How much of the path the sphere spends on the corner: `sqrt(2 r |h| - h^2)`, or
    /// `r` for a step no lower than the sphere's radius (a wall, which the arc meets at
    /// the line).
    pub fn width(&self) -> f64 {
        let (h, r) = (self.height.abs(), self.radius);
        if h < r {
            (2.0 * r * h - h * h).sqrt()
        } else {
            r
        }
    }

    /// The height of the surface under the tool at path position `s`, and its first and
    /// second derivatives along the path (`z`, `dz/ds`, `d2z/ds2`).
    pub fn at(&self, s: f64) -> (f64, f64, f64) {
        let (h, r) = (self.height, self.radius);
        let u = s - self.at;
        let w = self.width();
        // the arc about the corner: sqrt(r^2 - u^2) - r, with its derivatives
        let arc = |u: f64| {
            let q = (r * r - u * u).max(f64::MIN_POSITIVE);
            (q.sqrt() - r, -u / q.sqrt(), -r * r / (q * q.sqrt()))
        };
        if h > 0.0 {
            if u >= 0.0 {
                (h, 0.0, 0.0)
            } else if u > -w {
                let (z, dz, ddz) = arc(u);
                ((h + z).max(0.0), dz, ddz)
            } else {
                (0.0, 0.0, 0.0)
            }
        } else if u <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if u < w {
            let (z, dz, ddz) = arc(u);
            (z.max(h), dz, ddz)
        } else {
            (h, 0.0, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The profile is continuous, reaches the step's height where the sphere leaves the
    /// corner, and its derivatives are the finite differences of its height.
    #[test]
    fn a_sphere_rolls_over_the_corner_continuously() {
        for height in [2e-4, -2e-4, 5e-3, -5e-3] {
            let e = EdgeProfile {
                height,
                at: 0.05,
                radius: 0.02,
            };
            let w = (2.0 * 0.02 * height.abs() - height * height).sqrt();
            assert!((e.width() - w).abs() < 1e-15);
            // the arc: before the line when climbing, after it when falling
            let (from, to) = if height > 0.0 {
                (0.05 - w, 0.05)
            } else {
                (0.05, 0.05 + w)
            };
            assert_eq!(e.at(from - 1e-6).0, 0.0);
            assert_eq!(e.at(to + 1e-6).0, height);
            assert!(e.at(from + 1e-9).0.abs() < 1e-6 * height.abs());
            assert!((e.at(to - 1e-9).0 - height).abs() < 1e-6 * height.abs());
            let ds = 1e-7;
            let mut s = 0.04;
            while s < 0.06 {
                let (z, dz, ddz) = e.at(s);
                let (zp, dzp, _) = e.at(s + ds);
                let (zm, dzm, _) = e.at(s - ds);
                assert!(
                    (zp - zm).abs() < 1e-3 * height.abs(),
                    "{height}: a jump at {s}"
                );
                // away from the arc's ends the derivatives match the differences
                let inside = (s - 0.05).abs() > 1e-6 && ((s - 0.05).abs() - w).abs() > 1e-6;
                if inside && z != 0.0 && z != height {
                    assert!((dz - (zp - zm) / (2.0 * ds)).abs() < 1e-5, "{height} {s}");
                    assert!((ddz - (dzp - dzm) / (2.0 * ds)).abs() < 1e-3 * ddz.abs());
                }
                s += 1.3e-5;
            }
        }
    }

    /// On a cylinder, the sphere's centre keeps its distance `R + r` from the axis, and
    /// the derivatives are the differences of the height.
    #[test]
    fn a_sphere_on_a_cylinder_keeps_its_distance_from_the_axis() {
        let c = SurfaceProfile::Cylinder {
            radius: 0.3,
            tool: 0.02,
        };
        for s in [0.0, 0.01, 0.05, 0.1] {
            let (z, dz, ddz) = c.at(s);
            let centre = (s, 0.32 + z);
            assert!(((centre.0 * centre.0 + centre.1 * centre.1).sqrt() - 0.32).abs() < 1e-12);
            let ds = 1e-6;
            assert!((dz - (c.at(s + ds).0 - c.at(s - ds).0) / (2.0 * ds)).abs() < 1e-8);
            assert!((ddz - (c.at(s + ds).1 - c.at(s - ds).1) / (2.0 * ds)).abs() < 1e-6);
        }
        // the curvature at the top: 1 / (R + r)
        assert!((c.at(0.0).2 + 1.0 / 0.32).abs() < 1e-12);
    }

    /// A sharp tool meets the whole step at the line.
    #[test]
    fn a_sharp_tool_meets_the_step_at_the_line() {
        let e = EdgeProfile {
            height: 1e-3,
            at: 0.02,
            radius: 0.0,
        };
        assert_eq!(e.at(0.02 - 1e-9).0, 0.0);
        assert_eq!(e.at(0.02).0, 1e-3);
    }
}
