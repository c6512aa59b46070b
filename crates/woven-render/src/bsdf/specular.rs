//! Mirror reflection and refraction of directions.

use glam::Vec3;

/// Mirror `w` about the normal `n`: `−w + 2 (w·n) n`.
#[inline]
pub(super) fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    -w + n * (2.0 * w.dot(n))
}

/// Refract `w` (pointing away) through a surface with normal `n` (on `w`'s side) and relative
/// IOR `eta` = transmitted-side / incident-side; `None` under total internal reflection.
#[inline]
pub(super) fn refract(w: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = w.dot(n);
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-w / eta + n * (cos_i / eta - cos_t))
}

/// `w` mirrored to the `+z` side (the side woven-core's [`woven_core::Ggx`] takes its view
/// direction on).
#[inline]
pub(super) fn upper(w: Vec3) -> Vec3 {
    if w.z < 0.0 { -w } else { w }
}
