//! A curtain hanging from a rod on hooks. The rest sheet is `size = [width, drop]` of fabric;
//! every fourth particle of the top row is a hook, and the hooks gather along a rod
//! `width / GATHER` long, alternately in front of and behind its axis (a ripple-fold track):
//! the fabric between hooks buckles into the folds, and gravity hangs the rest.
//!
//! Layout: the rod runs along x at height `drop + HEM`, the curtain faces -y; u runs along x
//! (weft), v up the drop (warp, the hanging direction), v = 0 at the hem.

use glam::DVec3;

use super::piece::{grid, sheet_dims};
use super::solver::{Params, Pin, Setup, Tether};
use super::support::Support;

/// Rest fabric width over rod length.
const GATHER: f64 = 1.7;
/// Hooks every this many particles.
const HOOK_EVERY: usize = 4;
/// Hooks sit this far in front of and behind the rod axis (m).
const HOOK_OFFSET: f64 = 0.025;
/// The hem hangs this far above the floor at rest (m).
const HEM: f64 = 0.1;

pub(super) fn setup(size: [f64; 2], spacing: f64) -> Setup {
    let (cols, rows, du, dv) = sheet_dims(size, spacing);
    let piece = grid(cols, rows, du, dv, false);
    let top_z = size[1] + HEM;
    let start: Vec<DVec3> = (0..piece.particles)
        .map(|k| {
            let (i, j) = (k % cols, k / cols);
            DVec3::new(i as f64 * du - 0.5 * size[0], 0.0, j as f64 * dv + HEM)
        })
        .collect();
    let top = (rows - 1) * cols;
    let mut hooks: Vec<usize> = (0..cols).step_by(HOOK_EVERY).collect();
    if hooks.last() != Some(&(cols - 1)) {
        hooks.push(cols - 1);
    }
    let pins: Vec<Pin> = hooks
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let from = start[top + i];
            let side = if k % 2 == 0 { 1.0 } else { -1.0 };
            let to = DVec3::new(from.x / GATHER, side * HOOK_OFFSET, top_z);
            Pin {
                particle: (top + i) as u32,
                from,
                to,
            }
        })
        .collect();
    let tethers = (0..piece.particles)
        .filter_map(|k| {
            let (i, j) = (k % cols, k / cols);
            let h = *hooks
                .iter()
                .min_by_key(|&&h| h.abs_diff(i))
                .expect("a curtain has hooks");
            let anchor = top + h;
            (k != anchor)
                .then(|| Tether::across_grid(k, anchor, (h.abs_diff(i), rows - 1 - j), (du, dv)))
        })
        .collect();
    Setup {
        piece,
        start,
        pins,
        tethers,
        support: Support::default(),
        volume: None,
        params: Params {
            gather_time: 1.5,
            thickness: 0.002,
            contact: 0.4 * spacing,
            contact_exclude: 3.0 * spacing,
            ..Params::default()
        },
    }
}
