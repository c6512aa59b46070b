//! `woven cloth`: cloth meshes made by simulation — a curtain on a rod, a cushion, a cloth
//! draped over a table, a throw over a sofa, and garments: a skirt on a waistband, trousers,
//! a sweater.
//!
//! Each shape is a rest sheet of fabric (a particle grid, [`piece`]) with pins, tethers or an
//! enclosed volume, dropped or hung against its collision support ([`support`]) and simulated
//! with small-step XPBD ([`solver`]) until it settles; the settled particles become the mesh,
//! with smooth normals ([`crate::smooth_normals`]), written as OBJ ([`obj_writer`]). The
//! measures it is accepted by are in [`acceptance`]. Garments are sewn from several panels
//! ([`piece::assemble`]). A support can be written as a mesh too ([`support_mesh`]), to render
//! the body the cloth rests on.
//!
//! Units: metres, z up. UVs are the rest material coordinates in metres: one UV unit is one
//! metre of fabric along each yarn direction, so `|dP/du| = |dP/dv| = 1` up to the strain, and
//! a woven material's `repeat` is its pattern repeats per metre.

pub mod acceptance;
mod curtain;
mod cushion;
pub mod obj_writer;
pub mod piece;
mod seat;
pub mod self_contact;
mod skirt;
pub mod solver;
pub mod support;
pub mod support_mesh;
mod sweater;
mod tablecloth;
mod trousers;

use glam::{DVec3, Vec2, Vec3};

use crate::smooth_normals::smooth_normals;
use obj_writer::{ObjText, obj_text};
use solver::Setup;
use support::Support;

/// The shapes `woven cloth` makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Shape {
    /// A curtain hanging in folds from hooks on a rod.
    Curtain,
    /// A filled cushion: two panels sewn at their edges.
    Cushion,
    /// A square cloth draped over a round table.
    Tablecloth,
    /// A throw covering a sofa frame.
    Seat,
    /// A gathered skirt hanging from a waistband over the hips.
    Skirt,
    /// Trousers: hips and two legs sewn at the crotch, hanging from a waistband over the legs.
    Trousers,
    /// A sweater cut as a T (body and sleeves in one), front and back sewn round it, hanging
    /// over the shoulders and the arms held out.
    Sweater,
}

impl Shape {
    /// Every shape.
    pub const ALL: [Shape; 7] = [
        Shape::Curtain,
        Shape::Cushion,
        Shape::Tablecloth,
        Shape::Seat,
        Shape::Skirt,
        Shape::Trousers,
        Shape::Sweater,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Curtain => "curtain",
            Shape::Cushion => "cushion",
            Shape::Tablecloth => "tablecloth",
            Shape::Seat => "seat",
            Shape::Skirt => "skirt",
            Shape::Trousers => "trousers",
            Shape::Sweater => "sweater",
        }
    }

    /// Default rest size of the fabric (m) and particle spacing (m).
    pub fn defaults(self) -> ([f64; 2], f64) {
        match self {
            Shape::Curtain => ([2.0, 2.0], 0.025),
            Shape::Cushion => ([0.45, 0.45], 0.015),
            Shape::Tablecloth => ([1.5, 1.5], 0.02),
            Shape::Seat => ([1.3, 1.6], 0.03),
            Shape::Skirt => ([1.2, 0.6], 0.02),
            Shape::Trousers => ([1.0, 0.95], 0.02),
            Shape::Sweater => ([1.05, 0.62], 0.02),
        }
    }

    /// What the size means and where u, v run.
    pub fn layout(self) -> &'static str {
        match self {
            Shape::Curtain => {
                "size = fabric width x drop; gathered 1.7:1 on a rod along x at height drop + 0.1, \
                 facing -y; u along x, v up the drop (v = 0 at the hem)"
            }
            Shape::Cushion => {
                "size = panel width x height; centred at the origin, front facing +z; u along x, \
                 v along y, the back panel mirrors the front's UVs"
            }
            Shape::Tablecloth => {
                "size = cloth width x height; over a round table (top at z = 0.75, radius 0.45) \
                 on the z axis; u, v along the cloth's sides, faces up"
            }
            Shape::Seat => {
                "size = throw width x height; over a sofa frame facing -y on the floor z = 0; u \
                 along x, v along y, faces out"
            }
            Shape::Skirt => {
                "size = circumference x length; waist (radius 0.13) at z = 1 on the z axis; u \
                 around (the seam at +x), v up (v = 0 at the hem), faces out"
            }
            Shape::Trousers => {
                "size = hip circumference x outseam length; waist (radius 0.13) at z = 1 on the z \
                 axis, front -y; panels hips, left leg, right leg: u around, v up (v = 0 at the \
                 hems, continuing over the hips), faces out"
            }
            Shape::Sweater => {
                "size = chest circumference x length; top seams at z = 1.47 before settling, on \
                 the z axis, front -y; panels front, back (T-shaped: body and 0.44 m sleeves \
                 0.36 round): u along +x on the front, -x on the back, v up (v = 0 at the \
                 hem), faces out"
            }
        }
    }
}

