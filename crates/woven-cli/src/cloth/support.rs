//! Collision supports: solid bodies the cloth rests on, as signed distance functions (metres,
//! negative inside). A support is a union of a few primitives.

use glam::DVec3;

/// One solid primitive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Solid {
    /// A ball.
    Sphere {
        /// Centre.
        centre: DVec3,
        /// Radius.
        radius: f64,
    },
    /// An axis-aligned box with edges rounded to `round`.
    RoundedBox {
        /// Centre.
        centre: DVec3,
        /// Half extents (including the rounding).
        half: DVec3,
        /// Edge radius.
        round: f64,
    },
    /// A vertical cylinder (axis along z) with its rims rounded to `round`.
    RoundedCylinder {
        /// Centre (mid-height on the axis).
        centre: DVec3,
        /// Radius.
        radius: f64,
        /// Half height.
        half_height: f64,
        /// Rim radius.
        round: f64,
    },
    /// A segment swept by a ball.
    Capsule {
        /// One end of the axis.
        a: DVec3,
        /// The other end.
        b: DVec3,
        /// Radius.
        radius: f64,
    },
    /// The half-space `z < height`.
    Floor {
        /// Height of the floor.
        height: f64,
    },
}

impl Solid {
    /// Signed distance from `p` (negative inside).
    pub fn distance(&self, p: DVec3) -> f64 {
        match *self {
            Solid::Sphere { centre, radius } => (p - centre).length() - radius,
            Solid::RoundedBox {
                centre,
                half,
                round,
            } => {
                let q = (p - centre).abs() - (half - DVec3::splat(round));
                q.max(DVec3::ZERO).length() + q.max_element().min(0.0) - round
            }
            Solid::RoundedCylinder {
                centre,
                radius,
                half_height,
                round,
            } => {
                let d = p - centre;
                let qx = d.truncate().length() - (radius - round);
                let qz = d.z.abs() - (half_height - round);
                let outside = (qx.max(0.0).powi(2) + qz.max(0.0).powi(2)).sqrt();
                outside + qx.max(qz).min(0.0) - round
            }
            Solid::Capsule { a, b, radius } => {
                let ab = b - a;
                let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                (p - (a + ab * t)).length() - radius
            }
            Solid::Floor { height } => p.z - height,
        }
    }
}

/// A union of solids (empty: nothing to collide with).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Support {
    /// The solids.
    pub solids: Vec<Solid>,
}

