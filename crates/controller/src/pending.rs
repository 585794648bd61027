//! The evaluation of the pending sample instant, kept from `calculate_values` for the step
//! that processes it.
//!
//! A master of this direct-feedthrough controller sets the inputs at a communication point,
//! reads the commands (the export layer's `calculate_values` evaluates the control law at the
//! pending instant), then steps. If nothing was set in between (the export layer tells the
//! step so), the step's first instant would evaluate the same law on the same states and
//! inputs again: it takes the kept evaluation instead, bit for bit what evaluating again
//! gives. A cache, not state: left out of serialization, never makes two controllers unequal.

use std::fmt;

/// The evaluation `E` of sample instant `k`, if one is kept.
#[derive(Clone)]
pub struct Pending<E>(Option<(u64, E)>);

impl<E> Pending<E> {
    /// Keeps `e`, the evaluation of instant `k`.
    pub fn keep(&mut self, k: u64, e: E) {
        self.0 = Some((k, e));
    }

    /// The kept evaluation if it is of instant `k`, borrowed (an evaluation is a few hundred
    /// bytes: the step reads it in place).
    pub fn get(&self, k: u64) -> Option<&E> {
        match &self.0 {
            Some((j, e)) if *j == k => Some(e),
            _ => None,
        }
    }

    /// Forgets the kept evaluation.
    pub fn clear(&mut self) {
        self.0 = None;
    }
}

impl<E> Default for Pending<E> {
    fn default() -> Self {
        Pending(None)
    }
}

/// A cache never makes two models differ.
impl<E> PartialEq for Pending<E> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl<E> fmt::Debug for Pending<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Pending")
    }
}
