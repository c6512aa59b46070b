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
    let chart = Chart {
        cols,
        rows,
        du,
        dv,
        wrap,
        uv_origin: DVec2::ZERO,
        particle: (0..(cols * rows) as u32).collect(),
    };
    assemble(cols * rows, &[chart])
}

/// One panel of a sewn piece: a `cols x rows` grid of particles spaced `du` along u and `dv`
/// along v (a tube when `wrap`), its UVs starting at `uv_origin`. `particle[j * cols + i]` is the
/// particle at column `i`, row `j`: panels that name the same particle are sewn there (the
/// particle carries one output vertex per panel, with that panel's UV).
#[derive(Clone, Debug)]
pub struct Chart {
    /// Columns (around a tube: the seam column is not repeated).
    pub cols: usize,
    /// Rows.
    pub rows: usize,
    /// Spacing along u (m).
    pub du: f64,
    /// Spacing along v (m).
    pub dv: f64,
    /// The last column joins the first.
    pub wrap: bool,
    /// UV of column 0, row 0 (m).
    pub uv_origin: DVec2,
    /// The particle of each grid node, row by row.
    pub particle: Vec<u32>,
}

/// Material positions of different panels lie this far apart (m), so particles of two panels
/// are never rest neighbours (except through a shared particle): cloth-cloth contact acts
/// between panels.
const PANEL_APART: f64 = 100.0;

/// A piece of `particles` particles sewn from `charts`. Per panel: output vertices row by row
/// (a tube's seam column twice), quads split along alternating diagonals, bending pairs two
/// apart along each yarn; stretch constraints on every triangle edge once. A particle's
/// material position is its place in the first panel naming it: flat for a sheet, on the rest
/// cylinder for a tube, panel `k` moved [`PANEL_APART`] `k` along x.
pub fn assemble(particles: usize, charts: &[Chart]) -> Piece {
    let mut piece = Piece {
        particles,
        material: vec![DVec3::ZERO; particles],
        ..Default::default()
    };
    let mut placed = vec![false; particles];
    for (k, c) in charts.iter().enumerate() {
        let (cols, rows, du, dv) = (c.cols, c.rows, c.du, c.dv);
        let vcols = cols + usize::from(c.wrap);
        let base = piece.uvs.len() as u32;
        let p = |i: usize, j: usize| c.particle[j * cols + i % cols];
        let v = |i: usize, j: usize| base + (j * vcols + i) as u32;
        for j in 0..rows {
            for i in 0..vcols {
                piece.vertex_particle.push(p(i, j));
                piece
                    .uvs
                    .push(c.uv_origin + DVec2::new(i as f64 * du, j as f64 * dv));
            }
        }
        let circumference = cols as f64 * du;
        let shift = DVec3::X * (PANEL_APART * k as f64);
        for j in 0..rows {
            for i in 0..cols {
                let q = p(i, j) as usize;
                if placed[q] {
                    continue;
                }
                placed[q] = true;
                let (u, w) = (i as f64 * du, j as f64 * dv);
                piece.material[q] = shift
                    + if c.wrap {
                        let a = u / circumference * std::f64::consts::TAU;
                        let r = circumference / std::f64::consts::TAU;
                        DVec3::new(r * a.cos(), r * a.sin(), w)
                    } else {
                        DVec3::new(u, w, 0.0)
                    };
            }
        }
        let qcols = if c.wrap { cols } else { cols - 1 };
        for j in 0..rows - 1 {
            for i in 0..qcols {
                let (a, b, cc, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
                if (i + j) % 2 == 0 {
                    piece.triangles.push([a, b, cc]);
                    piece.triangles.push([a, cc, d]);
                } else {
                    piece.triangles.push([a, b, d]);
                    piece.triangles.push([b, cc, d]);
                }
            }
        }
        for j in 0..rows {
            for i in 0..cols {
                if c.wrap || i + 2 < cols {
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
        // Two 3 x 3 sheets sewn along a column: the second's first column is the first's last.
        let sheet = |particle: Vec<u32>, u0: f64| Chart {
            cols: 3,
            rows: 3,
            du: 0.1,
            dv: 0.1,
            wrap: false,
            uv_origin: DVec2::new(u0, 0.0),
            particle,
        };
        let left = sheet((0..9).collect(), 0.0);
        let right = sheet(
            (0..3)
                .flat_map(|j| [3 * j + 2, 9 + 2 * j, 10 + 2 * j])
                .collect(),
            0.2,
        );
        let sewn = assemble(15, &[left, right]);
        assert_eq!(sewn.uvs.len(), 18);
        assert_eq!(sewn.triangles.len(), 16);
        // 16 edges per sheet (6 along u, 6 along v, 4 diagonals), the shared column's 2 once.
        assert_eq!(sewn.edges.len(), 2 * 16 - 2);
        assert!(sewn.material[9].x > 50.0 && sewn.material[2].x < 1.0);
        let flat = grid(4, 4, 0.1, 0.1, false);
        assert_eq!(flat.triangles.len(), 18);
        assert_eq!(flat.bends.len(), 2 * 4 * 2);
    }
}