/// Largest particle count `woven cloth` simulates.
pub const MAX_PARTICLES: usize = 100_000;

/// The simulation setup of `shape` at rest size `size` and spacing `spacing` (metres).
pub fn setup(shape: Shape, size: [f64; 2], spacing: f64) -> Result<Setup, String> {
    if !(spacing.is_finite() && (0.002..=0.2).contains(&spacing)) {
        return Err(format!("spacing {spacing} m: must be in [0.002, 0.2]"));
    }
    if !size
        .iter()
        .all(|s| s.is_finite() && *s >= 6.0 * spacing && *s <= 20.0)
    {
        return Err(format!(
            "size {} x {} m: each side must be in [6 x spacing, 20]",
            size[0], size[1]
        ));
    }
    let n = ((size[0] / spacing).round() + 1.0) * ((size[1] / spacing).round() + 1.0);
    if n > MAX_PARTICLES as f64 {
        return Err(format!(
            "{n:.0} particles at this size and spacing: at most {MAX_PARTICLES} (a larger spacing)"
        ));
    }
    Ok(match shape {
        Shape::Curtain => curtain::setup(size, spacing),
        Shape::Cushion => cushion::setup(size, spacing),
        Shape::Tablecloth => tablecloth::setup(size, spacing),
        Shape::Seat => seat::setup(size, spacing),
        Shape::Skirt => skirt::setup(size, spacing),
        Shape::Trousers => trousers::setup(size, spacing),
        Shape::Sweater => sweater::setup(size, spacing),
    })
}

/// The collision support of `shape` (the same at every size).
pub fn support(shape: Shape) -> Support {
    match shape {
        Shape::Curtain | Shape::Cushion => Support::default(),
        Shape::Tablecloth => tablecloth::table(),
        Shape::Seat => seat::frame(),
        Shape::Skirt => skirt::body(),
        Shape::Trousers => trousers::body(),
        Shape::Sweater => sweater::body(),
    }
}

/// A generated cloth.
pub struct Generated {
    /// The OBJ text.
    pub obj: String,
    /// Output vertices.
    pub vertices: usize,
    /// Triangles.
    pub triangles: usize,
    /// Simulated time to settle (s).
    pub time: f64,
    /// Acceptance measures of the mesh as written.
    pub max_strain: f64,
    /// Intersecting pairs of non-adjacent triangles.
    pub self_intersections: usize,
    /// Deepest point inside the support (m).
    pub penetration: f64,
    /// Cloth thickness (m).
    pub thickness: f64,
}

