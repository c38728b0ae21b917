//! Window propagation: FWP (Section 3.2) and BWP (Section 3.3, Algorithm 2).

pub mod backward;
pub mod forward;

pub use forward::{locate_start, propagate, Propagation, PropagationConfig, StopReason, Window};
