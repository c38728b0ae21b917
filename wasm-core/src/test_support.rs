//! Helpers shared by the unit tests: masks drawn along a function, a propagation config,
//! and a small deterministic generator.

use crate::mask::Mask;
use crate::options::{PipelineOptions, PropagationOptions, TravelDirection};
use crate::propagation::forward::PropagationConfig;

/// Draws a cable of width `w` px along y = f(x) for x in [x0, x1].
pub fn draw(mask: &mut Mask, x0: usize, x1: usize, w: f64, f: impl Fn(f64) -> f64) {
    for x in x0..x1.min(mask.width) {
        let yc = f(x as f64);
        for y in 0..mask.height {
            if (y as f64 - yc).abs() <= w / 2.0 {
                mask.set(x, y, true);
            }
        }
    }
}

/// The propagation settings the tests use on a `w`-px-wide image (the authors' 40° turn;
/// the direction of travel smoothed, as when the tests were written).
pub fn cfg(w: usize) -> PropagationConfig {
    PropagationConfig {
        depth: 8.0,
        half_height: 6.0,
        mpc_max: 5,
        direction: 1.0,
        x_stop: (w - 1) as f64,
        x_stop_is_border: true,
        max_arc: f64::INFINITY,
        max_turn_deg: 40.0,
        cable_width: 4.0,
        options: PropagationOptions { direction: TravelDirection::Smoothed, ..PipelineOptions::paper().propagation },
    }
}

/// Knuth's MMIX linear congruential generator: the same numbers everywhere.
pub struct Lcg(pub u64);

impl Lcg {
    fn step(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0
    }
    /// The high 31 bits.
    pub fn u32(&mut self) -> u32 {
        (self.step() >> 33) as u32
    }
    /// Uniform in [0, 1), 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.step() >> 11) as f64 / (1u64 << 53) as f64
    }
}
