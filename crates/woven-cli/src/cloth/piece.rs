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
        cells: None,
        uv: None,
    };
    assemble(cols * rows, &[chart])
}

/// One panel of a sewn piece: a `cols x rows` grid of particles spaced `du` along u and `dv`
/// along v (a tube when `wrap`), its UVs starting at `uv_origin`. `particle[j * cols + i]` is the
/// particle at column `i`, row `j`: panels that name the same particle are sewn there (the
/// particle carries one output vertex per panel, with that panel's UV). A panel cut to a shape
/// (a T of body and sleeves) keeps only the grid cells of `cells`; the nodes of no kept cell
/// are not part of it (their `particle` entries are not read). A panel whose nodes are not
/// evenly spaced (a curved edge) gives each node's UV, and its rest state follows them.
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
    /// The cells kept, `cells[j * quads + i]` for the cell from node `(i, j)` to `(i + 1, j +
    /// 1)`, `quads` = `cols` around a tube, `cols - 1` across a sheet; `None` keeps them all.
    pub cells: Option<Vec<bool>>,
    /// The UV of each node row by row (m), for a panel not evenly spaced (around a tube the
    /// seam column's second copy is one circumference `cols du` on); `None` puts node `(i, j)`
    /// at `uv_origin + (i du, j dv)`.
    pub uv: Option<Vec<DVec2>>,
}

impl Chart {
    /// UV of node `(i, j)` (`i` up to `cols`, the seam column of a tube twice).
    fn node_uv(&self, i: usize, j: usize) -> DVec2 {
        match &self.uv {
            // A tube's seam column again, one circumference on.
            Some(uv) if i >= self.cols => {
                uv[j * self.cols + i % self.cols] + DVec2::new(self.cols as f64 * self.du, 0.0)
            }
            Some(uv) => uv[j * self.cols + i],
            None => self.uv_origin + DVec2::new(i as f64 * self.du, j as f64 * self.dv),
        }
    }

    /// Rest length from node `(i, j)` to `(i + di, j + dj)`, `even` if the nodes are evenly
    /// spaced.
    fn rest(&self, (i, j): (usize, usize), (di, dj): (usize, usize), even: f64) -> f64 {
        match self.uv {
            Some(_) => (self.node_uv(i + di, j + dj) - self.node_uv(i, j)).length(),
            None => even,
        }
    }

    /// Cells across a row.
    fn quads(&self) -> usize {
        if self.wrap { self.cols } else { self.cols - 1 }
    }

    /// Whether cell `(i, j)` is kept (false outside the grid).
    fn cell(&self, i: isize, j: isize) -> bool {
        let q = self.quads() as isize;
        let i = if self.wrap { i.rem_euclid(q) } else { i };
        if i < 0 || j < 0 || i >= q || j >= self.rows as isize - 1 {
            return false;
        }
        self.cells
            .as_ref()
            .is_none_or(|c| c[j as usize * q as usize + i as usize])
    }

    /// Whether node `(i, j)` (`i` up to `cols`, the seam column of a tube twice) is a corner
    /// of a kept cell: part of the panel.
    pub fn node(&self, i: usize, j: usize) -> bool {
        let (i, j) = (i as isize, j as isize);
        self.cell(i - 1, j - 1) || self.cell(i, j - 1) || self.cell(i - 1, j) || self.cell(i, j)
    }

    /// Whether the edge from node `(i, j)` to `(i + 1, j)` borders a kept cell.
    fn edge_u(&self, i: usize, j: usize) -> bool {
        let (i, j) = (i as isize, j as isize);
        self.cell(i, j - 1) || self.cell(i, j)
    }

    /// Whether the edge from node `(i, j)` to `(i, j + 1)` borders a kept cell.
    fn edge_v(&self, i: usize, j: usize) -> bool {
        let (i, j) = (i as isize, j as isize);
        self.cell(i - 1, j) || self.cell(i, j)
    }
}

