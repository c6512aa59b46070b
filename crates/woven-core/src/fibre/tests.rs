//! Tests of the ply and fibre detail: the geometric AO of the bakes and the fast lookup against
//! its literal transcription.

mod geometric_ao;
mod lookup;
