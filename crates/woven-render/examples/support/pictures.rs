//! Small pictures for the measurement examples (`surface_vs_explicit`, `far_view`): linear RGB
//! to 8-bit sRGB, error maps, side-by-side panels, and a dependency-free PNG writer (zlib
//! *stored* blocks: no compression, so keep the pictures small; woven-render has no image
//! crate and the examples must not pull one in).
//!
//! Included with `#[path = "support/pictures.rs"] mod pictures;` (a sub-folder without a
//! `main.rs` is not an example target of its own).

use std::io::Write;
use std::path::Path;

/// An 8-bit RGB picture, rows top to bottom.
pub struct Picture {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `3 · width · height` bytes.
    pub rgb: Vec<u8>,
}

fn srgb(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

impl Picture {
    /// Linear RGB `img` (`width × height`, rows top to bottom) times `scale`, sRGB encoded.
    pub fn from_linear(img: &[[f32; 3]], width: usize, height: usize, scale: f32) -> Self {
        let rgb = img.iter().flatten().map(|&c| srgb(c * scale)).collect();
        Self { width, height, rgb }
    }

    /// Error map of `a` against `b`: per pixel `|a − b|` averaged over RGB, divided by
    /// `full_scale` (so `full_scale` maps to the top of the ramp), on a black → red → yellow →
    /// white ramp (linear in the error, not gamma encoded).
    pub fn error_map(
        a: &[[f32; 3]],
        b: &[[f32; 3]],
        width: usize,
        height: usize,
        full_scale: f32,
    ) -> Self {
        let mut rgb = Vec::with_capacity(3 * a.len());
        for (x, y) in a.iter().zip(b) {
            let e = ((x[0] - y[0]).abs() + (x[1] - y[1]).abs() + (x[2] - y[2]).abs()) / 3.0;
            let t = (e / full_scale).clamp(0.0, 1.0) * 3.0;
            let r = t.min(1.0);
            let g = (t - 1.0).clamp(0.0, 1.0);
            let bl = (t - 2.0).clamp(0.0, 1.0);
            rgb.extend([r, g, bl].map(|c| (c * 255.0 + 0.5) as u8));
        }
        Self { width, height, rgb }
    }

    /// The `w × h` window with top-left corner `(x0, y0)` (clipped to the picture).
    pub fn crop(&self, x0: usize, y0: usize, w: usize, h: usize) -> Self {
        let (x0, y0) = (x0.min(self.width), y0.min(self.height));
        let (w, h) = (w.min(self.width - x0), h.min(self.height - y0));
        let mut rgb = Vec::with_capacity(3 * w * h);
        for y in y0..y0 + h {
            let row = 3 * (y * self.width + x0);
            rgb.extend_from_slice(&self.rgb[row..row + 3 * w]);
        }
        Self {
            width: w,
            height: h,
            rgb,
        }
    }

    /// Nearest-neighbour enlargement by an integer factor.
    pub fn enlarge(&self, k: usize) -> Self {
        let (w, h) = (self.width * k, self.height * k);
        let mut rgb = Vec::with_capacity(3 * w * h);
        for y in 0..h {
            for x in 0..w {
                let i = 3 * ((y / k) * self.width + x / k);
                rgb.extend_from_slice(&self.rgb[i..i + 3]);
            }
        }
        Self {
            width: w,
            height: h,
            rgb,
        }
    }

    /// The panels side by side (top aligned), `gap` white pixels between them.
    pub fn hstack(panels: &[Picture], gap: usize) -> Self {
        let height = panels.iter().map(|p| p.height).max().unwrap_or(0);
        let width =
            panels.iter().map(|p| p.width).sum::<usize>() + gap * panels.len().saturating_sub(1);
        let mut rgb = vec![255u8; 3 * width * height];
        let mut x0 = 0;
        for p in panels {
            for y in 0..p.height {
                let dst = 3 * (y * width + x0);
                rgb[dst..dst + 3 * p.width]
                    .copy_from_slice(&p.rgb[3 * y * p.width..3 * (y + 1) * p.width]);
            }
            x0 += p.width + gap;
        }
        Self { width, height, rgb }
    }

    /// Writes an 8-bit RGB PNG (filter 0, zlib stored blocks); returns the file size.
    pub fn write_png(&self, path: &Path) -> std::io::Result<usize> {
        let mut raw = Vec::with_capacity((3 * self.width + 1) * self.height);
        for row in self.rgb.chunks(3 * self.width.max(1)) {
            raw.push(0);
            raw.extend_from_slice(row);
        }
        let mut z = vec![0x78, 0x01];
        let blocks: Vec<&[u8]> = raw.chunks(65_535).collect();
        for (i, b) in blocks.iter().enumerate() {
            z.push(u8::from(i + 1 == blocks.len()));
            let n = b.len() as u16;
            z.extend(n.to_le_bytes());
            z.extend((!n).to_le_bytes());
            z.extend_from_slice(b);
        }
        z.extend(adler32(&raw).to_be_bytes());
        let mut ihdr = Vec::with_capacity(13);
        ihdr.extend((self.width as u32).to_be_bytes());
        ihdr.extend((self.height as u32).to_be_bytes());
        ihdr.extend([8, 2, 0, 0, 0]);
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        chunk(&mut out, b"IHDR", &ihdr);
        chunk(&mut out, b"IDAT", &z);
        chunk(&mut out, b"IEND", &[]);
        std::fs::File::create(path)?.write_all(&out)?;
        Ok(out.len())
    }
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend((data.len() as u32).to_be_bytes());
    let start = out.len();
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    let crc = crc32(&out[start..]);
    out.extend(crc.to_be_bytes());
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 == 1 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn adler32(bytes: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for &x in bytes {
        a = (a + x as u32) % 65_521;
        b = (b + a) % 65_521;
    }
    (b << 16) | a
}
