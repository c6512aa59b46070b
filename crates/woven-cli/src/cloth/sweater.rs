//! A sweater: a body tube `size = [chest circumference, length]` and two sleeves. The tube's
//! top edge is stitched, every third particle, to a neckline (a tilted ring around the neck,
//! lower at the front) along two arcs, the front and the back of the neck; the edge between
//! them is free and lies over the shoulders. Each sleeve, a tube of [`SLEEVE_CIRCUMFERENCE`] x
//! [`SLEEVE_LENGTH`], is stitched at its top to a ring around the top of an arm, just outside
//! the body tube. Everything hangs over a body of rounded box (chest), capsules (shoulders,
//! neck, arms hanging down and out).
//!
//! Layout: z up, the body on the z axis, the shoulders' top at [`SHOULDER_HEIGHT`], the front
//! facing -y. Three panels: the body (u around, counter-clockwise seen from above, its seam at
//! +x under the right arm) and the sleeves (u around the arm); v up (warp, the hanging
//! direction), v = 0 at the hems and cuffs. Faces outward.

use std::f64::consts::{PI, TAU};

use glam::{DVec2, DVec3};

use super::piece::{Chart, assemble};
use super::skirt::Band;
use super::solver::{Params, Setup, tethers_along_edges};
use super::support::{Solid, Support};

/// Height of the top of the shoulders (m).
pub const SHOULDER_HEIGHT: f64 = 1.45;
/// Sleeve circumference (m of fabric).
pub const SLEEVE_CIRCUMFERENCE: f64 = 0.36;
/// Sleeve length (m of fabric).
pub const SLEEVE_LENGTH: f64 = 0.5;
/// Stitches every this many particles.
const STITCH_EVERY: usize = 3;
/// Neckline: centre, radius, tilt (rad; the front is lower).
const NECK_CENTRE: DVec3 = DVec3::new(0.0, -0.01, 1.465);
const NECK_RADIUS: f64 = 0.085;
const NECK_TILT: f64 = 0.25;
/// The free edge over each shoulder leaves the neckline this far (rad of the ring) from its
/// side points.
const NECK_GAP: f64 = 0.3;
/// Neckline length over the fabric stitched to it (the ring's radius is set from the fabric's
/// arcs: [`NECK_RADIUS`] is its size before the arcs are rounded to whole stitches).
const NECK_GATHER: f64 = 0.98;
/// Tops and lower ends of the arms' axes (right arm; the left is its mirror image in x).
const ARM_TOP: DVec3 = DVec3::new(0.27, 0.0, 1.36);
const ARM_END: DVec3 = DVec3::new(0.4, 0.0, 0.93);
/// Arm radius (m).
const ARM_RADIUS: f64 = 0.038;

fn mirror(p: DVec3, side: usize) -> DVec3 {
    if side == 0 {
        p
    } else {
        DVec3::new(-p.x, p.y, p.z)
    }
}

/// The body: chest, shoulders, neck, arms.
pub(super) fn body() -> Support {
    let mut solids = vec![
        Solid::RoundedBox {
            centre: DVec3::new(0.0, 0.0, 1.12),
            half: DVec3::new(0.145, 0.09, 0.25),
            round: 0.08,
        },
        Solid::Capsule {
            a: DVec3::new(-0.11, 0.0, SHOULDER_HEIGHT - 0.05),
            b: DVec3::new(0.11, 0.0, SHOULDER_HEIGHT - 0.05),
            radius: 0.05,
        },
        Solid::Capsule {
            a: DVec3::new(0.0, 0.0, 1.40),
            b: DVec3::new(0.0, 0.0, 1.56),
            radius: 0.055,
        },
    ];
    for side in 0..2 {
        solids.push(Solid::Capsule {
            a: mirror(ARM_TOP, side),
            b: mirror(ARM_END, side),
            radius: ARM_RADIUS,
        });
    }
    Support { solids }
}

