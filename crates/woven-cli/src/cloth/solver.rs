//! Extended position-based dynamics (XPBD) with small steps: each frame is cut into substeps,
//! each substep predicts positions under gravity and projects every constraint once
//! (Gauss-Seidel, in a fixed order, on one thread), so a run is the same on every machine
//! that rounds the same way.
//!
//! Constraints: stretch (every triangle edge, inextensible), bending (particles two apart
//! along a yarn, compliant), pins (moved along a path, then held), tethers (a particle stays
//! within its rest distance of a pinned particle: long-range attachments that keep a hanging
//! cloth from stretching), an optional enclosed volume (an inflated cushion), cloth-cloth
//! contact and the support (with friction). A garment cut flat can be dressed: the support
//! grows from a fraction of its size while pins hold the garment, then the pins let go.
//!
//! Settle criterion: after the pins have reached their places, the cloth is settled when the
//! fastest particle moves slower than [`Params::settle_speed`] over each of
//! [`Params::settle_frames`] consecutive frames.

use glam::DVec3;

use super::piece::Piece;
use super::self_contact::candidate_pairs;
use super::support::Support;

/// Simulation parameters.
#[derive(Clone, Debug)]
pub struct Params {
    /// Gravity (m/s²).
    pub gravity: DVec3,
    /// Frame length (s): contacts are searched and the settle criterion is checked per frame.
    pub frame: f64,
    /// Substeps per frame.
    pub substeps: u32,
    /// Gauss-Seidel sweeps of the stretch constraints per substep.
    pub iterations: u32,
    /// The stretch sweeps of a substep alternate forward and backward through the edges
    /// (symmetric Gauss-Seidel; with an even `iterations`) instead of all running forward.
    ///
    /// A forward sweep is, about a solution, a product of projections in a fixed order: a
    /// non-symmetric map, whose complex eigenvalues, with the velocity taken from the
    /// positions, can keep a taut free span of cloth ringing at a few tens of hertz without
    /// decay (the seat's throw spanned from the sofa's back to its seat, with its ends held by
    /// friction). A forward sweep followed by the backward one is that product's transpose
    /// times itself: symmetric, its eigenvalues real in [0, 1], which the velocity update only
    /// damps. Only the seat sweeps this way: the other shapes settle with forward sweeps and
    /// meet their acceptance as committed, and do not all with alternating ones (docs/cloth.md).
    pub symmetric_stretch: bool,
    /// Velocity damping (1/s).
    pub damping: f64,
    /// Bending compliance (m/N; 0 is rigid).
    pub bend_compliance: f64,
    /// Cloth thickness (m): the mid-surface keeps half of it from the support.
    pub thickness: f64,
    /// Distance kept between particles of different parts of the cloth (m).
    pub contact: f64,
    /// Particles closer than this at rest are neighbours, never contacts (m).
    pub contact_exclude: f64,
    /// Coulomb friction coefficient against the support.
    pub friction: f64,
    /// Time the pins take to reach their places (s).
    pub gather_time: f64,
    /// Settled: the fastest particle is slower than this (m/s) ...
    pub settle_speed: f64,
    /// ... over this many consecutive frames.
    pub settle_frames: u32,
    /// Give up (an error) after this much simulated time (s).
    pub max_time: f64,
    /// The closing stretch sweeps of the final relaxation each end with a projection onto the
    /// support (a garment drawn over narrow body parts, which the stretch sweeps alone pull the
    /// cloth into).
    pub final_support: bool,
    /// The support starts at this fraction of its size (each part scaled about its centre or
    /// axis, [`Support::grown`]) and grows to its full size during the gathering time (1: it
    /// does not grow): a garment cut as flat front and back panels is laid round the thin
    /// body and dressed as the body fills out.
    pub grow_from: f64,
    /// The pins hold only during the gathering time, then let go (a garment held at its
    /// shoulders while the body grows into it, then left to hang).
    pub release_pins: bool,
    /// Rounds of the final relaxation ([`RELAX_ROUNDS`] unless a shape needs more to converge).
    pub relax_rounds: usize,
}

