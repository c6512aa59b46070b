//! A square cloth `size = [w, h]` dropped on a round table: it falls from just above the top,
//! lands, and its sides fall over the rim into folds.
//!
//! Layout: z up, the table top centred on the z axis at [`TABLE_TOP`]; the cloth starts
//! horizontal, turned by [`TURN`] degrees about z and a little off centre (so the folds are
//! not perfectly symmetric); u and v run along its sides, faces up.

use glam::{DVec2, DVec3};

use super::piece::{grid, sheet_dims};
use super::solver::{Params, Setup};
use super::support::{Solid, Support};

/// Height of the table top (m).
pub const TABLE_TOP: f64 = 0.75;
/// Table radius (m).
pub const TABLE_RADIUS: f64 = 0.45;
/// Turn of the cloth about z (degrees).
const TURN: f64 = 12.0;
/// Offset of the cloth's centre from the table's axis (m).
const OFFSET: DVec2 = DVec2::new(0.03, -0.02);

/// The table: a round top 6 cm thick with a rim rounded to 3 cm, on a central column (its rounded top
/// below the top's underside), on the floor.
pub(super) fn table() -> Support {
    Support {
        solids: vec![
            Solid::RoundedCylinder {
                centre: DVec3::new(0.0, 0.0, TABLE_TOP - 0.03),
                radius: TABLE_RADIUS,
                half_height: 0.03,
                round: 0.03,
            },
            Solid::Capsule {
                a: DVec3::ZERO,
                b: DVec3::new(0.0, 0.0, TABLE_TOP - 0.12),
                radius: 0.05,
            },
            Solid::Floor { height: 0.0 },
        ],
    }
}

pub(super) fn setup(size: [f64; 2], spacing: f64) -> Setup {
    let (cols, rows, du, dv) = sheet_dims(size, spacing);
    let piece = grid(cols, rows, du, dv, false);
    let rot = DVec2::from_angle(TURN.to_radians());
    let start = piece
        .uvs
        .iter()
        .map(|uv| {
            let p = rot.rotate(*uv - DVec2::new(size[0], size[1]) * 0.5) + OFFSET;
            DVec3::new(p.x, p.y, TABLE_TOP + 0.01)
        })
        .collect();
    Setup {
        piece,
        start,
        pins: Vec::new(),
        tethers: Vec::new(),
        support: table(),
        volume: None,
        params: Params {
            thickness: 0.004,
            contact: 0.3 * spacing,
            contact_exclude: 3.0 * spacing,
            friction: 0.6,
            ..Params::default()
        },
    }
}
