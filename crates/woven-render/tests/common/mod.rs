//! Helpers shared by woven-render's test files (each test file is its own crate, so a helper
//! one file does not use is not an error here).
#![allow(dead_code)]

use glam::Vec3;
use woven_render::{Camera, LookAt, RenderSettings};

/// An orthographic camera 3 units above the origin looking down `−z` (`+y` up in the image),
/// `height` world units tall.
pub fn ortho_down(height: f32) -> Camera {
    Camera::Orthographic {
        look_at: LookAt {
            eye: Vec3::new(0.0, 0.0, 3.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
        },
        height,
    }
}

/// `w × h` pixels, `spp` samples per pixel, 2 threads, everything else default.
pub fn settings(w: u32, h: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        width: w,
        height: h,
        spp,
        threads: Some(2),
        ..RenderSettings::default()
    }
}

/// Mean and standard error of the mean of `v`.
pub fn mean_and_se(v: &[f32]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().map(|&x| x as f64).sum::<f64>() / n;
    let var = v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}