impl Params {
    /// A garment hung on a body (skirt, trousers, sweater): pinned over one second, `thickness`
    /// kept from the body, cloth-cloth contacts at 0.4 of the particle `spacing` between
    /// particles more than three spacings apart in the cloth, and `final_support` as given.
    pub fn hung(spacing: f64, thickness: f64, final_support: bool) -> Params {
        Params {
            gather_time: 1.0,
            thickness,
            contact: 0.4 * spacing,
            contact_exclude: 3.0 * spacing,
            final_support,
            ..Params::default()
        }
    }
}

impl Default for Params {
    fn default() -> Self {
        Params {
            gravity: DVec3::new(0.0, 0.0, -9.81),
            frame: 1.0 / 60.0,
            substeps: 16,
            iterations: 4,
            symmetric_stretch: false,
            damping: 2.0,
            bend_compliance: 2e-4,
            thickness: 0.003,
            contact: 0.008,
            contact_exclude: 0.06,
            friction: 0.5,
            gather_time: 0.0,
            settle_speed: 2e-3,
            settle_frames: 30,
            max_time: 40.0,
            final_support: false,
            grow_from: 1.0,
            release_pins: false,
            relax_rounds: RELAX_ROUNDS,
        }
    }
}

/// A particle held in place: it moves from `from` to `to` during the gathering time
/// (smoothstep in time), then stays at `to`.
#[derive(Clone, Copy, Debug)]
pub struct Pin {
    /// The particle.
    pub particle: u32,
    /// Start.
    pub from: DVec3,
    /// End.
    pub to: DVec3,
}

/// `particle` stays within `max` of the pinned particle `anchor`.
#[derive(Clone, Copy, Debug)]
pub struct Tether {
    /// The free particle.
    pub particle: u32,
    /// The pinned particle.
    pub anchor: u32,
    /// Its rest distance along the cloth (m).
    pub max: f64,
}

impl Tether {
    /// A tether from `particle` to `anchor` of a grid spaced `du` × `dv`, `columns` and `rows`
    /// apart: its rest distance is the straight line across the rest grid.
    pub fn across_grid(
        particle: usize,
        anchor: usize,
        (columns, rows): (usize, usize),
        (du, dv): (f64, f64),
    ) -> Tether {
        Tether {
            particle: particle as u32,
            anchor: anchor as u32,
            max: ((columns as f64 * du).powi(2) + (rows as f64 * dv).powi(2)).sqrt(),
        }
    }
}

/// Tethers from every free particle of `piece` to the nearest of `anchors` along the cloth:
/// the shortest path over the stretch edges (Dijkstra from all anchors at once, ties to the
/// lower index), its length the tether's rest distance. A path along edges is never shorter
/// than the cloth between its ends, so a tether only stops stretching, never pulls.
pub fn tethers_along_edges(piece: &Piece, anchors: &[u32]) -> Vec<Tether> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let n = piece.particles;
    let mut next: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
    for e in &piece.edges {
        next[e.a as usize].push((e.b, e.rest));
        next[e.b as usize].push((e.a, e.rest));
    }
    let mut best = vec![(f64::INFINITY, u32::MAX); n];
    // Distances are non-negative, so their bit patterns order like the numbers.
    let mut heap = BinaryHeap::new();
    for &a in anchors {
        best[a as usize] = (0.0, a);
        heap.push(Reverse((0u64, a, a)));
    }
    while let Some(Reverse((bits, k, anchor))) = heap.pop() {
        let d = f64::from_bits(bits);
        if (d, anchor) != best[k as usize] {
            continue;
        }
        for &(m, rest) in &next[k as usize] {
            let nd = d + rest;
            let cur = best[m as usize];
            if nd < cur.0 || (nd == cur.0 && anchor < cur.1) {
                best[m as usize] = (nd, anchor);
                heap.push(Reverse((nd.to_bits(), m, anchor)));
            }
        }
    }
    (0..n as u32)
        .filter(|&k| best[k as usize].0 > 0.0 && best[k as usize].0.is_finite())
        .map(|k| Tether {
            particle: k,
            anchor: best[k as usize].1,
            max: best[k as usize].0,
        })
        .collect()
}

