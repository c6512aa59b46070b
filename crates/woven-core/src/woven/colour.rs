//! A family colour that means what it says (docs/model.md §13): the body albedo `ρ` (both
//! `ρ_x` and `ρ_y`) for which the family's reflectance at normal view
//! ([`FamilyReflectance::reflectance`], all lobes, AO and shadowing included) equals the colour
//! the user gave, found per channel when the material is built.
//!
//! The reflectance rises monotonically with `ρ` in each channel (the body lobes grow with
//! it, the specular lobes do not depend on it), from `R(0)` (the colourless specular part) to
//! `R(1)`: the **reachable range**. A colour inside it is met by regula falsi (Illinois) on the
//! fixed quadrature ([`Quadrature`]), to `1e-4`; a colour outside it is brought into the range
//! keeping its hue (scaled down towards the specular floor until every channel fits, then
//! raised to the floor where it is below), and the fit says so ([`ColourFit::clamped`]).

use super::reflectance::{Measured, Quadrature};
use crate::bysdf::family::FamilyLobes;
use glam::Vec3;

/// How far outside the reachable range a colour may lie before it counts as clamped.
const CLAMP_TOLERANCE: f32 = 2e-3;
/// Stop when every channel is this close to its target.
const SOLVE_TOLERANCE: f32 = 1e-4;
/// Regula falsi steps at most.
const MAX_STEPS: usize = 24;

/// The outcome of fitting one family's colour (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColourFit {
    /// The colour asked for: the reflectance at normal view, per channel.
    pub target: Vec3,
    /// The body albedo found (`ρ_x = ρ_y`), per channel in `[0, 1]`.
    pub albedo: Vec3,
    /// The reachable range of the reflectance: at albedo 0 and at albedo 1.
    pub range: [Vec3; 2],
    /// The reflectance aimed at: `target`, or where it lay outside `range`, the colour of the
    /// same hue inside it (module docs).
    pub reached: Vec3,
    /// Whether `target` lay outside `range` (by more than 0.002 in some channel) and was
    /// brought into it.
    pub clamped: bool,
}

/// `want` brought into the range `[r0, r1]` keeping its hue: a colour above the range is
/// scaled towards `r0` until every channel fits (its channels keep their ratios above the
/// specular floor `r0`), then channels below `r0` are raised to it.
pub(crate) fn clamp_into(want: Vec3, r0: Vec3, r1: Vec3) -> Vec3 {
    let r1 = r1.max(r0);
    let mut s = 1.0f32;
    for c in 0..3 {
        let (above, span) = (want[c] - r0[c], r1[c] - r0[c]);
        if above > span && above > 0.0 {
            s = s.min(span / above);
        }
    }
    (r0 + (want - r0) * s).clamp(r0, r1)
}

/// The trial lobes of a family at albedo `rho`.
fn trial(l: &FamilyLobes, rho: Vec3) -> FamilyLobes {
    l.with_body_albedo(rho, rho)
}

/// Fit the colours `targets` (warp, weft; `None`: keep that family's lobes) on the quadrature
/// `q`, starting from the material's lobes.
pub(crate) fn solve(
    q: &Quadrature,
    lobes: [&FamilyLobes; 2],
    targets: [Option<Vec3>; 2],
) -> [Option<ColourFit>; 2] {
    let at = |rho: [Vec3; 2]| -> [Measured; 2] {
        let l: [FamilyLobes; 2] = core::array::from_fn(|f| match targets[f] {
            Some(_) => trial(lobes[f], rho[f]),
            None => lobes[f].clone(),
        });
        q.eval(&l[0], &l[1])
    };
    let lo = at([Vec3::ZERO; 2]);
    let hi = at([Vec3::ONE; 2]);
    // Per family and channel: the bracket [a, b] in ρ with f = R − t at each end.
    let mut a = [Vec3::ZERO; 2];
    let mut b = [Vec3::ONE; 2];
    let mut fa = [Vec3::ZERO; 2];
    let mut fb = [Vec3::ZERO; 2];
    let mut x = [Vec3::ZERO; 2];
    let mut t = [Vec3::ZERO; 2];
    let mut side = [[0i8; 3]; 2];
    for f in 0..2 {
        let Some(want) = targets[f] else { continue };
        let (r0, r1) = (lo[f].reflectance, hi[f].reflectance);
        t[f] = clamp_into(want, r0, r1);
        fa[f] = r0 - t[f];
        fb[f] = r1 - t[f];
        for c in 0..3 {
            // A degenerate range (no body lobe reaches the front): the albedo cannot move it.
            x[f][c] = if r1[c] - r0[c] <= 1e-7 {
                want[c].clamp(0.0, 1.0)
            } else {
                ((t[f][c] - r0[c]) / (r1[c] - r0[c])).clamp(0.0, 1.0)
            };
        }
    }
    for _ in 0..MAX_STEPS {
        let m = at(x);
        let mut done = true;
        for f in 0..2 {
            if targets[f].is_none() {
                continue;
            }
            let fx = m[f].reflectance - t[f];
            for c in 0..3 {
                let (ac, bc) = (a[f][c], b[f][c]);
                if fx[c].abs() <= SOLVE_TOLERANCE || bc - ac <= 1e-7 {
                    continue;
                }
                done = false;
                if (fx[c] < 0.0) == (fa[f][c] < 0.0) {
                    a[f][c] = x[f][c];
                    fa[f][c] = fx[c];
                    if side[f][c] == -1 {
                        fb[f][c] *= 0.5;
                    }
                    side[f][c] = -1;
                } else {
                    b[f][c] = x[f][c];
                    fb[f][c] = fx[c];
                    if side[f][c] == 1 {
                        fa[f][c] *= 0.5;
                    }
                    side[f][c] = 1;
                }
                let (ac, bc, fac, fbc) = (a[f][c], b[f][c], fa[f][c], fb[f][c]);
                let den = fbc - fac;
                x[f][c] = if den.abs() > 1e-12 {
                    (bc - fbc * (bc - ac) / den).clamp(ac, bc)
                } else {
                    0.5 * (ac + bc)
                };
            }
        }
        if done {
            break;
        }
    }
    core::array::from_fn(|f| {
        targets[f].map(|want| {
            let range = [lo[f].reflectance, hi[f].reflectance];
            let outside = (range[0] - want).max(want - range[1]);
            ColourFit {
                target: want,
                albedo: x[f],
                range,
                reached: t[f],
                clamped: lo[f].coverage > 0.0 && outside.max_element() > CLAMP_TOLERANCE,
            }
        })
    })
}
