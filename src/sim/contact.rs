//! The contact wrench the tool applies, from the impulses Rapier's solver solved.

use super::convert::vec_from_rapier;
use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::prelude::*;

/// The manifold points the solver solved over the last step: those of its first
/// `MAX_MANIFOLD_POINTS` solver contacts. Rapier solves no more per manifold (a mesh's
/// face on the box can give five), and the others keep a stale impulse that
/// `ContactPair::total_impulse` still adds (25% too much force on a cube tool).
fn solved_points(m: &ContactManifold) -> impl Iterator<Item = &TrackedContact<ContactData>> {
    m.data
        .solver_contacts
        .iter()
        .take(rapier3d_f64::math::MAX_MANIFOLD_POINTS)
        .filter_map(|c| m.points.get(c.contact_indices()[0] as usize))
}

/// The contact wrench the tool applies to the contact body, summed point by point over
/// the contacts the solver solved in the last step: the normal force, the friction force,
/// and their moment about the tool origin (each point's force about its own lever arm, so
/// that contact through several points off the tool frame, two fingertips say, gives the
/// moment a six-axis sensor would read).
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactWrench {
    /// Normal force on the contact body, world, N.
    pub force: Vector3<f64>,
    /// The moment of the normal and the friction force about the tool origin, world, N m.
    pub moment: Vector3<f64>,
    /// Friction force on the contact body, world, N.
    pub friction: Vector3<f64>,
    /// The normal force's points weighted by its inward part: the centre of pressure's
    /// numerator, and its weight.
    weighted_points: Vector3<f64>,
    weight: f64,
}

impl ContactWrench {
    /// Adds the pair's contacts: their impulses times `sign` (which makes them act on the
    /// contact body) over the step `dt`, each at its point on collider1 (`world_from_c1`).
    /// Each contact's `tangent_impulse` is along the basis the solver builds from the force
    /// direction on the first collider, `-normal` (`t1 = d.orthonormal_vector()`,
    /// `t2 = d x t1`).
    pub fn add_pair(
        &mut self,
        pair: &ContactPair,
        world_from_c1: &Isometry3<f64>,
        (sign, dt): (f64, f64),
        tool_origin: &Vector3<f64>,
    ) {
        use rapier3d_f64::utils::OrthonormalBasis;
        let mut normal = Vector3::zeros();
        for m in pair.solver_manifolds() {
            let n = vec_from_rapier(m.data.normal);
            let d = -m.data.normal;
            let t1 = d.orthonormal_vector();
            let t2 = d.cross(t1);
            let mut on_manifold = Vector3::zeros();
            for p in solved_points(m) {
                let impulse = n * p.data.impulse;
                on_manifold += impulse;
                let f = impulse * sign / dt;
                let t = p.data.tangent_impulse;
                let friction = -vec_from_rapier(t1 * t[0] + t2 * t[1]) * sign / dt;
                let point = world_from_c1 * Point3::from(vec_from_rapier(p.local_p1));
                self.moment += (point.coords - tool_origin).cross(&(f + friction));
                let w = f.norm();
                self.weighted_points += point.coords * w;
                self.weight += w;
                self.friction += friction;
            }
            normal += on_manifold;
        }
        self.force += normal * sign / dt;
    }

    /// Where the normal force acts on average (its points weighted by their force), if
    /// any contact pushed.
    pub fn centre_of_pressure(&self) -> Option<Point3<f64>> {
        (self.weight > 0.0).then(|| Point3::from(self.weighted_points / self.weight))
    }
}