/// The closed surface of `triangles` (particle indices, outward) is filled from its initial
/// volume to `target` during the gathering time, then keeps it.
#[derive(Clone, Debug)]
pub struct Volume {
    /// Triangles of particles.
    pub triangles: Vec<[u32; 3]>,
    /// Volume (m³).
    pub target: f64,
}

/// A cloth to simulate.
#[derive(Clone, Debug)]
pub struct Setup {
    /// Its topology and rest state.
    pub piece: Piece,
    /// Initial particle positions.
    pub start: Vec<DVec3>,
    /// Pins.
    pub pins: Vec<Pin>,
    /// Tethers.
    pub tethers: Vec<Tether>,
    /// What the cloth collides with.
    pub support: Support,
    /// An enclosed volume, if any.
    pub volume: Option<Volume>,
    /// Parameters.
    pub params: Params,
}

/// The settled state.
#[derive(Clone, Debug)]
pub struct Settled {
    /// Particle positions.
    pub positions: Vec<DVec3>,
    /// Simulated time (s).
    pub time: f64,
    /// Speed of the fastest particle over the last frame (m/s).
    pub max_speed: f64,
}

fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Run the simulation until the cloth settles; an error if it has not by `max_time`.
pub fn settle(s: &Setup) -> Result<Settled, String> {
    let prm = &s.params;
    let n = s.piece.particles;
    let mut x = s.start.clone();
    let mut v = vec![DVec3::ZERO; n];
    let mut w = vec![1.0f64; n];
    for p in &s.pins {
        w[p.particle as usize] = 0.0;
    }
    let mut p = x.clone();
    let h = prm.frame / f64::from(prm.substeps);
    let damp = (-prm.damping * h).exp();
    let bend_alpha = prm.bend_compliance / (h * h);
    let offset = 0.5 * prm.thickness;
    let mut t = 0.0;
    let mut calm = 0;
    let mut released = false;
    let mut frame_start = x.clone();
    let start_volume = s
        .volume
        .as_ref()
        .map_or(0.0, |v| enclosed_volume(&x, &v.triangles));
    loop {
        let pairs = candidate_pairs(
            &x,
            &s.piece.material,
            1.5 * prm.contact,
            prm.contact_exclude,
        );
        for _ in 0..prm.substeps {
            t += h;
            let gather = if prm.gather_time > 0.0 {
                smoothstep(t / prm.gather_time)
            } else {
                1.0
            };
            for i in 0..n {
                if w[i] > 0.0 {
                    v[i] = (v[i] + prm.gravity * h) * damp;
                    p[i] = x[i] + v[i] * h;
                }
            }
            if prm.release_pins && t > prm.gather_time {
                if !released {
                    released = true;
                    for pin in &s.pins {
                        w[pin.particle as usize] = 1.0;
                    }
                }
            } else {
                for pin in &s.pins {
                    p[pin.particle as usize] = pin.from.lerp(pin.to, gather);
                }
            }
            for k in 0..prm.iterations {
                if prm.symmetric_stretch && k % 2 == 1 {
                    for e in s.piece.edges.iter().rev() {
                        distance(&mut p, &w, e.a, e.b, e.rest, 0.0);
                    }
                } else {
                    for e in &s.piece.edges {
                        distance(&mut p, &w, e.a, e.b, e.rest, 0.0);
                    }
                }
            }
            for b in &s.piece.bends {
                distance(&mut p, &w, b.a, b.b, b.rest, bend_alpha);
            }
            for th in &s.tethers {
                let (i, a) = (th.particle as usize, th.anchor as usize);
                let d = p[i] - p[a];
                let len = d.length();
                if len > th.max && w[i] > 0.0 {
                    p[i] -= d * ((len - th.max) / len);
                }
            }
            if let Some(vol) = &s.volume {
                let target = start_volume + (vol.target - start_volume) * gather;
                volume(&mut p, &w, &vol.triangles, target);
            }
            contacts(&mut p, &w, &pairs, prm.contact);
            let grown;
            let support = if prm.grow_from < 1.0 && gather < 1.0 {
                grown = s
                    .support
                    .grown(prm.grow_from + (1.0 - prm.grow_from) * gather);
                &grown
            } else {
                &s.support
            };
            collide(&mut p, &x, &w, support, offset, prm.friction);
            for i in 0..n {
                v[i] = (p[i] - x[i]) / h;
                x[i] = p[i];
            }
        }
        let max_speed = x
            .iter()
            .zip(&frame_start)
            .zip(&w)
            .filter(|(_, wi)| **wi > 0.0)
            .map(|((a, b), _)| (*a - *b).length())
            .fold(0.0, f64::max)
            / prm.frame;
        frame_start.clone_from(&x);
        if t >= prm.gather_time && max_speed < prm.settle_speed {
            calm += 1;
            if calm >= prm.settle_frames {
                relax(&mut x, &w, s, &pairs, offset);
                return Ok(Settled {
                    positions: x,
                    time: t,
                    max_speed,
                });
            }
        } else {
            calm = 0;
        }
        if t > prm.max_time {
            return Err(format!(
                "the cloth did not settle in {:.0} s of simulated time (fastest particle {:.4} m/s)",
                prm.max_time, max_speed
            ));
        }
    }
}

