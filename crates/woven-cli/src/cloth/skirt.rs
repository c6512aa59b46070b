//! A gathered skirt: a tube of fabric `size = [circumference, length]` hung from a waistband.
//! Every third particle of the top row is stitched to the band, a circle of radius
//! [`WAIST_RADIUS`], alternately a little inside and outside it (gathers); the skirt falls
//! over the hips, a capsule standing for the body.
//!
//! Layout: z up, the waist at height [`WAIST_HEIGHT`] on the z axis; u runs around the skirt
//! (counter-clockwise seen from above, the seam at +x, output twice at u = 0 and u =
//! circumference), v up (warp, the hanging direction), v = 0 at the hem. Faces outward.

use std::f64::consts::TAU;

use glam::DVec3;

use super::piece::grid;
use super::solver::{Params, Pin, Setup, Tether};
use super::support::{Solid, Support};

/// Waistband radius (m).
pub const WAIST_RADIUS: f64 = 0.13;
/// Waist height (m).
pub const WAIST_HEIGHT: f64 = 1.0;
/// Stitches every this many particles.
const STITCH_EVERY: usize = 3;
/// Gathers sit this far inside and outside the band (m).
const GATHER_DEPTH: f64 = 0.008;

/// The body: hips of radius 0.16 m below the waist, ending 4 cm above the hem of the default
/// 0.6 m skirt (a dress form, so that it does not show below the skirt).
pub(super) fn body() -> Support {
    Support {
        solids: vec![Solid::Capsule {
            a: DVec3::new(0.0, 0.0, WAIST_HEIGHT - 0.39),
            b: DVec3::new(0.0, 0.0, WAIST_HEIGHT - 0.15),
            radius: 0.16,
        }],
    }
}

/// A band the top of a tube is stitched to: a circle of `radius` about `centre` in the plane
/// of `axes`, the stitches alternately `gathers` outside and inside it.
pub(super) struct Band {
    /// Centre.
    pub centre: DVec3,
    /// Two orthonormal directions in its plane (angle 0 along the first).
    pub axes: (DVec3, DVec3),
    /// Radius (m).
    pub radius: f64,
    /// Depth of the gathers (m).
    pub gathers: f64,
}

impl Band {
    /// Pins taking each `(particle, angle)` from its start to its stitch on the band.
    pub fn pins(&self, ring: &[(u32, f64)], start: &[DVec3]) -> Vec<Pin> {
        ring.iter()
            .enumerate()
            .map(|(k, &(particle, a))| {
                let rad = self.radius
                    + if k % 2 == 0 {
                        self.gathers
                    } else {
                        -self.gathers
                    };
                Pin {
                    particle,
                    from: start[particle as usize],
                    to: self.centre + self.axes.0 * (rad * a.cos()) + self.axes.1 * (rad * a.sin()),
                }
            })
            .collect()
    }
}

pub(super) fn setup(size: [f64; 2], spacing: f64) -> Setup {
    let mut cols = (size[0] / spacing).round() as usize;
    cols = cols.div_ceil(2 * STITCH_EVERY) * 2 * STITCH_EVERY;
    let rows = (size[1] / spacing).round() as usize + 1;
    let (du, dv) = (size[0] / cols as f64, size[1] / (rows - 1) as f64);
    let piece = grid(cols, rows, du, dv, true);
    let r = size[0] / TAU;
    let angle = |i: usize| i as f64 / cols as f64 * TAU;
    let start: Vec<DVec3> = (0..piece.particles)
        .map(|k| {
            let (i, j) = (k % cols, k / cols);
            let a = angle(i);
            DVec3::new(
                r * a.cos(),
                r * a.sin(),
                WAIST_HEIGHT - size[1] + j as f64 * dv,
            )
        })
        .collect();
    let top = (rows - 1) * cols;
    let stitches: Vec<usize> = (0..cols).step_by(STITCH_EVERY).collect();
    let ring: Vec<(u32, f64)> = stitches
        .iter()
        .map(|&i| ((top + i) as u32, angle(i)))
        .collect();
    let waist = Band {
        centre: DVec3::new(0.0, 0.0, WAIST_HEIGHT),
        axes: (DVec3::X, DVec3::Y),
        radius: WAIST_RADIUS,
        gathers: GATHER_DEPTH,
    };
    let pins = waist.pins(&ring, &start);
    let tethers = (0..piece.particles)
        .filter_map(|k| {
            let (i, j) = (k % cols, k / cols);
            let nearest = (i + STITCH_EVERY / 2) / STITCH_EVERY * STITCH_EVERY % cols;
            let anchor = top + nearest;
            let di = i.abs_diff(nearest).min(cols - i.abs_diff(nearest));
            (k != anchor).then(|| Tether::across_grid(k, anchor, (di, rows - 1 - j), (du, dv)))
        })
        .collect();
    Setup {
        piece,
        start,
        pins,
        tethers,
        support: body(),
        volume: None,
        params: Params::hung(spacing, 0.002, false),
    }
}
