//! Helpers shared by woven-core's geometry test files (each test file is its own crate, so an
//! unused helper is not an error here).
#![allow(dead_code)]

use glam::Vec3;
use woven_core::YarnFamily;
use woven_core::weave::mapping::{MeshPoint, WeaveGeometry};

/// SplitMix64: a small deterministic generator for test inputs.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)` with 24 bits.
    pub fn f(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
    /// Uniform in `[0, 1)` with 53 bits.
    pub fn f64(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `0..n` (modulo bias is irrelevant for test inputs).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// The unit direction at elevation `elev_deg` above the mesh plane and azimuth `az_deg`.
pub fn dir(elev_deg: f32, az_deg: f32) -> Vec3 {
    let (e, a) = (elev_deg.to_radians(), az_deg.to_radians());
    Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin())
}

/// First downward crossing of the same yarn-top model by dense marching (model.md A.3.5).
pub fn dense_root(g: &WeaveGeometry, p: &MeshPoint, w: Vec3, fam: YarnFamily) -> Option<f64> {
    let (d0, d1) = g.layer_range(p, w, fam).unwrap();
    let steps = 4000;
    let h = (d1 - d0) / steps as f64;
    let mut prev = g.ray_gap(p, w, fam, d0);
    for k in 1..=steps {
        let d = d0 + k as f64 * h;
        let cur = g.ray_gap(p, w, fam, d);
        if let (Some((ga, ba)), Some((gb, bb))) = (prev, cur)
            && ba == bb
            && ga > 0.0
            && gb <= 0.0
        {
            let (mut lo, mut hi) = (d - h, d);
            for _ in 0..50 {
                let m = 0.5 * (lo + hi);
                match g.ray_gap(p, w, fam, m) {
                    Some((gm, bm)) if bm == ba && gm > 0.0 => lo = m,
                    _ => hi = m,
                }
            }
            return Some(0.5 * (lo + hi));
        }
        prev = cur;
    }
    None
}