/// Rounds of the final relaxation, as a rule.
pub const RELAX_ROUNDS: usize = 200;
/// Stretch sweeps per round of the final relaxation.
const RELAX_STRETCH_SWEEPS: usize = 16;
/// Stretch sweeps closing the final relaxation (the support may be entered by a fraction of
/// a millimetre where the cloth wraps a tight edge).
const FINAL_STRETCH_SWEEPS: usize = 64;

/// The settled state projected onto its constraints without dynamics: `relax_rounds` times a
/// Gauss-Seidel sweep of the cloth-cloth contacts and of the support (no friction: nothing
/// moves along it), then [`RELAX_STRETCH_SWEEPS`] sweeps of the stretch constraints; then
/// [`FINAL_STRETCH_SWEEPS`] sweeps of stretch alone. This removes the strain that a few
/// projections per substep leave under load, as an inextensible fabric would; the support may
/// then be entered by a fraction of a millimetre (the acceptance bounds it by the cloth's
/// thickness).
fn relax(x: &mut [DVec3], w: &[f64], s: &Setup, pairs: &[(u32, u32)], offset: f64) {
    let still = x.to_vec();
    for _ in 0..s.params.relax_rounds {
        contacts(x, w, pairs, s.params.contact);
        collide(x, &still, w, &s.support, offset, 0.0);
        stretch_sweeps(x, w, s, RELAX_STRETCH_SWEEPS);
    }
    if s.params.final_support {
        for _ in 0..FINAL_STRETCH_SWEEPS {
            stretch_sweeps(x, w, s, 1);
            collide(x, &still, w, &s.support, offset, 0.0);
        }
    } else {
        stretch_sweeps(x, w, s, FINAL_STRETCH_SWEEPS);
    }
}

/// `n` Gauss-Seidel sweeps of the stretch constraints alone.
fn stretch_sweeps(x: &mut [DVec3], w: &[f64], s: &Setup, n: usize) {
    for _ in 0..n {
        for e in &s.piece.edges {
            distance(x, w, e.a, e.b, e.rest, 0.0);
        }
    }
}