/// Material positions of different panels lie this far apart (m), so particles of two panels
/// are never rest neighbours (except through a shared particle): cloth-cloth contact acts
/// between panels.
const PANEL_APART: f64 = 100.0;

/// A piece of `particles` particles sewn from `charts`. Per panel: output vertices row by row
/// (a tube's seam column twice) for the nodes of its kept cells, those cells split along
/// alternating diagonals, bending pairs two apart along each yarn where both edges between
/// them are in the panel; stretch constraints on every triangle edge once. A particle's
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
        let p = |i: usize, j: usize| c.particle[j * cols + i % cols];
        let mut vertex = vec![u32::MAX; vcols * rows];
        for j in 0..rows {
            for i in 0..vcols {
                if c.node(i, j) {
                    vertex[j * vcols + i] = piece.uvs.len() as u32;
                    piece.vertex_particle.push(p(i, j));
                    piece.uvs.push(c.node_uv(i, j));
                }
            }
        }
        let v = |i: usize, j: usize| vertex[j * vcols + i];
        let circumference = cols as f64 * du;
        let shift = DVec3::X * (PANEL_APART * k as f64);
        for j in 0..rows {
            for i in 0..cols {
                if !c.node(i, j) {
                    continue;
                }
                let q = p(i, j) as usize;
                if placed[q] {
                    continue;
                }
                placed[q] = true;
                let (u, w) = match c.uv {
                    Some(_) => (c.node_uv(i, j) - c.uv_origin).into(),
                    None => (i as f64 * du, j as f64 * dv),
                };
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
        for j in 0..rows - 1 {
            for i in 0..c.quads() {
                if !c.cell(i as isize, j as isize) {
                    continue;
                }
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
                if (c.wrap || i + 2 < cols) && c.edge_u(i, j) && c.edge_u(i + 1, j) {
                    piece.bends.push(Pair {
                        a: p(i, j),
                        b: p(i + 2, j),
                        rest: c.rest((i, j), (2, 0), 2.0 * du),
                    });
                }
                if j + 2 < rows && c.edge_v(i, j) && c.edge_v(i, j + 1) {
                    piece.bends.push(Pair {
                        a: p(i, j),
                        b: p(i, j + 2),
                        rest: c.rest((i, j), (0, 2), 2.0 * dv),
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
            cells: None,
            uv: None,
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
        // An L of three cells cut from a 3 x 3 grid (the top right cell dropped), its top row
        // drawn down by 0.05: 8 nodes, 6 triangles, 13 edges, the bends only along whole rows
        // and columns, rest lengths from the UVs.
        let uv: Vec<DVec2> = (0..9)
            .map(|k| {
                DVec2::new(
                    (k % 3) as f64 * 0.1,
                    (k / 3) as f64 * 0.1 - if k >= 6 { 0.05 } else { 0.0 },
                )
            })
            .collect();
        let l = Chart {
            cols: 3,
            rows: 3,
            du: 0.1,
            dv: 0.1,
            wrap: false,
            uv_origin: DVec2::ZERO,
            particle: (0..9).collect(),
            cells: Some(vec![true, true, true, false]),
            uv: Some(uv),
        };
        let cut = assemble(9, &[l]);
        assert_eq!(cut.uvs.len(), 8);
        assert!(!cut.vertex_particle.contains(&8));
        assert_eq!(cut.triangles.len(), 6);
        assert_eq!(cut.edges.len(), 13);
        assert_eq!(cut.bends.len(), 4);
        let rest = |a: u32, b: u32| {
            cut.edges
                .iter()
                .find(|e| (e.a, e.b) == (a, b))
                .unwrap()
                .rest
        };
        assert!((rest(3, 6) - 0.05).abs() < 1e-12 && (rest(6, 7) - 0.1).abs() < 1e-12);
        let flat = grid(4, 4, 0.1, 0.1, false);
        assert_eq!(flat.triangles.len(), 18);
        assert_eq!(flat.bends.len(), 2 * 4 * 2);
    }
}
