//! A sweater cut as a T, body and sleeves in one (kimono sleeves): a front and a back panel,
//! each a body `size[0] / 2` wide and `size[1]` long with a sleeve band [`SLEEVE_DEPTH`] deep
//! running [`SLEEVE_LENGTH`] out from each side of its top, sewn to each other (shared
//! particles) along the side seams, under the sleeves and over the sleeves and shoulders up to
//! the neck; hem, cuffs and the neck stay open. The neck is [`NECK_WIDTH`] wide in the top
//! seam and scooped out of the panels, a raised cosine [`NECK_FRONT`] deep in front and
//! [`NECK_BACK`] at the back: the columns under it are shortened, their top
//! [`NECK_ROWS`] rows drawn closer, so the neckline is the panel's smooth top edge. So a
//! sleeve is `2 SLEEVE_DEPTH` around and the body `size[0]`, and body and sleeves are one
//! cloth.
//!
//! It is dressed the way a flat-cut garment is: the two panels start flat, a few millimetres
//! apart, round a body shrunk to [`GROW_FROM`] of its size (each part about its centre or
//! axis), which grows to its full size during the first second (`Params::grow_from`); the
//! garment then hangs from its shoulder seams over the shoulders and the arms, held out to the
//! sides (a display form). Nothing is pinned.
//!
//! Layout: z up, the body on the z axis, the top seams at [`TOP`], the front facing -y. Front
//! panel: u along +x, v up (v = 0 at the hem); the back panel's u runs along -x (so both face
//! out), its v the same. The warp (v) hangs down the body and runs round the sleeves, as in a
//! kimono sleeve cut with the body.

use glam::{DVec2, DVec3};

use super::piece::{Chart, assemble};
use super::solver::{Params, Pin, Setup};
use super::support::{Solid, Support};

/// Height of the shoulder and sleeve seams before the garment settles onto the body (m).
pub const TOP: f64 = 1.47;
/// Depth of a sleeve band, half its circumference (m of fabric).
pub const SLEEVE_DEPTH: f64 = 0.18;
/// Sleeve length from the body's side seam to the cuff (m of fabric).
pub const SLEEVE_LENGTH: f64 = 0.44;
/// Width of the neck opening in the top seam (m of fabric).
pub const NECK_WIDTH: f64 = 0.24;
/// Depth of the neck's scoop at the front (m of fabric): a straight edge across the seam's gap
/// would have to be longer than the gap to pass round the neck.
pub const NECK_FRONT: f64 = 0.08;
/// Depth of the neck's scoop at the back (m of fabric).
pub const NECK_BACK: f64 = 0.02;
/// Rows of a column under the neck that take up its scoop.
pub const NECK_ROWS: usize = 8;
/// The body starts at this fraction of its size.
pub const GROW_FROM: f64 = 0.02;
/// Rounds of the final relaxation: four times the rule (which leaves 2.9 % strain where the
/// cloth passes over the shoulders beside the neck; these, 2.1 %).
const RELAX_ROUNDS_SWEATER: usize = 4 * super::solver::RELAX_ROUNDS;
/// The panels start this far in front of and behind the plane y = 0, except on the seams (m).
const START_APART: f64 = 0.004;
/// Height of the shoulders' axis (m).
const SHOULDER_Z: f64 = 1.40;
/// The right arm's axis (the left is its mirror image in x): held out to the side, dropping a
/// little to the hand.
const ARM_START: DVec3 = DVec3::new(0.12, 0.0, 1.40);
const ARM_END: DVec3 = DVec3::new(0.74, 0.0, 1.36);
/// Arm radius (m).
const ARM_RADIUS: f64 = 0.038;

/// The body: chest (a rounded box), shoulders, neck and arms (capsules).
pub(super) fn body() -> Support {
    let mut solids = vec![
        Solid::RoundedBox {
            centre: DVec3::new(0.0, 0.0, 1.12),
            half: DVec3::new(0.145, 0.09, 0.25),
            round: 0.08,
        },
        Solid::Capsule {
            a: DVec3::new(-0.11, 0.0, SHOULDER_Z),
            b: DVec3::new(0.11, 0.0, SHOULDER_Z),
            radius: 0.05,
        },
        Solid::Capsule {
            a: DVec3::new(0.0, 0.0, 1.40),
            b: DVec3::new(0.0, 0.0, 1.56),
            radius: 0.055,
        },
    ];
    for end in [ARM_END, DVec3::new(-ARM_END.x, ARM_END.y, ARM_END.z)] {
        let start = DVec3::new(ARM_START.x * end.x.signum(), ARM_START.y, ARM_START.z);
        solids.push(Solid::Capsule {
            a: start,
            b: end,
            radius: ARM_RADIUS,
        });
    }
    Support { solids }
}