impl Support {
    /// Signed distance to the union (`+inf` when empty).
    pub fn distance(&self, p: DVec3) -> f64 {
        self.solids
            .iter()
            .map(|s| s.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// Outward unit normal at `p` (central differences of the distance).
    pub fn normal(&self, p: DVec3) -> DVec3 {
        let h = 1e-5;
        let g = DVec3::new(
            self.distance(p + DVec3::X * h) - self.distance(p - DVec3::X * h),
            self.distance(p + DVec3::Y * h) - self.distance(p - DVec3::Y * h),
            self.distance(p + DVec3::Z * h) - self.distance(p - DVec3::Z * h),
        );
        g.normalize_or(DVec3::Z)
    }

    /// The support with every part scaled by `scale` about its own centre (a ball, a box)
    /// or axis (a capsule, a cylinder); the floor stays. At 1 it is the support itself.
    pub fn grown(&self, scale: f64) -> Support {
        let solids = self
            .solids
            .iter()
            .map(|s| match *s {
                Solid::Sphere { centre, radius } => Solid::Sphere {
                    centre,
                    radius: radius * scale,
                },
                Solid::RoundedBox {
                    centre,
                    half,
                    round,
                } => Solid::RoundedBox {
                    centre,
                    half: half * scale,
                    round: round * scale,
                },
                Solid::RoundedCylinder {
                    centre,
                    radius,
                    half_height,
                    round,
                } => Solid::RoundedCylinder {
                    centre,
                    radius: radius * scale,
                    half_height: half_height * scale,
                    round: round * scale,
                },
                Solid::Capsule { a, b, radius } => Solid::Capsule {
                    a,
                    b,
                    radius: radius * scale,
                },
                Solid::Floor { height } => Solid::Floor { height },
            })
            .collect();
        Support { solids }
    }

    /// A one-line description (for the OBJ header, so a scene can place matching primitives).
    pub fn describe(&self) -> String {
        let v = |p: DVec3| format!("[{:.3}, {:.3}, {:.3}]", p.x, p.y, p.z);
        let parts: Vec<String> = self
            .solids
            .iter()
            .map(|s| match *s {
                Solid::Sphere { centre, radius } => {
                    format!("sphere centre {} radius {radius:.3}", v(centre))
                }
                Solid::RoundedBox {
                    centre,
                    half,
                    round,
                } => format!(
                    "box centre {} size {} edge radius {round:.3}",
                    v(centre),
                    v(half * 2.0)
                ),
                Solid::RoundedCylinder {
                    centre,
                    radius,
                    half_height,
                    round,
                } => format!(
                    "cylinder centre {} radius {radius:.3} height {:.3} rim radius {round:.3}",
                    v(centre),
                    half_height * 2.0
                ),
                Solid::Capsule { a, b, radius } => {
                    format!("capsule {} to {} radius {radius:.3}", v(a), v(b))
                }
                Solid::Floor { height } => format!("floor z = {height:.3}"),
            })
            .collect();
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join("; ")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_are_signed_and_normals_point_out() {
        let b = Support {
            solids: vec![
                Solid::RoundedBox {
                    centre: DVec3::ZERO,
                    half: DVec3::new(1.0, 1.0, 0.5),
                    round: 0.1,
                },
                Solid::Sphere {
                    centre: DVec3::new(0.0, 0.0, 2.0),
                    radius: 0.5,
                },
            ],
        };
        assert!((b.distance(DVec3::new(0.0, 0.0, 0.7)) - 0.2).abs() < 1e-12);
        assert!((b.distance(DVec3::new(0.0, 0.0, 2.0)) + 0.5).abs() < 1e-12);
        // Past a rounded edge: distance to the rounding circle.
        let corner = DVec3::new(1.0, 0.0, 0.5) + DVec3::new(1.0, 0.0, 1.0) * 0.1;
        let want = (DVec3::new(0.1, 0.0, 0.1) + DVec3::new(0.1, 0.0, 0.1)).length() - 0.1;
        assert!((b.distance(corner) - want).abs() < 1e-9);
        assert!((b.normal(DVec3::new(0.0, 0.0, 0.7)) - DVec3::Z).length() < 1e-6);
        let c = Solid::RoundedCylinder {
            centre: DVec3::ZERO,
            radius: 1.0,
            half_height: 0.1,
            round: 0.05,
        };
        assert!((c.distance(DVec3::new(0.5, 0.0, 0.3)) - 0.2).abs() < 1e-12);
        assert!((c.distance(DVec3::new(1.5, 0.0, 0.0)) - 0.5).abs() < 1e-12);
        let k = Solid::Capsule {
            a: DVec3::ZERO,
            b: DVec3::Z,
            radius: 0.2,
        };
        assert!((k.distance(DVec3::new(1.0, 0.0, 0.5)) - 0.8).abs() < 1e-12);
        assert!(Support::default().distance(DVec3::ZERO).is_infinite());
    }

    #[test]
    fn a_grown_support_scales_each_part_about_its_centre() {
        let b = Support {
            solids: vec![
                Solid::RoundedBox {
                    centre: DVec3::new(0.0, 0.0, 1.0),
                    half: DVec3::new(0.2, 0.1, 0.3),
                    round: 0.05,
                },
                Solid::Capsule {
                    a: DVec3::new(0.5, 0.0, 1.0),
                    b: DVec3::new(1.0, 0.0, 1.0),
                    radius: 0.04,
                },
                Solid::Floor { height: 0.0 },
            ],
        };
        let half = b.grown(0.5);
        // The box half as deep, the capsule half as thick about its axis, the floor kept.
        assert!((half.distance(DVec3::new(0.0, 0.2, 1.0)) - 0.15).abs() < 1e-12);
        assert!((half.distance(DVec3::new(0.7, 0.0, 1.1)) - 0.08).abs() < 1e-12);
        assert!((half.distance(DVec3::new(3.0, 0.0, 0.25)) - 0.25).abs() < 1e-12);
        assert_eq!(b.grown(1.0), b);
    }
}
