//! A cushion: two square panels `size = [w, h]` sewn together along their edges and filled:
//! the enclosed volume is driven to [`FILL`] of the largest volume such a bag can hold
//! (about 0.2 w h min(w, h), the "paper bag" bound), so the panels puff up into a rounded,
//! slightly slack box. No gravity: it settles in the air.
//!
//! Layout: centred at the origin, lying flat, front facing +z; the two panels share the seam
//! vertices and the same UVs (the back is the mirror image of the front, so the weave runs on
//! continuously over the seam); u along x, v along y.

use glam::DVec3;

use super::piece::{Pair, Piece, edges_of, grid, sheet_dims};
use super::solver::{Params, Setup, Volume};
use super::support::Support;

/// Filling, as a fraction of the bound.
const FILL: f64 = 0.75;

pub(super) fn setup(size: [f64; 2], spacing: f64) -> Setup {
    let (cols, rows, du, dv) = sheet_dims(size, spacing);
    let front = grid(cols, rows, du, dv, false);
    // Back particles: the front's on the seam, new ones inside.
    let mut back_of = vec![0u32; front.particles];
    let mut particles = front.particles as u32;
    let mut piece = Piece {
        particles: 0,
        vertex_particle: front.vertex_particle.clone(),
        uvs: front.uvs.clone(),
        triangles: front.triangles.clone(),
        edges: Vec::new(),
        bends: front.bends.clone(),
        material: front.material.clone(),
    };
    for j in 0..rows {
        for i in 0..cols {
            let k = j * cols + i;
            if i == 0 || j == 0 || i == cols - 1 || j == rows - 1 {
                back_of[k] = k as u32;
            } else {
                back_of[k] = particles;
                particles += 1;
                piece.vertex_particle.push(back_of[k]);
                piece.uvs.push(front.uvs[k]);
                piece.material.push(front.material[k]);
            }
        }
    }
    piece.particles = particles as usize;
    for t in &front.triangles {
        piece.triangles.push([
            back_of[t[0] as usize],
            back_of[t[2] as usize],
            back_of[t[1] as usize],
        ]);
    }
    for b in &front.bends {
        piece.bends.push(Pair {
            a: back_of[b.a as usize],
            b: back_of[b.b as usize],
            rest: b.rest,
        });
    }
    piece.edges = edges_of(&piece);
    let bump = |k: usize| {
        let (i, j) = (k % cols, k / cols);
        let (x, y) = (i as f64 / (cols - 1) as f64, j as f64 / (rows - 1) as f64);
        0.01 * (x * std::f64::consts::PI).sin() * (y * std::f64::consts::PI).sin()
    };
    let mut start = vec![DVec3::ZERO; piece.particles];
    for k in 0..front.particles {
        let uv = front.uvs[k];
        let p = DVec3::new(uv.x - 0.5 * size[0], uv.y - 0.5 * size[1], 0.0);
        start[k] = p + DVec3::Z * bump(k);
        start[back_of[k] as usize] = p - DVec3::Z * bump(k);
    }
    let target = FILL * 0.2 * size[0] * size[1] * size[0].min(size[1]);
    let volume = Volume {
        triangles: piece.triangles.clone(),
        target,
    };
    Setup {
        piece,
        start,
        pins: Vec::new(),
        tethers: Vec::new(),
        support: Support::default(),
        volume: Some(volume),
        params: Params {
            gravity: DVec3::ZERO,
            thickness: 0.003,
            contact: 0.4 * spacing,
            contact_exclude: 3.0 * spacing,
            gather_time: 2.0,
            ..Params::default()
        },
    }
}
