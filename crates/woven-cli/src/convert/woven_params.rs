//! The woven model's parameters: woven-core's [`WovenOverrides`], read straight from the
//! material's table, applied on top of the `WovenParams` the material starts from (its preset's,
//! or the model's defaults). woven-core checks each given value against its range; each one
//! outside is reported here at its key. woven-core validates the whole material again when it
//! is built.

use toml::Spanned;
use woven_core::{ParamError, WovenOverrides, WovenParams, YarnFamily};

use super::Cx;
use crate::scene_file::MaterialDesc;

/// The scene key of a woven-core field: `warp.<field>`, `weft.<field>`, or the field itself.
fn key_path(family: Option<YarnFamily>, field: &str) -> String {
    match family {
        Some(YarnFamily::Warp) => format!("warp.{field}"),
        Some(YarnFamily::Weft) => format!("weft.{field}"),
        None => field.to_string(),
    }
}

/// Apply the model parameters `o` of woven material `m` (key `key`) to `p`.
pub(super) fn apply(
    cx: &mut Cx<'_>,
    m: &Spanned<MaterialDesc>,
    o: &WovenOverrides,
    p: &mut WovenParams,
    key: &str,
) {
    let Err(errors) = o.apply(p) else {
        return;
    };
    for e in errors {
        match &e {
            ParamError::OutOfRange {
                family,
                field,
                value,
                min,
                max,
            } => {
                let path = key_path(*family, field);
                let span = m.get_ref().spans.get(&path).unwrap_or(m.span());
                // The values are f32 (counts: small integers) widened; print them as written.
                let (value, min, max) = (*value as f32, *min as f32, *max as f32);
                cx.err_span(
                    span,
                    &format!("{key}.{path}"),
                    format!("{value} is outside [{min}, {max}]"),
                );
            }
            ParamError::Conflict { family, field, .. } => {
                let path = key_path(*family, field);
                let span = m.get_ref().spans.get(&path).unwrap_or(m.span());
                cx.err_span(span, &format!("{key}.{path}"), e.to_string());
            }
            _ => cx.err(m, key, e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use woven_core::{ParallaxMode, WeavePattern, WovenOverrides, WovenParams};

    use crate::convert::{Overrides, convert};
    use crate::diag::SourceFile;
    use crate::scene_file::parse_scene_text;

    /// The parameters of a plain-weave material with the extra keys `keys`.
    fn params(keys: &str) -> WovenParams {
        let text = format!(
            "[material.c]\nkind = 'woven'\npattern = {{ name = 'plain' }}\n{keys}\n\
             [[shape]]\nkind = 'rectangle'\nmaterial = 'c'\n"
        );
        let src = SourceFile::new("s.toml", text);
        let desc = parse_scene_text(&src).unwrap();
        let loaded = convert(&src, &desc, &Overrides::default()).unwrap();
        loaded.woven[0].params.clone()
    }

    /// Every model key, written in a scene, reaches the material as woven-core's own reading
    /// of the same keys applies it (which woven-core's tests check field by field).
    #[test]
    fn every_model_key_reaches_the_material_as_woven_core_applies_it() {
        let keys = "radius_warp = 0.4\nradius_weft = 0.3\nh0 = 0.5\nshadow_eps = 0.5\n\
             parallax = 'fixed_point'\nparallax_iters = 7\nyarn_top = 'exact'\n\
             shadowing = false\ndouble_layer = false\nfibre_detail = false\ncombine = 'additive'\n\
             warp = { eta = 1.4, spec_colour = [0.5, 0.5, 0.5], spec_roughness = [0.3, 0.4], \
             trans_colour = [0.2, 0.2, 0.2], trans_roughness = 0.5, body_reflection = [0.1, 0.2, 0.3], \
             body_transmission = [0.3, 0.2, 0.1], m_r = 0.3, beta = 0.7, sigma_spec_r = 5, \
             sigma_body_r = 1, ao_floor_ply = 0.1, ao_floor_fibre = 0.2, plies = 4, fibres = 30, \
             ply_twist_r = 1, fibre_twist_r = -1, ao_model = 'code', texture_precision = 'f32' }\n\
             weft = { colour = [0.4, 0.5, 0.6] }";
        let o: WovenOverrides = toml::from_str(keys).unwrap();
        let mut want = WovenParams::new(WeavePattern::plain(), 1.0, 1.0);
        o.apply(&mut want).unwrap();
        assert_eq!(params(keys), want);
        // Every key moved its field away from the default.
        assert_ne!(
            want.warp,
            WovenParams::new(WeavePattern::plain(), 1.0, 1.0).warp
        );
        assert_eq!(want.weave.parallax, ParallaxMode::FixedPoint { n: 7 });
    }

    #[test]
    fn keys_left_out_keep_the_starting_values() {
        // Without a preset, the families start from the default colours.
        let mut start = WovenParams::new(WeavePattern::plain(), 1.0, 1.0);
        start.warp.colour = Some(glam::Vec3::from_array(
            crate::convert::woven::DEFAULT_WARP_COLOUR,
        ));
        start.weft.colour = Some(glam::Vec3::from_array(
            crate::convert::woven::DEFAULT_WEFT_COLOUR,
        ));
        assert_eq!(params(""), start);
        // The iterations alone pick the default solver with that many iterations.
        let p = params("parallax_iters = 3");
        assert_eq!(
            p.weave.parallax,
            ParallaxMode::BracketedNewton {
                iters: 3,
                midpoint: true
            }
        );
    }
}
