//! The wide path: eight pixel samples traced and shaded in lockstep, lane `i` computing exactly
//! the bits the scalar path ([`crate::integrator`]) computes for its sample, so images do not
//! depend on which path rendered them.

pub(crate) mod camera8;
pub(crate) mod conductor8;
pub(crate) mod frame8;
pub(crate) mod hit8;
pub(crate) mod lambert8;
pub(crate) mod lanes;
pub(crate) mod light8;
pub(crate) mod math8;
pub(crate) mod path;
pub(crate) mod ray8;
pub(crate) mod sampler8;
pub(crate) mod sampling8;
