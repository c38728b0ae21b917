//! dlo-core: the estimation engine of dlo-shape.
//!
//! Every stage is a pure function on plain data (masks, points, parameters); the
//! only I/O is [`decode`], and the wasm-bindgen surface lives in [`bindings`].
//! Section numbers refer to Malvido Fresnillo et al., Mechatronics 2023.

pub mod bindings;
pub mod centring;
pub mod critique;
pub mod decode;
pub mod fitting;
pub mod geometry;
pub mod joining;
pub mod jpeg_scan;
pub mod mask;
pub mod options;
pub mod params;
pub mod pipeline;
pub mod profile;
pub mod propagation;
pub mod requests;
pub mod segmentation;
pub mod start_tracking;
#[cfg(feature = "synthetic")]
pub mod synthetic;
#[cfg(test)]
mod test_support;