pub(super) fn setup(size: [f64; 2], spacing: f64) -> Setup {
    let n = ((size[0] / spacing / 4.0).round() as usize).max(2) * 4;
    let du = size[0] / n as f64;
    let rows = (size[1] / spacing).round() as usize + 1;
    let dv = size[1] / (rows - 1) as f64;
    let sleeve_cols = ((SLEEVE_CIRCUMFERENCE / du / 3.0).round() as usize).max(2) * 3;
    let sleeve_rows = (SLEEVE_LENGTH / dv).round() as usize + 1;
    let body_n = n * rows;
    let sleeve_n = sleeve_cols * sleeve_rows;
    let particles = body_n + 2 * sleeve_n;
    let body_chart = Chart {
        cols: n,
        rows,
        du,
        dv,
        wrap: true,
        uv_origin: DVec2::ZERO,
        particle: (0..body_n as u32).collect(),
    };
    let sleeve_chart = |side: usize| Chart {
        cols: sleeve_cols,
        rows: sleeve_rows,
        du,
        dv,
        wrap: true,
        uv_origin: DVec2::ZERO,
        particle: (0..sleeve_n as u32)
            .map(|k| (body_n + side * sleeve_n) as u32 + k)
            .collect(),
    };
    let piece = assemble(particles, &[body_chart, sleeve_chart(0), sleeve_chart(1)]);

    let r = size[0] / TAU;
    let angle = |i: usize| i as f64 / n as f64 * TAU;
    let top_z = SHOULDER_HEIGHT + 0.025;
    let mut start = vec![DVec3::ZERO; particles];
    for j in 0..rows {
        for i in 0..n {
            let a = angle(i);
            start[j * n + i] =
                DVec3::new(r * a.cos(), r * a.sin(), top_z - (rows - 1 - j) as f64 * dv);
        }
    }
    // Sleeves: tubes at rest around the arms, (e1, e2, -axis) right-handed so that they face out.
    let sleeve_r = sleeve_cols as f64 * du / TAU;
    let frame = |side: usize| {
        let axis = (mirror(ARM_END, side) - mirror(ARM_TOP, side)).normalize();
        (axis, DVec3::Y.cross(-axis), DVec3::Y)
    };
    for side in 0..2 {
        let (axis, e1, e2) = frame(side);
        let top = mirror(ARM_TOP, side);
        for j in 0..sleeve_rows {
            for c in 0..sleeve_cols {
                let t = c as f64 / sleeve_cols as f64 * TAU;
                start[body_n + side * sleeve_n + j * sleeve_cols + c] = top
                    + (e1 * t.cos() + e2 * t.sin()) * sleeve_r
                    + axis * ((sleeve_rows - 1 - j) as f64 * dv);
            }
        }
    }

    // The neckline: the front arc (around angle 3 pi / 2 of the tube) and the back arc (around
    // pi / 2), each `arc` edges, stitched every third particle to the two halves of the ring.
    let (neck_gap, neck_gather) = (NECK_GAP, NECK_GATHER);
    let ring_half = (PI - 2.0 * neck_gap) * NECK_RADIUS;
    let arc = ((ring_half / (neck_gather * du) / 6.0).round() as usize).max(1) * 6;
    let neck_radius = neck_gather * arc as f64 * du / (PI - 2.0 * neck_gap);
    let top_row = (rows - 1) * n;
    let mut neck: Vec<(u32, f64)> = Vec::new();
    for (centre_col, theta0) in [(3 * n / 4, PI + neck_gap), (n / 4, neck_gap)] {
        for k in (0..=arc).step_by(STITCH_EVERY) {
            let i = centre_col + k - arc / 2;
            let theta = theta0 + k as f64 / arc as f64 * (PI - 2.0 * neck_gap);
            neck.push(((top_row + i) as u32, theta));
        }
    }
    let neckline = Band {
        centre: NECK_CENTRE,
        axes: (DVec3::X, DVec3::new(0.0, NECK_TILT.cos(), NECK_TILT.sin())),
        radius: neck_radius,
        gathers: 0.0,
    };
    let mut pins = neckline.pins(&neck, &start);
    for side in 0..2 {
        let (_, e1, e2) = frame(side);
        let top = body_n + side * sleeve_n + (sleeve_rows - 1) * sleeve_cols;
        let ring: Vec<(u32, f64)> = (0..sleeve_cols)
            .step_by(STITCH_EVERY)
            .map(|c| ((top + c) as u32, c as f64 / sleeve_cols as f64 * TAU))
            .collect();
        let cuff = Band {
            centre: mirror(ARM_TOP, side),
            axes: (e1, e2),
            radius: 0.95 * sleeve_r,
            gathers: 0.004,
        };
        pins.extend(cuff.pins(&ring, &start));
    }
    let anchors: Vec<u32> = pins.iter().map(|p| p.particle).collect();
    let tethers = tethers_along_edges(&piece, &anchors);
    Setup {
        piece,
        start,
        pins,
        tethers,
        support: body(),
        volume: None,
        params: Params::hung(spacing, 0.002, true),
    }
}
