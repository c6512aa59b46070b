//! Arbitrary output variables: what a camera path records at its first surface besides
//! radiance.

/// An arbitrary output variable recorded at the first non-null surface a camera ray meets
/// (the mean over the pixel's samples). The woven debug views are 0 on other materials.
///
/// To add one: a variant with its [`Aov::channel_names`], [`Aov::name`] and [`Aov::key`], and
/// its value in the integrator's first-hit record (`integrator/primary.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Aov {
    /// BSDF reflectance estimate (RGB); 0 where the ray escapes. For the woven BYSDF, which has
    /// no closed form, the first BSDF sample's weight (an unbiased one-sample estimate).
    Albedo,
    /// World-space shading normal (XYZ, facing the camera; the fibre normal on woven cloth);
    /// 0 where the ray escapes.
    Normal,
    /// Distance from the camera along the ray; 0 where the ray escapes.
    Depth,
    /// Texture coordinates of the first hit (U, V).
    Uv,
    /// Woven: the implicit yarn's cylinder normal (world XYZ, without ply/fibre detail) — the
    /// normal map of paper Fig. 4.
    YarnNormal,
    /// Woven: yarn family, 1 = warp, 2 = weft, 0 = not a yarn.
    YarnFamily,
    /// Woven: global yarn id (warp row or weft column, not reduced modulo the tile).
    YarnId,
    /// Woven: lateral phase `s ∈ [−1, 1]` across the yarn (paper §4.1).
    LateralPhase,
    /// Woven: double-layer attenuation `τ` of the specular forward lobe (paper Eq. 4, Fig. 7).
    Attenuation,
    /// Woven: 1 where the camera ray passed through a yarn gap before its first scattering.
    GapMask,
    /// Woven: parallax-corrected UV minus the mesh UV (dU, dV).
    UvOffset,
}

impl Aov {
    /// Every AOV, in a stable order.
    pub const ALL: [Aov; 11] = [
        Aov::Albedo,
        Aov::Normal,
        Aov::Depth,
        Aov::Uv,
        Aov::YarnNormal,
        Aov::YarnFamily,
        Aov::YarnId,
        Aov::LateralPhase,
        Aov::Attenuation,
        Aov::GapMask,
        Aov::UvOffset,
    ];

    /// Number of channels.
    pub fn channels(self) -> usize {
        self.channel_names().len()
    }

    /// Channel names within the layer (EXR: `layer.channel`, e.g. `albedo.R`, `N.X`; `Z` has
    /// no layer).
    pub fn channel_names(self) -> &'static [&'static str] {
        match self {
            Aov::Albedo => &["R", "G", "B"],
            Aov::Normal | Aov::YarnNormal => &["X", "Y", "Z"],
            Aov::Uv | Aov::UvOffset => &["U", "V"],
            Aov::Depth => &["Z"],
            Aov::YarnFamily | Aov::YarnId | Aov::LateralPhase | Aov::Attenuation | Aov::GapMask => {
                &["V"]
            }
        }
    }

    /// Layer name (for EXR: `albedo.R`, `N.X`, `Z`, ...); empty for the depth `Z`, which is a
    /// top-level channel as Blender, Nuke and tev expect.
    pub fn name(self) -> &'static str {
        self.names().1
    }

    /// The name users type (`--aov albedo,normal,tau`).
    pub const fn key(self) -> &'static str {
        self.names().0
    }

    /// `(key, layer name)`.
    const fn names(self) -> (&'static str, &'static str) {
        match self {
            Aov::Albedo => ("albedo", "albedo"),
            Aov::Normal => ("normal", "N"),
            Aov::Depth => ("depth", ""),
            Aov::Uv => ("uv", "uv"),
            Aov::YarnNormal => ("yarn_normal", "yarn_N"),
            Aov::YarnFamily => ("yarn_family", "yarn_family"),
            Aov::YarnId => ("yarn_id", "yarn_id"),
            Aov::LateralPhase => ("s", "s"),
            Aov::Attenuation => ("tau", "tau"),
            Aov::GapMask => ("gap", "gap"),
            Aov::UvOffset => ("uv_offset", "uv_offset"),
        }
    }

    /// Parse a user key (case-insensitive; `n` and `z` also accepted).
    pub fn from_key(key: &str) -> Option<Aov> {
        let k = key.trim().to_ascii_lowercase();
        match k.as_str() {
            "n" => return Some(Aov::Normal),
            "z" => return Some(Aov::Depth),
            _ => {}
        }
        Aov::ALL.into_iter().find(|a| a.key() == k)
    }
}
