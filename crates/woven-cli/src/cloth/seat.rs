//! A sofa-like seat: a throw `size = [w, h]` dropped over a two-seat sofa frame (seat, back
//! and arms, rounded boxes standing on the floor). At the default 1.3 x 1.6 m it lies over the
//! seat and the back between the arms and hangs a little over the seat's front, so that the
//! arms and most of the upholstery show. Its stretch sweeps alternate in direction
//! ([`Params::symmetric_stretch`]): the span from the back's top down to the seat, held at
//! both ends by friction, never comes to rest under forward sweeps alone.
//!
//! Layout: z up, the sofa faces -y, centred on the z axis, on the floor z = 0; the throw starts
//! horizontal above it, u along x, v along y; faces up (out of the sofa).

use glam::DVec3;

use super::piece::{grid, sheet_dims};
use super::solver::{Params, Setup};
use super::support::{Solid, Support};

/// The frame: seat block, back, two arms (edge radius 6 cm), and the floor.
pub(super) fn frame() -> Support {
    let boxed = |c: [f64; 3], s: [f64; 3]| Solid::RoundedBox {
        centre: DVec3::from_array(c),
        half: DVec3::from_array(s) * 0.5,
        round: 0.06,
    };
    Support {
        solids: vec![
            boxed([0.0, 0.0, 0.22], [1.6, 0.85, 0.44]),
            boxed([0.0, 0.33, 0.45], [1.6, 0.2, 0.9]),
            boxed([-0.8, 0.0, 0.31], [0.2, 0.85, 0.62]),
            boxed([0.8, 0.0, 0.31], [0.2, 0.85, 0.62]),
            Solid::Floor { height: 0.0 },
        ],
    }
}

pub(super) fn setup(size: [f64; 2], spacing: f64) -> Setup {
    let (cols, rows, du, dv) = sheet_dims(size, spacing);
    let piece = grid(cols, rows, du, dv, false);
    let start = piece
        .uvs
        .iter()
        .map(|uv| DVec3::new(uv.x - 0.5 * size[0], uv.y - 0.5 * size[1] + 0.05, 0.95))
        .collect();
    Setup {
        piece,
        start,
        pins: Vec::new(),
        tethers: Vec::new(),
        support: frame(),
        volume: None,
        params: Params {
            thickness: 0.006,
            contact: 0.4 * spacing,
            contact_exclude: 3.0 * spacing,
            friction: 0.7,
            symmetric_stretch: true,
            ..Params::default()
        },
    }
}
