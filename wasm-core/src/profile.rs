//! Time per stage of the method, for `bench:speed` and the result's `timings_ms` (issue 17).
//!
//! Off unless a clock is installed ([`start`]); then every [`enter`] guard adds the time
//! spent inside its stage, exclusive of the stages entered from it, so the stages of one
//! run add up to the run's time. The clock is the host's (`performance.now()` in the
//! browser and Node, `Instant` natively): the core itself stays free of I/O.

use std::cell::RefCell;

/// The stages, named after the method's steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// `background_colors`: the background's palette (once per photo).
    BackgroundPalette,
    /// Algorithm 1, lines 1–24: per-pixel colour evidence (once per colour and threshold range).
    ColourEvidence,
    /// Algorithm 1, lines 25–29: the mask for one set of parameters.
    Segmentation,
    /// Section 3.2: window propagation, FWP's and each of BWP's.
    Propagation,
    /// Section 3.3, Algorithm 2: BWP's lines joined (its propagations counted in `Propagation`).
    Joining,
    /// Algorithm 2, lines 13–end: choosing and fitting BWP's line.
    LineChoice,
    /// Section 3.2: the polynomial chosen by cross-validation.
    Fitting,
    /// Section 3.4: the line likelihood and the problem detected.
    Critique,
    /// The curve returned (`output_curve`: spacing, centre snap).
    OutputCurve,
    /// Our second opinions' own work (support, agreement, bridges) outside the stages above.
    SecondOpinions,
    /// Free cables and `free_tails`: tracking along the tangent (issue 16).
    TangentTracking,
    /// `pipeline::harness`: line assignment, shared stretches, confidence.
    HarnessPass,
    /// Everything else inside the core (requests, JSON, bookkeeping).
    Other,
}

impl Stage {
    pub const ALL: [Stage; 13] = [
        Stage::BackgroundPalette,
        Stage::ColourEvidence,
        Stage::Segmentation,
        Stage::Propagation,
        Stage::Joining,
        Stage::LineChoice,
        Stage::Fitting,
        Stage::Critique,
        Stage::OutputCurve,
        Stage::SecondOpinions,
        Stage::TangentTracking,
        Stage::HarnessPass,
        Stage::Other,
    ];

    /// The key in the result's `timings_ms`.
    pub fn key(self) -> &'static str {
        match self {
            Stage::BackgroundPalette => "background_palette",
            Stage::ColourEvidence => "colour_evidence",
            Stage::Segmentation => "segmentation",
            Stage::Propagation => "propagation",
            Stage::Joining => "joining",
            Stage::LineChoice => "line_choice",
            Stage::Fitting => "fitting",
            Stage::Critique => "critique",
            Stage::OutputCurve => "output_curve",
            Stage::SecondOpinions => "second_opinions",
            Stage::TangentTracking => "tangent_tracking",
            Stage::HarnessPass => "harness_pass",
            Stage::Other => "core_other",
        }
    }

    fn index(self) -> usize {
        Stage::ALL.iter().position(|&s| s == self).expect("every stage is listed")
    }
}

struct Profiler {
    clock: fn() -> f64,
    /// The stages entered and not yet left, with the time the innermost one last resumed.
    stack: Vec<Stage>,
    resumed: f64,
    totals: [f64; Stage::ALL.len()],
    calls: [u32; Stage::ALL.len()],
}

thread_local! {
    static PROFILER: RefCell<Option<Profiler>> = const { RefCell::new(None) };
}

/// Starts profiling with `clock` (milliseconds), clearing any totals.
pub fn start(clock: fn() -> f64) {
    PROFILER.with(|p| {
        *p.borrow_mut() = Some(Profiler {
            clock,
            stack: Vec::new(),
            resumed: clock(),
            totals: [0.0; Stage::ALL.len()],
            calls: [0; Stage::ALL.len()],
        })
    });
}

/// What one stage took: its milliseconds and how many times it was entered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageTime {
    pub stage: Stage,
    pub ms: f64,
    pub calls: u32,
}

/// Stops profiling and returns what each stage took.
pub fn take() -> Vec<StageTime> {
    PROFILER.with(|p| match p.borrow_mut().take() {
        Some(prof) => Stage::ALL
            .iter()
            .map(|&stage| StageTime { stage, ms: prof.totals[stage.index()], calls: prof.calls[stage.index()] })
            .collect(),
        None => vec![],
    })
}

/// Counts time in `stage` until the guard is dropped.
#[must_use = "the stage ends when the guard is dropped"]
pub fn enter(stage: Stage) -> Guard {
    PROFILER.with(|p| {
        if let Some(prof) = p.borrow_mut().as_mut() {
            let now = (prof.clock)();
            if let Some(&outer) = prof.stack.last() {
                prof.totals[outer.index()] += now - prof.resumed;
            }
            prof.stack.push(stage);
            prof.calls[stage.index()] += 1;
            prof.resumed = now;
        }
    });
    Guard(())
}

/// Runs `f` inside `stage`.
pub fn timed<T>(stage: Stage, f: impl FnOnce() -> T) -> T {
    let _guard = enter(stage);
    f()
}

pub struct Guard(());

impl Drop for Guard {
    fn drop(&mut self) {
        PROFILER.with(|p| {
            if let Some(prof) = p.borrow_mut().as_mut() {
                let now = (prof.clock)();
                if let Some(stage) = prof.stack.pop() {
                    prof.totals[stage.index()] += now - prof.resumed;
                }
                prof.resumed = now;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    thread_local! { static NOW: Cell<f64> = const { Cell::new(0.0) }; }
    fn fake_clock() -> f64 {
        NOW.with(|n| n.get())
    }
    fn advance(ms: f64) {
        NOW.with(|n| n.set(n.get() + ms));
    }

    #[test]
    fn nested_stages_count_their_own_time_only() {
        start(fake_clock);
        {
            let _outer = enter(Stage::LineChoice);
            advance(2.0);
            timed(Stage::Fitting, || advance(5.0));
            advance(1.0);
        }
        advance(100.0); // outside every stage: not counted
        let took: std::collections::HashMap<_, _> = take().into_iter().map(|t| (t.stage.key(), t)).collect();
        assert_eq!(took["line_choice"].ms, 3.0);
        assert_eq!(took["fitting"].ms, 5.0);
        assert_eq!((took["fitting"].calls, took["line_choice"].calls, took["joining"].calls), (1, 1, 0));
        assert_eq!(took.values().map(|t| t.ms).sum::<f64>(), 8.0);
    }

    #[test]
    fn without_a_clock_nothing_is_counted() {
        let _ = take();
        timed(Stage::Fitting, || advance(5.0));
        assert!(take().is_empty());
    }
}
