//! RGB image textures looked up by UV, and lat-long environment maps.

use glam::{Vec2, Vec3};

/// What happens outside `[0, 1]²`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    /// Tile the image.
    #[default]
    Repeat,
    /// Clamp to the border texel.
    Clamp,
}

/// A linear-RGB image addressed by UV: `uv = (0, 0)` is the bottom-left corner of the image,
/// texel rows are stored top row first (as image files are); bilinear filtering.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Width in texels (≥ 1).
    pub width: u32,
    /// Height in texels (≥ 1).
    pub height: u32,
    /// `width × height` linear RGB texels, row-major, top row first.
    pub texels: Vec<Vec3>,
    /// Addressing outside `[0, 1]²`.
    pub wrap: Wrap,
}

impl Texture {
    /// True when the texel array matches `width × height` and both are ≥ 1.
    pub fn is_valid(&self) -> bool {
        self.width >= 1
            && self.height >= 1
            && (self.width as usize).checked_mul(self.height as usize) == Some(self.texels.len())
    }

    #[inline]
    fn texel(&self, x: i64, y: i64) -> Vec3 {
        let (w, h) = (self.width as i64, self.height as i64);
        let (x, y) = match self.wrap {
            Wrap::Repeat => (x.rem_euclid(w), y.rem_euclid(h)),
            Wrap::Clamp => (x.clamp(0, w - 1), y.clamp(0, h - 1)),
        };
        self.texels[(y * w + x) as usize]
    }

    /// Bilinear lookup at `uv` (non-finite UVs return black).
    #[inline]
    pub fn lookup(&self, uv: Vec2) -> Vec3 {
        if !uv.is_finite() {
            return Vec3::ZERO;
        }
        let x = uv.x as f64 * self.width as f64 - 0.5;
        let y = (1.0 - uv.y as f64) * self.height as f64 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let a = self.texel(x0, y0).lerp(self.texel(x0 + 1, y0), fx);
        let b = self.texel(x0, y0 + 1).lerp(self.texel(x0 + 1, y0 + 1), fx);
        a.lerp(b, fy)
    }
}

/// A lat-long (equirectangular) environment image of linear RGB radiance.
///
/// Direction convention (map space, `+y` up): texel column `x ↔ φ = 2π (x + ½) / width` with
/// `φ = atan2(d.z, d.x)` in `[0, 2π)`, row `y ↔ θ = π (y + ½) / height` with `θ = acos(d.y)`;
/// row 0 is the zenith (`+y`).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMap {
    /// Width in texels (≥ 1).
    pub width: u32,
    /// Height in texels (≥ 1).
    pub height: u32,
    /// `width × height` linear RGB radiance texels, row-major, zenith row first.
    pub texels: Vec<Vec3>,
}

impl EnvMap {
    /// True when the texel array matches `width × height` and both are ≥ 1.
    pub fn is_valid(&self) -> bool {
        self.width >= 1
            && self.height >= 1
            && (self.width as usize).checked_mul(self.height as usize) == Some(self.texels.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_reproduces_texels_and_wraps() {
        let t = Texture {
            width: 2,
            height: 2,
            texels: vec![Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE],
            wrap: Wrap::Repeat,
        };
        // Texel centres: top-left (0.25, 0.75) is texel 0.
        assert!((t.lookup(Vec2::new(0.25, 0.75)) - Vec3::X).length() < 1e-6);
        assert!((t.lookup(Vec2::new(0.75, 0.25)) - Vec3::ONE).length() < 1e-6);
        assert!((t.lookup(Vec2::new(1.25, 1.75)) - Vec3::X).length() < 1e-5);
        // Halfway between the top two texels.
        assert!((t.lookup(Vec2::new(0.5, 0.75)) - (Vec3::X + Vec3::Y) * 0.5).length() < 1e-6);
        let c = Texture {
            wrap: Wrap::Clamp,
            ..t.clone()
        };
        assert!((c.lookup(Vec2::new(-3.0, 0.75)) - Vec3::X).length() < 1e-6);
        assert_eq!(t.lookup(Vec2::new(f32::NAN, 0.0)), Vec3::ZERO);
    }
}
