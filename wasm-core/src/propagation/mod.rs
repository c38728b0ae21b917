//! Window propagation: FWP (Section 3.2) and BWP (Section 3.3, Algorithm 2), and for free
//! cables FWP along the cable's own tangent (`tangent`, issue 16).

pub mod backward;
pub mod forward;
pub mod tangent;

pub use forward::{locate_start, propagate, Propagation, PropagationConfig, StopReason, Window};
