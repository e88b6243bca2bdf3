//! Spatial vectors in world axes at the world origin (Featherstone): motion
//! `[angular; linear]`, force `[moment; force]`.

use super::Inertia;
use nalgebra::{Isometry3, Matrix3, Matrix6, Vector3, Vector6};

/// `[a; b]`.
pub fn join(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// Angular (or moment) part.
pub fn top(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// Linear (or force) part.
pub fn bottom(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}

/// Motion cross product `v x m`.
pub fn cross_motion(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (top(v), bottom(v));
    let (mw, ml) = (top(m), bottom(m));
    join(&w.cross(&mw), &(vl.cross(&mw) + w.cross(&ml)))
}

/// Force cross product `v x* f`.
pub fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (top(v), bottom(v));
    let (n, fl) = (top(f), bottom(f));
    join(&(w.cross(&n) + vl.cross(&fl)), &w.cross(&fl))
}

fn skew(c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0)
}

/// The spatial inertia at the world origin of a body with mass properties `inertia` in
/// body coordinates, placed at `world_from_body`.
pub fn world_inertia(inertia: &Inertia, world_from_body: &Isometry3<f64>) -> Matrix6<f64> {
    let w = inertia.transformed(world_from_body);
    let cx = skew(&w.com.coords);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(w.inertia - cx * cx * w.mass));
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cx * w.mass));
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-cx * w.mass));
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * w.mass));
    m
}
