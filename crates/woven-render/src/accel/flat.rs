//! The flat list of tiny scenes: every ray tests every triangle, in slot order.

use glam::Vec3A;

use super::triangle::{SoaTri, WoopRay};

/// The flat list's closest hit (every triangle tested, in slot order) compiled for AVX2: the
/// same operations as the baseline code (so the same bits), with VEX encoding (no register
/// copies) and the ray set-up inside.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn flat_closest_avx2(
    tris: &[SoaTri],
    org: Vec3A,
    dir: Vec3A,
    tmin: f32,
    best: &mut (f32, f32, f32, u32),
    skip: u32,
) {
    let woop = WoopRay::new(org, dir);
    for (slot, tri) in tris.iter().enumerate() {
        if slot as u32 == skip {
            continue;
        }
        if let Some((t, b1, b2)) = woop.intersect_soa(tri, tmin, best.0) {
            *best = (t, b1, b2, slot as u32);
        }
    }
}

/// The flat list's any-hit query compiled for AVX2 (as [`flat_closest_avx2`]).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn flat_occluded_avx2(
    tris: &[SoaTri],
    org: Vec3A,
    dir: Vec3A,
    tmin: f32,
    tmax: f32,
    skip: u32,
) -> bool {
    let woop = WoopRay::new(org, dir);
    tris.iter()
        .enumerate()
        .any(|(slot, tri)| slot as u32 != skip && woop.intersect_soa(tri, tmin, tmax).is_some())
}
