//! Trousers: a hip tube `size = [hip circumference, outseam length]` stitched at its top to a
//! waistband, and two leg tubes sewn to it. Each leg's top edge is half of the hip tube's lower
//! edge (the left half for the left leg) plus the crotch seam, a row of particles straight
//! across the hip tube's bottom from front to back (about its diameter) that both legs share;
//! so a leg's circumference is half the hips plus that diameter (wide legs). The trousers hang
//! from the band over a body of hips (a ball) and two leg capsules standing on the floor.
//!
//! Layout: z up, the waist at height [`WAIST_HEIGHT`] on the z axis, the front facing -y, the
//! hem [`HEM`] above the floor. Three panels: the hips (u around, counter-clockwise seen from
//! above, the seam at +x) and the legs (u around each leg, running on from the hips' u over the
//! half of the hips they are sewn to), v up (warp, the hanging direction) from v = 0 at the
//! hems, continuing from the legs over the hips. Faces outward.

use std::f64::consts::{PI, TAU};

use glam::{DVec2, DVec3};

use super::piece::{Chart, assemble};
use super::skirt::Band;
use super::solver::{Params, Setup, tethers_along_edges};
use super::support::{Solid, Support};

/// Waist height (m).
pub const WAIST_HEIGHT: f64 = 1.0;
/// Waistband radius (m).
const WAIST_RADIUS: f64 = 0.13;
/// From the waist down to the crotch (m of fabric).
const RISE: f64 = 0.28;
/// The hems hang this far above the floor (m).
const HEM: f64 = 0.05;
/// Stitches to the band every this many particles.
const STITCH_EVERY: usize = 3;
/// Gathers at the band (m).
const GATHER_DEPTH: f64 = 0.008;
/// The legs start this far apart from the crotch seam, reached over the top rows (m).
const LEG_GAP: f64 = 0.02;
/// Rows over which the legs move apart by [`LEG_GAP`].
const GAP_ROWS: f64 = 8.0;
/// Leg axes: this far either side of the z axis (m).
const LEG_X: f64 = 0.09;
/// Leg radius (m).
const LEG_RADIUS: f64 = 0.058;

/// The body: hips (a ball of radius 0.12 just below the waist), two legs (capsules from the
/// floor to just below the crotch) and the floor.
pub(super) fn body() -> Support {
    let crotch = WAIST_HEIGHT - RISE;
    let leg = |x: f64| Solid::Capsule {
        a: DVec3::new(x, 0.0, HEM + 0.01),
        b: DVec3::new(x, 0.0, crotch - 0.02),
        radius: LEG_RADIUS,
    };
    Support {
        solids: vec![
            Solid::Sphere {
                centre: DVec3::new(0.0, 0.0, WAIST_HEIGHT - 0.1),
                radius: 0.12,
            },
            leg(-LEG_X),
            leg(LEG_X),
            Solid::Floor { height: 0.0 },
        ],
    }
}

/// The point at arc length `s` counter-clockwise from `(l + b, 0)` around a stadium: straight
/// sides `2 l` long at `y = +-b`, half circles of radius `b` at the ends.
fn stadium(s: f64, l: f64, b: f64) -> DVec2 {
    let q = 0.5 * PI * b;
    let arc = |c: f64, a: f64| DVec2::new(c + b * a.cos(), b * a.sin());
    let s = s.rem_euclid(4.0 * l + 2.0 * PI * b);
    if s < q {
        arc(l, s / b)
    } else if s < q + 2.0 * l {
        DVec2::new(l - (s - q), b)
    } else if s < 3.0 * q + 2.0 * l {
        arc(-l, 0.5 * PI + (s - q - 2.0 * l) / b)
    } else if s < 3.0 * q + 4.0 * l {
        DVec2::new(-l + (s - 3.0 * q - 2.0 * l), -b)
    } else {
        arc(l, 1.5 * PI + (s - 3.0 * q - 4.0 * l) / b)
    }
}

