//! The task's references and contact clock, kept by the testbench for every controller
//! alike: the guarded approach's path until the force sensor's stream shows contact
//! ([`ContactDetector`] on the reading the controller gets), then the approach's depth at
//! that moment held and the desired force `f_d(t - t_contact)`, and the path along the
//! surface, when the task has one. The metrics are timed from the same moment, so no
//! controller can move its own clock.

use super::{Approach, ContactDetector, Path, PathPoint};

/// The references of one control instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reference {
    /// Desired depth along the inward normal from the start pose, m.
    pub depth: f64,
    /// Its rate, m/s.
    pub speed: f64,
    /// Its acceleration, m/s^2.
    pub acceleration: f64,
    /// Desired force, N (zero before contact).
    pub force: f64,
    /// Where the path along the surface has the tool, from where it touched: zero before
    /// contact and in a task without motion.
    pub path: PathPoint,
    /// Simulated time of first contact as the testbench declares it; `None` before.
    pub contact: Option<f64>,
}

/// The references of a case, instant by instant.
pub struct TaskReference {
    approach: Approach,
    force: Box<dyn Fn(f64) -> f64 + Send>,
    threshold: f64,
    detector: ContactDetector,
    contact: Option<f64>,
    held_depth: f64,
    path: Option<Path>,
}

impl TaskReference {
    /// References that follow `approach` until the sensor's reading exceeds `threshold`
    /// (after its tare, [`ContactDetector`]), then hold the depth and ask for
    /// `force(time since contact)`.
    pub fn new(approach: Approach, threshold: f64, force: Box<dyn Fn(f64) -> f64 + Send>) -> Self {
        Self {
            approach,
            force,
            threshold,
            detector: ContactDetector::default(),
            contact: None,
            held_depth: 0.0,
            path: None,
        }
    }

    /// The same references, with `path` travelled along the surface once in contact.
    pub fn with_path(self, path: Option<Path>) -> Self {
        Self { path, ..self }
    }

    /// The references at `time`, given the force sensor's reading then (N, untared):
    /// contact is declared at the first instant the reading shows it.
    pub fn update(&mut self, time: f64, reading: f64) -> Reference {
        if self.contact.is_none() && self.detector.touches(reading, self.threshold) {
            self.contact = Some(time);
            self.held_depth = self.approach.depth(time);
        }
        match self.contact {
            None => {
                let (depth, speed, acceleration) = self.approach.profile(time);
                Reference {
                    depth,
                    speed,
                    acceleration,
                    force: 0.0,
                    contact: None,
                    path: PathPoint::default(),
                }
            }
            Some(since) => Reference {
                depth: self.held_depth,
                speed: 0.0,
                acceleration: 0.0,
                force: (self.force)(time - since),
                contact: Some(since),
                path: self
                    .path
                    .map_or_else(PathPoint::default, |p| p.at(time - since)),
            },
        }
    }

    /// The sensor's mean free-space reading before contact, N.
    pub fn tare(&self) -> f64 {
        self.detector.tare()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follows_the_approach_then_holds_its_depth_and_asks_for_the_force() {
        let approach = Approach {
            distance: 0.02,
            duration: 0.5,
            speed: 0.01,
        };
        let mut r = TaskReference::new(approach, 0.5, Box::new(|t| 10.0 + t));
        for k in 0..20 {
            let t = k as f64 * 0.01;
            let now = r.update(t, 0.0);
            assert_eq!(now.contact, None);
            assert_eq!(
                (now.depth, now.speed),
                (approach.depth(t), approach.profile(t).1)
            );
            assert_eq!(now.force, 0.0);
        }
        // at the threshold: still free space (and the reading widens the noise margin)
        assert_eq!(r.update(0.2, 0.5).contact, None);
        let first = r.update(0.21, 2.0);
        assert_eq!(first.contact, Some(0.21));
        assert_eq!(first.depth, approach.depth(0.21));
        assert_eq!(first.force, 10.0);
        // contact stays declared whatever the sensor reads later
        let later = r.update(0.31, 0.0);
        assert_eq!(later.contact, Some(0.21));
        assert_eq!((later.depth, later.speed), (approach.depth(0.21), 0.0));
        assert!((later.force - 10.1).abs() < 1e-12);
    }
}
