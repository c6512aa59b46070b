//! The OBJ text of a cloth: a comment header, then `v`, `vt`, `vn` with fixed decimals (so the
//! bytes depend only on the numbers) and one `f v/vt/vn` per triangle with a single index.

use std::fmt::Write;

use glam::{DVec2, DVec3, Vec3};

/// What goes into the file.
pub struct ObjText<'a> {
    /// Comment lines (without the `# `).
    pub header: &'a [String],
    /// The object name (`o`).
    pub name: &'a str,
    /// Vertex positions (m).
    pub positions: &'a [DVec3],
    /// Vertex UVs (m of rest cloth).
    pub uvs: &'a [DVec2],
    /// Unit vertex normals.
    pub normals: &'a [Vec3],
    /// Triangles.
    pub triangles: &'a [[u32; 3]],
}

/// Decimals of positions and UVs (0.1 mm) and of normals.
const DECIMALS: usize = 4;

/// Format `value` with [`DECIMALS`], without a negative zero.
fn num(out: &mut String, value: f64) {
    let r = (value * 1e4).round() / 1e4;
    let r = if r == 0.0 { 0.0 } else { r };
    let _ = write!(out, " {r:.DECIMALS$}");
}

/// The OBJ file as text.
pub fn obj_text(o: &ObjText<'_>) -> String {
    let mut s = String::with_capacity(o.positions.len() * 80 + o.triangles.len() * 48);
    for line in o.header {
        let _ = writeln!(s, "# {line}");
    }
    let _ = writeln!(s, "o {}", o.name);
    for p in o.positions {
        s.push('v');
        for c in p.to_array() {
            num(&mut s, c);
        }
        s.push('\n');
    }
    for t in o.uvs {
        s.push_str("vt");
        num(&mut s, t.x);
        num(&mut s, t.y);
        s.push('\n');
    }
    for n in o.normals {
        s.push_str("vn");
        for c in n.to_array() {
            num(&mut s, f64::from(c));
        }
        s.push('\n');
    }
    for t in o.triangles {
        let [a, b, c] = t.map(|i| i + 1);
        let _ = writeln!(s, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_decimals_and_no_negative_zero() {
        let text = obj_text(&ObjText {
            header: &["a cloth".into()],
            name: "cloth",
            positions: &[DVec3::new(-0.00001, 1.0, 2.123456)],
            uvs: &[DVec2::new(0.5, 0.25)],
            normals: &[Vec3::Z],
            triangles: &[[0, 0, 0]],
        });
        assert_eq!(
            text,
            "# a cloth\no cloth\nv 0.0000 1.0000 2.1235\nvt 0.5000 0.2500\n\
             vn 0.0000 0.0000 1.0000\nf 1/1/1 1/1/1 1/1/1\n"
        );
    }
}
