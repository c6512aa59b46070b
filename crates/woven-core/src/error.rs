//! The one error of invalid parameters ([`ParamError`]), returned when a material is built.
//! Every field names itself, its value and the range it must lie in; hot paths never fail.

use crate::weave::hit::YarnFamily;
use core::fmt;

/// A parameter outside its documented range (or not finite), found when a material is built
/// from its parameters.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ParamError {
    /// `field` (of the `family`'s parameters when given) is `value`, outside `[min, max]`
    /// (a NaN is reported this way too).
    OutOfRange {
        /// Yarn family whose parameters hold the field; `None` for material-wide fields.
        family: Option<YarnFamily>,
        /// Field name, e.g. `"spec_roughness.x"`.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// Inclusive lower bound.
        min: f64,
        /// Inclusive upper bound.
        max: f64,
    },
    /// A field of the weave geometry (`WeaveParams`: tiling, radii, mesh height, grazing guard,
    /// shadow tolerance) outside its range, which may be open (or not finite).
    Weave {
        /// Field name in `WeaveParams`.
        field: &'static str,
        /// The value given.
        value: f32,
        /// The accepted range, in words (e.g. `"in (0, 1]"`).
        expected: &'static str,
    },
    /// Two fields that set the same thing were both given (e.g. a family's `colour`, which
    /// solves for the body albedos, and `body_reflection`, which sets one directly).
    Conflict {
        /// Yarn family whose parameters hold the fields; `None` for material-wide fields.
        family: Option<YarnFamily>,
        /// The first field.
        field: &'static str,
        /// The field it conflicts with.
        with: &'static str,
    },
    /// An iteration count of a parallax mode is outside `1..=64`.
    BadIterations {
        /// The count given.
        iters: u32,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamError::OutOfRange {
                family,
                field,
                value,
                min,
                max,
            } => {
                if let Some(fam) = family {
                    write!(f, "{fam:?}.")?;
                }
                write!(f, "{field} = {value} is outside [{min}, {max}]")
            }
            ParamError::Weave {
                field,
                value,
                expected,
            } => write!(
                f,
                "weave parameter `{field}` = {value}: expected {expected}"
            ),
            ParamError::BadIterations { iters } => {
                write!(f, "parallax iteration count {iters}: expected 1..=64")
            }
            ParamError::Conflict {
                family,
                field,
                with,
            } => {
                let fam = match family {
                    Some(YarnFamily::Warp) => "warp.",
                    Some(YarnFamily::Weft) => "weft.",
                    None => "",
                };
                // Scene-form keys (lower case), as the user wrote them.
                write!(
                    f,
                    "{fam}{field} and {fam}{with} both given: give one (`colour` is a reflectance \
                     the body albedos are solved for; `body_reflection` and \
                     `body_transmission` set them directly)"
                )
            }
        }
    }
}

impl core::error::Error for ParamError {}

/// `Ok` when `min ≤ value ≤ max` (never for NaN), else the [`ParamError::OutOfRange`] naming it.
pub(crate) fn check(
    family: Option<YarnFamily>,
    field: &'static str,
    value: f32,
    min: f32,
    max: f32,
) -> Result<(), ParamError> {
    if value >= min && value <= max {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            family,
            field,
            value: value as f64,
            min: min as f64,
            max: max as f64,
        })
    }
}