/// Simulate `shape` until it settles and write its OBJ.
pub fn generate(shape: Shape, size: [f64; 2], spacing: f64) -> Result<Generated, String> {
    let s = setup(shape, size, spacing)?;
    let settled = solver::settle(&s)?;
    let piece = &s.piece;
    let particle_tris: Vec<[u32; 3]> = piece
        .triangles
        .iter()
        .map(|t| t.map(|v| piece.vertex_particle[v as usize]))
        .collect();
    let pf: Vec<Vec3> = settled.positions.iter().map(|p| p.as_vec3()).collect();
    let pn = smooth_normals(&pf, &particle_tris);
    let positions: Vec<DVec3> = piece
        .vertex_particle
        .iter()
        .map(|&k| settled.positions[k as usize])
        .collect();
    let normals: Vec<Vec3> = piece
        .vertex_particle
        .iter()
        .map(|&k| pn[k as usize])
        .collect();
    // Measure what is written: positions and UVs rounded as in the file.
    let round = |x: f64| ((x * 1e4).round() / 1e4) as f32;
    let written: Vec<Vec3> = positions
        .iter()
        .map(|p| Vec3::new(round(p.x), round(p.y), round(p.z)))
        .collect();
    let written_uv: Vec<Vec2> = piece
        .uvs
        .iter()
        .map(|t| Vec2::new(round(t.x), round(t.y)))
        .collect();
    let max_strain = acceptance::max_strain(&written, &written_uv, &piece.triangles);
    let self_intersections = acceptance::self_intersections(&written, &piece.triangles).len();
    let penetration = acceptance::max_penetration(&written, &piece.triangles, &s.support);
    let (w, h) = (size[0], size[1]);
    let p = &s.params;
    let header = vec![
        format!("woven cloth {}: simulated (XPBD), settled", shape.name()),
        format!(
            "regenerate: woven cloth {} -o {}.obj --size {w}x{h} --spacing {spacing}",
            shape.name(),
            shape.name()
        ),
        format!("layout: {}", shape.layout()),
        "units: metres, z up; UV = rest material coordinates in metres (1 UV unit = 1 m of fabric)"
            .into(),
        format!("support: {}", s.support.describe()),
        format!(
            "settled after {:.2} s simulated: fastest particle below {} m/s over {} frames of {:.4} s",
            settled.time, p.settle_speed, p.settle_frames, p.frame
        ),
        format!(
            "cloth thickness {} m; max edge strain {:.4}; {} self-intersections; penetration {:.5} m",
            p.thickness, max_strain, self_intersections, penetration
        ),
        format!(
            "{} vertices, {} triangles",
            positions.len(),
            piece.triangles.len()
        ),
    ];
    let obj = obj_text(&ObjText {
        header: &header,
        name: shape.name(),
        positions: &positions,
        uvs: &piece.uvs,
        normals: &normals,
        triangles: &piece.triangles,
    });
    Ok(Generated {
        obj,
        vertices: positions.len(),
        triangles: piece.triangles.len(),
        time: settled.time,
        max_strain,
        self_intersections,
        penetration,
        thickness: p.thickness,
    })
}

/// The OBJ of `shape`'s support (its rounded boxes, capsules and balls; see [`support_mesh`]):
/// the rigid body the cloth settles on, to render under it.
pub fn support_obj(shape: Shape) -> (String, usize) {
    let support = support(shape);
    let m = support_mesh::support_mesh(&support);
    let header = vec![
        format!(
            "woven cloth {} --support: the support the cloth settles on",
            shape.name()
        ),
        format!("support: {}", support.describe()),
        "units: metres, z up; UV = metres along the surface, one panel per box face (seams \
         halfway round the rounded edges), capsules u around, v along"
            .into(),
        format!(
            "{} vertices, {} triangles",
            m.positions.len(),
            m.triangles.len()
        ),
    ];
    let name = format!("{}-support", shape.name());
    let obj = obj_text(&ObjText {
        header: &header,
        name: &name,
        positions: &m.positions,
        uvs: &m.uvs,
        normals: &m.normals,
        triangles: &m.triangles,
    });
    (obj, m.triangles.len())
}
