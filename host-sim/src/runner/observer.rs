//! Observers of a run: what sees each step as it happens (the live view, the pacing).

use crate::report::{RunContext, Sample};
use anyhow::Result;

/// Sees a run as it goes: the live view and the pacing to wall-clock time
/// (`crate::live`) are observers. An error from an observer ends the run.
pub trait StepObserver {
    /// Called once, after the handshake and the uploads, before the first step.
    fn start(&mut self, _context: &RunContext) -> Result<()> {
        Ok(())
    }
    /// Called with each step's sample, before the plant integrates the step.
    fn step(&mut self, _sample: &Sample) -> Result<()> {
        Ok(())
    }
}

/// No observer.
impl StepObserver for () {}

/// The observer if there is one.
impl<T: StepObserver> StepObserver for Option<T> {
    fn start(&mut self, context: &RunContext) -> Result<()> {
        self.as_mut().map_or(Ok(()), |o| o.start(context))
    }
    fn step(&mut self, sample: &Sample) -> Result<()> {
        self.as_mut().map_or(Ok(()), |o| o.step(sample))
    }
}

/// Both observers, the first one first.
impl<A: StepObserver, B: StepObserver> StepObserver for (A, B) {
    fn start(&mut self, context: &RunContext) -> Result<()> {
        self.0.start(context)?;
        self.1.start(context)
    }
    fn step(&mut self, sample: &Sample) -> Result<()> {
        self.0.step(sample)?;
        self.1.step(sample)
    }
}