/// The T both panels are cut to, on a grid of `cols x rows` nodes (node column `centre` on
/// x = 0): which cells they keep and which nodes are on a seam the two share.
struct Cut {
    cols: usize,
    rows: usize,
    centre: usize,
    body: usize,
    sleeve: usize,
    neck: usize,
    band: usize,
}

impl Cut {
    /// Column distance of node or cell column `i` from the centre line, in half columns.
    fn half_columns(&self, twice_i: isize) -> usize {
        (twice_i - 2 * self.centre as isize).unsigned_abs()
    }

    /// Whether cell `(i, j)` is cloth: the body's cells, and the sleeve band's.
    fn cell(&self, i: usize, j: usize) -> bool {
        let h = self.half_columns(2 * i as isize + 1);
        h < 2 * self.body || (j >= self.rows - 1 - self.band && h < 2 * (self.body + self.sleeve))
    }

    /// The rest position of node `(i, j)` in the plane of the T (m: x across, from the centre
    /// line; z up, from the hem), the columns under the neck shortened by a raised cosine
    /// `scoop` deep (it meets the top seam tangentially, so no cell is sheared much).
    fn rest(&self, (i, j): (usize, usize), (du, dv): (f64, f64), scoop: f64) -> DVec2 {
        let x = (i as f64 - self.centre as f64) * du;
        let z = j as f64 * dv;
        let r = x.abs() / (self.neck as f64 * du);
        let first = (self.rows - 1).saturating_sub(NECK_ROWS);
        if r >= 1.0 || j <= first {
            return DVec2::new(x, z);
        }
        let depth = scoop * 0.5 * (1.0 + (std::f64::consts::PI * r).cos());
        let t = (j - first) as f64 / (self.rows - 1 - first) as f64;
        DVec2::new(x, z - t * depth)
    }

    /// The kept cells in a chart's order, its columns along +x or (`mirrored`) along -x.
    fn cells(&self, mirrored: bool) -> Vec<bool> {
        let q = self.cols - 1;
        (0..self.rows - 1)
            .flat_map(|j| (0..q).map(move |i| (if mirrored { q - 1 - i } else { i }, j)))
            .map(|(i, j)| self.cell(i, j))
            .collect()
    }

    /// Whether node `(i, j)` is on a seam: a side seam, under a sleeve, or over a sleeve and
    /// shoulder up to the neck.
    fn seam(&self, i: usize, j: usize) -> bool {
        let a = self.half_columns(2 * i as isize) / 2;
        let underarm = self.rows - 1 - self.band;
        (a == self.body && j <= underarm)
            || (j == underarm && a >= self.body && a <= self.body + self.sleeve)
            || (j == self.rows - 1 && a >= self.neck && a <= self.body + self.sleeve)
    }
}

