//! Named metals and their optical constants.

use glam::Vec3;

/// Named metals with RGB complex indices of refraction (approximate optical constants of the
/// pure metals sampled near 650, 550 and 450 nm).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metal {
    /// Au.
    Gold,
    /// Ag.
    Silver,
    /// Cu.
    Copper,
    /// Al.
    Aluminium,
}

impl Metal {
    /// `(eta, k)` per RGB channel.
    pub fn eta_k(self) -> (Vec3, Vec3) {
        match self {
            Metal::Gold => (
                Vec3::new(0.143, 0.374, 1.442),
                Vec3::new(3.983, 2.385, 1.603),
            ),
            Metal::Silver => (
                Vec3::new(0.155, 0.117, 0.138),
                Vec3::new(4.828, 3.122, 2.147),
            ),
            Metal::Copper => (
                Vec3::new(0.200, 0.924, 1.102),
                Vec3::new(3.912, 2.452, 2.142),
            ),
            Metal::Aluminium => (
                Vec3::new(1.657, 0.880, 0.521),
                Vec3::new(9.224, 6.270, 4.837),
            ),
        }
    }
}