/// Cloth-cloth contacts: pairs closer than `contact` are pushed apart (pinned particles do
/// not move).
fn contacts(p: &mut [DVec3], w: &[f64], pairs: &[(u32, u32)], contact: f64) {
    for &(i, j) in pairs {
        let (i, j) = (i as usize, j as usize);
        let d = p[j] - p[i];
        let len = d.length();
        let ws = w[i] + w[j];
        if len < contact && len > 1e-12 && ws > 0.0 {
            let c = d * ((contact - len) / (len * ws));
            p[i] -= c * w[i];
            p[j] += c * w[j];
        }
    }
}

/// Particles closer to the support than `offset` are pushed out along its normal; Coulomb
/// friction takes back the tangential motion since `x` (all of it while it is below `friction`
/// times the push).
fn collide(p: &mut [DVec3], x: &[DVec3], w: &[f64], support: &Support, offset: f64, friction: f64) {
    if support.solids.is_empty() {
        return;
    }
    for i in 0..p.len() {
        if w[i] == 0.0 {
            continue;
        }
        let d = support.distance(p[i]);
        if d < offset {
            let nrm = support.normal(p[i]);
            let depth = offset - d;
            p[i] += nrm * depth;
            let moved = p[i] - x[i];
            let tangential = moved - nrm * moved.dot(nrm);
            let tl = tangential.length();
            let stop = friction * depth;
            if tl <= stop {
                p[i] -= tangential;
            } else {
                p[i] -= tangential * (stop / tl);
            }
        }
    }
}

/// XPBD distance constraint, one projection (compliance `alpha` already divided by h²).
fn distance(p: &mut [DVec3], w: &[f64], a: u32, b: u32, rest: f64, alpha: f64) {
    let (a, b) = (a as usize, b as usize);
    let ws = w[a] + w[b];
    if ws == 0.0 {
        return;
    }
    let d = p[b] - p[a];
    let len = d.length();
    if len < 1e-12 {
        return;
    }
    let c = len - rest;
    let lambda = -c / (ws + alpha);
    let g = d / len;
    p[a] -= g * (lambda * w[a]);
    p[b] += g * (lambda * w[b]);
}

/// Signed volume of a closed triangle surface (outward triangles give a positive volume).
pub fn enclosed_volume(p: &[DVec3], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| p[i as usize]);
            a.dot(b.cross(c))
        })
        .sum::<f64>()
        / 6.0
}