pub(super) fn setup(size: [f64; 2], spacing: f64) -> Setup {
    let body = ((0.25 * size[0] / spacing).round() as usize).max(2);
    let du = 0.25 * size[0] / body as f64;
    let sleeve = ((SLEEVE_LENGTH / du).round() as usize).max(2);
    let neck = ((0.5 * NECK_WIDTH / du).round() as usize).clamp(1, body - 1);
    let rows = (size[1] / spacing).round() as usize + 1;
    let dv = size[1] / (rows - 1) as f64;
    let band = ((SLEEVE_DEPTH / dv).round() as usize).clamp(2, rows - 2);
    let cut = Cut {
        cols: 2 * (body + sleeve) + 1,
        rows,
        centre: body + sleeve,
        body,
        sleeve,
        neck,
        band,
    };
    let cols = cut.cols;
    // The T as a chart (particles and UVs given per panel below): its nodes are the panels'.
    let shape = Chart {
        cols,
        rows,
        du,
        dv,
        wrap: false,
        uv_origin: DVec2::ZERO,
        particle: Vec::new(),
        cells: Some(cut.cells(false)),
        uv: None,
    };
    let node = |i: usize, j: usize| shape.node(i, j);
    // Particles: the front's nodes, then the back's off the seams.
    let mut front = vec![u32::MAX; cols * rows];
    let mut back = vec![u32::MAX; cols * rows];
    let mut particles = 0u32;
    for j in 0..rows {
        for i in 0..cols {
            if node(i, j) {
                front[j * cols + i] = particles;
                particles += 1;
            }
        }
    }
    for j in 0..rows {
        for i in 0..cols {
            if node(i, j) {
                back[j * cols + i] = if cut.seam(i, j) {
                    front[j * cols + i]
                } else {
                    particles += 1;
                    particles - 1
                };
            }
        }
    }
    // UVs: the front's u along +x, the back's along -x (its chart's column i is the grid's
    // column cols - 1 - i), u = 0 at the left cuff as seen from outside; v up from the hem.
    let width = (cols - 1) as f64 * du;
    let node_uv = |i: usize, j: usize, scoop: f64| cut.rest((i, j), (du, dv), scoop);
    let front_uv: Vec<DVec2> = (0..rows)
        .flat_map(|j| (0..cols).map(move |i| (i, j)))
        .map(|(i, j)| node_uv(i, j, NECK_FRONT) + DVec2::new(0.5 * width, 0.0))
        .collect();
    let back_uv: Vec<DVec2> = (0..rows)
        .flat_map(|j| (0..cols).map(move |i| (cols - 1 - i, j)))
        .map(|(i, j)| {
            let r = node_uv(i, j, NECK_BACK);
            DVec2::new(0.5 * width - r.x, r.y)
        })
        .collect();
    let mirrored: Vec<u32> = (0..rows)
        .flat_map(|j| (0..cols).map(move |i| (j, cols - 1 - i)))
        .map(|(j, i)| back[j * cols + i])
        .collect();
    let front_chart = Chart {
        particle: front.clone(),
        uv: Some(front_uv),
        ..shape.clone()
    };
    let back_chart = Chart {
        particle: mirrored,
        cells: Some(cut.cells(true)),
        uv: Some(back_uv),
        ..shape.clone()
    };
    let piece = assemble(particles as usize, &[front_chart, back_chart]);

    let hem = TOP - size[1];
    let mut start = vec![DVec3::ZERO; particles as usize];
    for j in 0..rows {
        for i in 0..cols {
            if !node(i, j) {
                continue;
            }
            let apart = if cut.seam(i, j) { 0.0 } else { START_APART };
            let f = node_uv(i, j, NECK_FRONT);
            let b = node_uv(i, j, NECK_BACK);
            start[front[j * cols + i] as usize] = DVec3::new(f.x, -apart, hem + f.y);
            start[back[j * cols + i] as usize] = DVec3::new(b.x, apart, hem + b.y);
        }
    }
    // Held at the top seams while the body grows.
    let pins = (0..cols)
        .filter(|&i| node(i, rows - 1) && cut.seam(i, rows - 1))
        .map(|i| {
            let k = front[(rows - 1) * cols + i];
            Pin {
                particle: k,
                from: start[k as usize],
                to: start[k as usize],
            }
        })
        .collect();
    Setup {
        piece,
        start,
        pins,
        tethers: Vec::new(),
        support: self::body(),
        volume: None,
        params: Params {
            grow_from: GROW_FROM,
            release_pins: true,
            relax_rounds: RELAX_ROUNDS_SWEATER,
            ..Params::hung(spacing, 0.002, true)
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_panels_are_one_cloth_sewn_round_the_t() {
        let s = setup([1.05, 0.62], 0.02);
        let p = &s.piece;
        // Every particle of the body is a particle of a triangle; the two panels share the
        // seams, so one connected cloth; the open edges (used by one triangle) are the hem,
        // the two cuffs and the neck.
        let mut parent: Vec<usize> = (0..p.particles).collect();
        fn find(parent: &mut [usize], k: usize) -> usize {
            let mut k = k;
            while parent[k] != k {
                parent[k] = parent[parent[k]];
                k = parent[k];
            }
            k
        }
        for e in &p.edges {
            let (a, b) = (
                find(&mut parent, e.a as usize),
                find(&mut parent, e.b as usize),
            );
            parent[a] = b;
        }
        let root = find(&mut parent, 0);
        assert!((0..p.particles).all(|k| find(&mut parent, k) == root));
        let mut uses = std::collections::HashMap::new();
        for t in &p.triangles {
            for k in 0..3 {
                let (a, b) = (
                    p.vertex_particle[t[k] as usize],
                    p.vertex_particle[t[(k + 1) % 3] as usize],
                );
                *uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        assert!(uses.values().all(|&n| n <= 2));
        let open: Vec<(u32, u32)> = uses
            .iter()
            .filter(|(_, n)| **n == 1)
            .map(|(e, _)| *e)
            .collect();
        // They form four loops: the hem (the chest round), two cuffs (a sleeve round) and
        // the neck (the top seam's gap, front and back, and the scoops' sides).
        let mut loop_of: Vec<usize> = (0..p.particles).collect();
        for &(a, b) in &open {
            let (a, b) = (
                find(&mut loop_of, a as usize),
                find(&mut loop_of, b as usize),
            );
            loop_of[a] = b;
        }
        let mut loops: std::collections::BTreeMap<usize, (f64, DVec3, usize)> = Default::default();
        let rest: std::collections::HashMap<(u32, u32), f64> =
            p.edges.iter().map(|e| ((e.a, e.b), e.rest)).collect();
        for &(a, b) in &open {
            let (pa, pb) = (s.start[a as usize], s.start[b as usize]);
            let l = loops.entry(find(&mut loop_of, a as usize)).or_default();
            l.0 += rest[&(a, b)];
            l.1 += 0.5 * (pa + pb);
            l.2 += 1;
        }
        assert_eq!(loops.len(), 4, "{loops:?}");
        let (hem, cuff_x) = (TOP - 0.62, 0.2625 + SLEEVE_LENGTH);
        let mut found = [0; 3];
        for (length, sum, n) in loops.values() {
            let m = *sum / *n as f64;
            if (m.z - hem).abs() < 1e-6 {
                assert!((length - 1.05).abs() < 1e-9, "hem {length}");
                found[0] += 1;
            } else if (m.x.abs() - cuff_x).abs() < 0.02 {
                assert!((length - 2.0 * SLEEVE_DEPTH).abs() < 0.021, "cuff {length}");
                found[1] += 1;
            } else {
                // The neck: two raised cosines across the top seam's gap (their arc length
                // summed finely; the rim is a polygon inscribed in them).
                let a = 0.5 * NECK_WIDTH;
                let arc = |depth: f64| {
                    let z = |x: f64| depth * 0.5 * (1.0 + (std::f64::consts::PI * x / a).cos());
                    (0..1000)
                        .map(|k| {
                            let (x0, x1) = (
                                -a + 2.0 * a * k as f64 / 1000.0,
                                -a + 2.0 * a * (k + 1) as f64 / 1000.0,
                            );
                            (DVec2::new(x1, z(x1)) - DVec2::new(x0, z(x0))).length()
                        })
                        .sum::<f64>()
                };
                let want = arc(NECK_FRONT) + arc(NECK_BACK);
                assert!(m.x.abs() < 1e-9 && m.z > TOP - NECK_FRONT, "neck at {m}");
                assert!((length - want).abs() < 0.01, "neck {length} vs {want}");
                found[2] += 1;
            }
        }
        assert_eq!(found, [1, 2, 1]);
        // Both panels face out: the front's triangles towards -y, the back's towards +y.
        // (The front's vertices come first, vertex k on particle k.)
        let front = (0..p.uvs.len())
            .position(|k| p.vertex_particle[k] as usize != k)
            .unwrap();
        for (k, t) in p.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|v| s.start[p.vertex_particle[v as usize] as usize]);
            let n = (b - a).cross(c - a);
            let want = if (t[0] as usize) < front { -1.0 } else { 1.0 };
            assert!(n.y * want > 0.0, "triangle {k}: normal {n}");
        }
        // The start stays out of the shrunk body.
        for q in &s.start {
            let d = s.support.grown(GROW_FROM).distance(*q);
            assert!(d > 0.5 * s.params.thickness, "{q}: {d}");
        }
    }
}
