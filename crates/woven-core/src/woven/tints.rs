//! Per-yarn tints of the body lobes: a tint table validated and turned into one tinted copy of
//! the family's lobes per distinct tint.

use super::params::MAX_TINTS;
use crate::bysdf::family::FamilyLobes;
use crate::error::ParamError;
use crate::weave::hit::YarnFamily;
use alloc::vec::Vec;
use glam::Vec3;

/// Validate a tint table and build one tinted copy of `lobes` per distinct tint.
///
/// The body reflection `f_x^B` is linear in `(α', R_d)` jointly (per channel, for a scale in
/// `[0, 1]`), so scaling both scales the lobe by the tint exactly; `f_y^B` scales through `ρ_y`.
/// The lobe-selection weights keep the family colour's luminance (sampling only; `pdf` agrees).
pub(crate) fn build_tints(
    lobes: &FamilyLobes,
    tints: &[Vec3],
    fam: YarnFamily,
) -> Result<(Vec<FamilyLobes>, Vec<u32>), ParamError> {
    if tints.len() > MAX_TINTS {
        return Err(ParamError::OutOfRange {
            family: Some(fam),
            field: "tints.len",
            value: tints.len() as f64,
            min: 0.0,
            max: MAX_TINTS as f64,
        });
    }
    for (i, t) in tints.iter().enumerate() {
        for c in t.to_array() {
            if !(0.0..=1.0).contains(&c) {
                return Err(ParamError::OutOfRange {
                    family: Some(fam),
                    field: TINT_FIELDS[i.min(TINT_FIELDS.len() - 1)],
                    value: c as f64,
                    min: 0.0,
                    max: 1.0,
                });
            }
        }
    }
    let mut order: Vec<(u32, u32, u32, u32)> = tints
        .iter()
        .enumerate()
        .map(|(i, t)| (t.x.to_bits(), t.y.to_bits(), t.z.to_bits(), i as u32))
        .collect();
    order.sort_unstable();
    let mut tinted: Vec<FamilyLobes> = Vec::new();
    let mut index = alloc::vec![0u32; tints.len()];
    let mut last = None;
    for &(x, y, z, i) in &order {
        if last != Some((x, y, z)) {
            last = Some((x, y, z));
            tinted.push(lobes.tinted(tints[i as usize]));
        }
        index[i as usize] = (tinted.len() - 1) as u32;
    }
    Ok((tinted, index))
}

/// Field names for a bad tint: the index of the first few entries is named, later ones share
/// the last name (the value is reported either way).
const TINT_FIELDS: [&str; 9] = [
    "tints[0]",
    "tints[1]",
    "tints[2]",
    "tints[3]",
    "tints[4]",
    "tints[5]",
    "tints[6]",
    "tints[7]",
    "tints[8+]",
];
