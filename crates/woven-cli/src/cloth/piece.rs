//! A piece of cloth: its particles, the output vertices (a particle may carry several, one per
//! side of a UV seam), the triangles, and the rest state of its constraints.
//!
//! UVs are material coordinates in metres of cloth at rest: one UV unit is one metre of
//! fabric along the yarn, so `|dP/du| = |dP/dv| = 1` where the cloth is not stretched, and the
//! rest length of every edge is the length of its UV segment.

use glam::{DVec2, DVec3};

/// A two-particle constraint: particles `a`, `b` and the rest length in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// First particle.
    pub a: u32,
    /// Second particle.
    pub b: u32,
    /// Rest length (m).
    pub rest: f64,
}

/// The topology and rest state of a cloth.
#[derive(Clone, Debug, Default)]
pub struct Piece {
    /// Particle count.
    pub particles: usize,
    /// The particle of each output vertex.
    pub vertex_particle: Vec<u32>,
    /// UV of each output vertex (metres of rest cloth).
    pub uvs: Vec<DVec2>,
    /// Triangles over output vertices, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Stretch constraints: every triangle edge, once per particle pair.
    pub edges: Vec<Pair>,
    /// Bending constraints: particles two apart along a yarn (rest: straight).
    pub bends: Vec<Pair>,
    /// A rest position of each particle in material space (for self-contact: pairs closer than
    /// a few spacings at rest are neighbours, not contacts).
    pub material: Vec<DVec3>,
}

/// The particle grid of a flat piece of `size` (metres) at about `spacing`: `(cols, rows, du,
/// dv)`, the counts rounded so that the spacings divide the size exactly.
pub fn sheet_dims(size: [f64; 2], spacing: f64) -> (usize, usize, f64, f64) {
    let cols = (size[0] / spacing).round() as usize + 1;
    let rows = (size[1] / spacing).round() as usize + 1;
    (
        cols,
        rows,
        size[0] / (cols - 1) as f64,
        size[1] / (rows - 1) as f64,
    )
}

/// A grid of `cols x rows` particles spaced `du` along u and `dv` along v; `wrap` joins the
/// last column to the first (a tube: the seam column is output twice, at u = 0 and at u = cols
/// du). Quads are split along alternating diagonals, so the mesh has no preferred shear.
pub fn grid(cols: usize, rows: usize, du: f64, dv: f64, wrap: bool) -> Piece {
    let vcols = cols + usize::from(wrap);
    let p = |i: usize, j: usize| (j * cols + i % cols) as u32;
    let v = |i: usize, j: usize| (j * vcols + i) as u32;
    let mut piece = Piece {
        particles: cols * rows,
        ..Default::default()
    };
    for j in 0..rows {
        for i in 0..vcols {
            piece.vertex_particle.push(p(i, j));
            piece.uvs.push(DVec2::new(i as f64 * du, j as f64 * dv));
        }
    }
    let circumference = cols as f64 * du;
    for j in 0..rows {
        for i in 0..cols {
            let (u, w) = (i as f64 * du, j as f64 * dv);
            piece.material.push(if wrap {
                let a = u / circumference * std::f64::consts::TAU;
                let r = circumference / std::f64::consts::TAU;
                DVec3::new(r * a.cos(), r * a.sin(), w)
            } else {
                DVec3::new(u, w, 0.0)
            });
        }
    }
    let qcols = if wrap { cols } else { cols - 1 };
    for j in 0..rows - 1 {
        for i in 0..qcols {
            let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
            if (i + j) % 2 == 0 {
                piece.triangles.push([a, b, c]);
                piece.triangles.push([a, c, d]);
            } else {
                piece.triangles.push([a, b, d]);
                piece.triangles.push([b, c, d]);
            }
        }
    }
    for j in 0..rows {
        for i in 0..cols {
            if wrap || i + 2 < cols {
                piece.bends.push(Pair {
                    a: p(i, j),
                    b: p(i + 2, j),
                    rest: 2.0 * du,
                });
            }
            if j + 2 < rows {
                piece.bends.push(Pair {
                    a: p(i, j),
                    b: p(i, j + 2),
                    rest: 2.0 * dv,
                });
            }
        }
    }
    piece.edges = edges_of(&piece);
    piece
}

/// Every triangle edge once per particle pair, rest length from the UVs, sorted (the order is
/// the solver's Gauss-Seidel order, so it is fixed).
pub fn edges_of(piece: &Piece) -> Vec<Pair> {
    let mut e: Vec<(u32, u32, f64)> = Vec::with_capacity(piece.triangles.len() * 3);
    for t in &piece.triangles {
        for k in 0..3 {
            let (va, vb) = (t[k], t[(k + 1) % 3]);
            let (a, b) = (
                piece.vertex_particle[va as usize],
                piece.vertex_particle[vb as usize],
            );
            let rest = (piece.uvs[va as usize] - piece.uvs[vb as usize]).length();
            e.push((a.min(b), a.max(b), rest));
        }
    }
    e.sort_by_key(|x| (x.0, x.1));
    e.dedup_by(|x, y| x.0 == y.0 && x.1 == y.1);
    e.into_iter()
        .map(|(a, b, rest)| Pair { a, b, rest })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tube_shares_its_seam_particles() {
        let g = grid(6, 3, 0.1, 0.2, true);
        assert_eq!(g.particles, 18);
        assert_eq!(g.uvs.len(), 21);
        assert_eq!(g.triangles.len(), 6 * 2 * 2);
        assert_eq!(g.vertex_particle[6], g.vertex_particle[0]);
        // Horizontal edges: 6 per row; vertical: 6 per row gap; one diagonal per quad.
        assert_eq!(g.edges.len(), 6 * 3 + 6 * 2 + 6 * 2);
        assert!(g.edges.iter().all(|e| e.rest > 0.09 && e.rest < 0.23));
        let flat = grid(4, 4, 0.1, 0.1, false);
        assert_eq!(flat.triangles.len(), 18);
        assert_eq!(flat.bends.len(), 2 * 4 * 2);
    }
}