/// The volume constraint, one projection (rigid).
fn volume(p: &mut [DVec3], w: &[f64], triangles: &[[u32; 3]], target: f64) {
    let c = enclosed_volume(p, triangles) - target;
    let mut grad = vec![DVec3::ZERO; p.len()];
    for t in triangles {
        let [a, b, cc] = t.map(|i| i as usize);
        grad[a] += p[b].cross(p[cc]) / 6.0;
        grad[b] += p[cc].cross(p[a]) / 6.0;
        grad[cc] += p[a].cross(p[b]) / 6.0;
    }
    let denom: f64 = grad
        .iter()
        .zip(w)
        .map(|(g, wi)| wi * g.length_squared())
        .sum();
    if denom < 1e-30 {
        return;
    }
    let s = -c / denom;
    for (i, g) in grad.iter().enumerate() {
        p[i] += *g * (s * w[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::super::piece::grid;
    use super::*;

    #[test]
    fn a_pinned_strip_hangs_straight_and_settles() {
        // A 5 x 20 strip, pinned along its top row, starting horizontal: it swings down and
        // settles hanging below the pins with its edges at rest length.
        let piece = grid(5, 20, 0.02, 0.02, false);
        let start: Vec<DVec3> = piece
            .uvs
            .iter()
            .map(|uv| DVec3::new(uv.x, uv.y, 0.0))
            .collect();
        let pins = (0..5)
            .map(|i| Pin {
                particle: i,
                from: start[i as usize],
                to: start[i as usize],
            })
            .collect();
        let s = Setup {
            piece: piece.clone(),
            start,
            pins,
            tethers: Vec::new(),
            support: Support::default(),
            volume: None,
            params: Params::default(),
        };
        let out = settle(&s).unwrap();
        assert!(out.max_speed < 2e-3);
        let bottom = out.positions[19 * 5 + 2];
        assert!(bottom.z < -0.36 && bottom.y.abs() < 0.02, "{bottom}");
        for e in &piece.edges {
            let l = (out.positions[e.a as usize] - out.positions[e.b as usize]).length();
            assert!(
                (l / e.rest - 1.0).abs() < 0.03,
                "strain {}",
                l / e.rest - 1.0
            );
        }
    }

    /// A 21 x 21 sheet (3 cm spacing) held along two opposite edges 0.95 of its length apart,
    /// starting flat: a hammock.
    fn hammock(symmetric_stretch: bool) -> Setup {
        let (n, sp) = (21, 0.03);
        let piece = grid(n, n, sp, sp, false);
        let len = (n - 1) as f64 * sp;
        let start: Vec<DVec3> = piece
            .uvs
            .iter()
            .map(|uv| DVec3::new(uv.x, 0.95 * uv.y, 0.0))
            .collect();
        let pins = (0..n)
            .flat_map(|i| [i, (n - 1) * n + i])
            .map(|k| Pin {
                particle: k as u32,
                from: start[k],
                to: start[k],
            })
            .collect();
        assert!((start[n * n - 1].y - 0.95 * len).abs() < 1e-12);
        Setup {
            piece,
            start,
            pins,
            tethers: Vec::new(),
            support: Support::default(),
            volume: None,
            params: Params {
                max_time: 10.0,
                symmetric_stretch,
                ..Params::default()
            },
        }
    }

    #[test]
    fn a_hammock_settles_with_symmetric_sweeps_and_rings_with_forward_ones() {
        // Symmetric sweeps: it sags between the held edges and comes to rest, edges at rest
        // length.
        let s = hammock(true);
        let out = settle(&s).unwrap();
        let middle = out.positions[10 * 21 + 10];
        assert!(middle.z < -0.05, "{middle}");
        for e in &s.piece.edges {
            let l = (out.positions[e.a as usize] - out.positions[e.b as usize]).length();
            assert!(
                (l / e.rest - 1.0).abs() < 0.03,
                "strain {}",
                l / e.rest - 1.0
            );
        }
        // Forward sweeps only: the same sheet is still vibrating after 10 s.
        let err = settle(&hammock(false)).unwrap_err();
        assert!(err.contains("did not settle"), "{err}");
    }

    #[test]
    fn tethers_follow_the_shortest_path_over_the_edges() {
        let piece = grid(5, 4, 0.1, 0.2, false);
        let tethers = tethers_along_edges(&piece, &[0, 4]);
        assert_eq!(tethers.len(), 18);
        let of = |k: u32| tethers.iter().find(|t| t.particle == k).unwrap();
        // Along the first row: the nearer anchor, straight.
        assert_eq!(of(1).anchor, 0);
        assert!((of(1).max - 0.1).abs() < 1e-12);
        assert_eq!(of(3).anchor, 4);
        // Ties go to the lower anchor; never shorter than the straight line across the sheet.
        assert_eq!(of(2).anchor, 0);
        for t in &tethers {
            let a = piece.uvs[t.anchor as usize];
            let p = piece.uvs[t.particle as usize];
            assert!(t.max >= (p - a).length() - 1e-12);
        }
    }

    #[test]
    fn volume_of_a_unit_cube() {
        let p: Vec<DVec3> = (0..8)
            .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64))
            .collect();
        let tris = [
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        assert!((enclosed_volume(&p, &tris) - 1.0).abs() < 1e-12);
    }
}