pub(super) fn setup(size: [f64; 2], spacing: f64) -> Setup {
    let (rise, crotch) = (RISE, WAIST_HEIGHT - RISE);
    // Hip columns: a multiple of 4 (front and back on particles) and of 2 x STITCH_EVERY.
    let step = 4 * STITCH_EVERY;
    let n = ((size[0] / spacing / step as f64).round() as usize).max(1) * step;
    let du = size[0] / n as f64;
    let hip_rows = (rise / spacing).round().max(2.0) as usize + 1;
    let leg_length = (size[1] - rise).max(6.0 * spacing);
    let leg_rows = (leg_length / spacing).round() as usize + 1;
    let dv = (rise + leg_length) / (hip_rows + leg_rows - 2) as f64;
    // The crotch seam: `seam` inner particles, about the hips' diameter long.
    let seam = ((n as f64 / PI).round() as usize).max(2) - 1;
    let leg_cols = n / 2 + seam + 1;
    let hips = n * hip_rows;
    let seam_base = hips as u32;
    let leg_base = |side: usize| (hips + seam + side * leg_cols * (leg_rows - 1)) as u32;
    let particles = hips + seam + 2 * leg_cols * (leg_rows - 1);
    let top_ring = |side: usize, c: usize| -> u32 {
        if c <= n / 2 {
            let i = if side == 0 {
                n / 4 + c
            } else {
                (3 * n / 4 + c) % n
            };
            i as u32
        } else {
            let s = c - n / 2 - 1;
            seam_base + if side == 0 { s } else { seam - 1 - s } as u32
        }
    };
    let hip_chart = Chart {
        cols: n,
        rows: hip_rows,
        du,
        dv,
        wrap: true,
        uv_origin: DVec2::new(0.0, (leg_rows - 1) as f64 * dv),
        particle: (0..hips as u32).collect(),
        cells: None,
        uv: None,
    };
    let leg_chart = |side: usize| Chart {
        cols: leg_cols,
        rows: leg_rows,
        du,
        dv,
        wrap: true,
        uv_origin: DVec2::new(if side == 0 { n / 4 } else { 3 * n / 4 } as f64 * du, 0.0),
        particle: (0..leg_rows)
            .flat_map(|j| {
                (0..leg_cols).map(move |c| {
                    if j + 1 == leg_rows {
                        top_ring(side, c)
                    } else {
                        leg_base(side) + (j * leg_cols + c) as u32
                    }
                })
            })
            .collect(),
        cells: None,
        uv: None,
    };
    let piece = assemble(particles, &[hip_chart, leg_chart(0), leg_chart(1)]);
    // Start: the hips a tube whose section goes from a circle at the waist to a stadium at
    // the crotch (front and back as far apart as the seam is long, the perimeter kept; the seam
    // rounded to whole particles is a little shorter than the diameter), the seam straight
    // across its bottom, each leg its top edge carried down and moved out from the seam.
    let r = size[0] / TAU;
    let half_seam = 0.5 * (seam + 1) as f64 * du;
    let straight = 0.25 * (size[0] - TAU * half_seam);
    let angle = |i: usize| i as f64 / n as f64 * TAU;
    let mut start = vec![DVec3::ZERO; particles];
    for j in 0..hip_rows {
        let t = j as f64 / (hip_rows - 1) as f64;
        for i in 0..n {
            let a = angle(i);
            let round = DVec2::new(r * a.cos(), r * a.sin());
            let flat = stadium(i as f64 * du, straight, half_seam);
            let xy = flat.lerp(round, t);
            start[j * n + i] = DVec3::new(xy.x, xy.y, crotch + j as f64 * dv);
        }
    }
    for s in 0..seam {
        let y = -half_seam + (s + 1) as f64 * du;
        start[hips + s] = DVec3::new(0.0, y, crotch);
    }
    for side in 0..2 {
        let out = if side == 0 { -1.0 } else { 1.0 };
        for j in 0..leg_rows - 1 {
            let down = (leg_rows - 1 - j) as f64;
            let gap = LEG_GAP * (down / GAP_ROWS).min(1.0);
            for c in 0..leg_cols {
                let top = start[top_ring(side, c) as usize];
                start[(leg_base(side) as usize) + j * leg_cols + c] =
                    top + DVec3::new(out * gap, 0.0, -down * dv);
            }
        }
    }
    let top = (hip_rows - 1) * n;
    let ring: Vec<(u32, f64)> = (0..n)
        .step_by(STITCH_EVERY)
        .map(|i| ((top + i) as u32, angle(i)))
        .collect();
    let band = Band {
        centre: DVec3::new(0.0, 0.0, WAIST_HEIGHT),
        axes: (DVec3::X, DVec3::Y),
        radius: WAIST_RADIUS,
        gathers: GATHER_DEPTH,
    };
    let pins = band.pins(&ring, &start);
    let anchors: Vec<u32> = ring.iter().map(|r| r.0).collect();
    let tethers = tethers_along_edges(&piece, &anchors);
    Setup {
        piece,
        start,
        pins,
        tethers,
        support: body(),
        volume: None,
        params: Params::hung(spacing, 0.003, true),
    }
}
