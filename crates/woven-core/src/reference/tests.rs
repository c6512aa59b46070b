//! Tests of the swept-tube reference: the tubes against brute force and closed forms, and the
//! explicit-yarn shading through the BSDF harness.

mod shading;
mod tube_point;
mod tubes;
