//! The one training loop: a trainer iterated until a number of iterations is done, with a
//! callback after each iteration (curves, checkpoints, progress, an early stop), as SB3's
//! `learn(total, callback)` or burn-train's learner with its event handlers.
//!
//! Every edge runs it: the CLI's `train` (metrics, checkpoints, its progress bar), the experiment
//! grid (the validation curve), `bench train` (the phase times) and, through
//! [`train_pausing`], the page's Worker, which pauses between iterations so that its event loop
//! can deliver a stop message.

use std::future::Future;
use std::ops::ControlFlow;
use std::pin::pin;
use std::task::{Context, Poll, Waker};

use serde::{Deserialize, Serialize};

use super::metrics::IterationMetrics;
use crate::error::Result;

/// What the loop drives: one iteration at a time, and how many are done.
pub trait Iterate {
    /// One iteration of Algorithm 1.
    ///
    /// # Errors
    /// As the trainer's iteration ([`crate::error::Error::Numeric`] for a non-finite value).
    fn iterate(&mut self) -> Result<IterationMetrics>;
    /// Iterations done.
    fn iteration(&self) -> usize;
}

/// One finished iteration, as a callback sees it.
#[derive(Clone, Copy, Debug)]
pub struct Step<'a> {
    /// Iterations done, this one included (1 after a fresh trainer's first).
    pub iteration: usize,
    /// The iteration count the run stops at.
    pub until: usize,
    /// What the iteration reports.
    pub metrics: &'a IterationMetrics,
}

impl Step<'_> {
    /// Whether the run ends with this iteration.
    pub fn is_last(&self) -> bool {
        self.iteration >= self.until
    }

    /// Whether this iteration is due for something done every `every` iterations: a multiple of
    /// `every`, or the run's last (`every` 0 means only the last).
    pub fn every(&self, every: usize) -> bool {
        (every > 0 && self.iteration % every == 0) || self.is_last()
    }
}

/// What runs after each iteration; `Break` stops the run there.
pub trait Callback<I: ?Sized> {
    /// Called with the trainer after each iteration.
    ///
    /// # Errors
    /// Whatever the callback fails with (a checkpoint that cannot be written, a failed
    /// evaluation); the run stops with it.
    fn on_iteration(&mut self, trainer: &I, step: &Step<'_>) -> Result<ControlFlow<()>>;
}

impl<I: ?Sized, F> Callback<I> for F
where
    F: FnMut(&I, &Step<'_>) -> Result<ControlFlow<()>>,
{
    fn on_iteration(&mut self, trainer: &I, step: &Step<'_>) -> Result<ControlFlow<()>> {
        self(trainer, step)
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct Trained {
    /// Iterations this run did.
    pub iterations: usize,
    /// Iterations done in all (the trainer's count at the end).
    pub iteration: usize,
    /// Whether the callback stopped it before `until`.
    pub stopped: bool,
}

/// Iterate `trainer` until it has done `until` iterations (none if it has already), calling
/// `callback` after each one.
///
/// # Errors
/// The first error of an iteration or of the callback; the iterations before it stand.
pub fn train<I, C>(trainer: &mut I, until: usize, callback: &mut C) -> Result<Trained>
where
    I: Iterate + ?Sized,
    C: Callback<I> + ?Sized,
{
    let run = pin!(train_pausing(trainer, until, callback, || {
        std::future::ready(())
    }));
    match run.poll(&mut Context::from_waker(Waker::noop())) {
        Poll::Ready(r) => r,
        // every pause is `ready`, so the loop never waits
        Poll::Pending => unreachable!("a ready pause never suspends the training loop"),
    }
}

/// [`train`] with `pause()` awaited after each iteration's callback unless the run ends there:
/// what a browser's Worker needs to keep its event loop turning (a timer of 0 ms lets a stop
/// message in). The core runs no executor; the caller awaits the future.
///
/// # Errors
/// As [`train`].
pub async fn train_pausing<I, C, P, F>(
    trainer: &mut I,
    until: usize,
    callback: &mut C,
    mut pause: P,
) -> Result<Trained>
where
    I: Iterate + ?Sized,
    C: Callback<I> + ?Sized,
    P: FnMut() -> F,
    F: Future<Output = ()>,
{
    let mut done = Trained {
        iterations: 0,
        iteration: trainer.iteration(),
        stopped: false,
    };
    while trainer.iteration() < until {
        let metrics = trainer.iterate()?;
        done.iterations += 1;
        done.iteration = trainer.iteration();
        let step = Step {
            iteration: done.iteration,
            until,
            metrics: &metrics,
        };
        if callback.on_iteration(trainer, &step)?.is_break() {
            done.stopped = !step.is_last();
            break;
        }
        if !step.is_last() {
            pause().await;
        }
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    /// A trainer that counts; its metrics carry the iteration.
    struct Count(usize);

    impl Iterate for Count {
        fn iterate(&mut self) -> Result<IterationMetrics> {
            self.0 += 1;
            if self.0 == 99 {
                return Err(Error::numeric("loss").at_iteration(99));
            }
            Ok(IterationMetrics {
                iteration: self.0 as f64,
                ..Default::default()
            })
        }
        fn iteration(&self) -> usize {
            self.0
        }
    }

    #[test]
    fn it_iterates_to_until_calling_back_after_each_with_the_cadence() {
        let mut t = Count(3);
        let mut seen = Vec::new();
        let mut cb = |t: &Count, s: &Step<'_>| {
            assert_eq!(t.0, s.iteration);
            assert_eq!(s.metrics.iteration, s.iteration as f64);
            seen.push((s.iteration, s.every(2), s.is_last()));
            Ok(ControlFlow::Continue(()))
        };
        let r = train(&mut t, 6, &mut cb).unwrap();
        assert_eq!(
            r,
            Trained {
                iterations: 3,
                iteration: 6,
                stopped: false
            }
        );
        // already there: nothing runs
        let r = train(&mut t, 5, &mut cb).unwrap();
        assert_eq!((r.iterations, r.iteration), (0, 6));
        assert_eq!(seen, [(4, true, false), (5, false, false), (6, true, true)]);
    }

    #[test]
    fn a_callback_stops_the_run_and_its_error_ends_it() {
        let mut t = Count(0);
        let mut stop_at_2 = |_: &Count, s: &Step<'_>| {
            Ok(if s.iteration == 2 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            })
        };
        let r = train(&mut t, 10, &mut stop_at_2).unwrap();
        assert_eq!((r.iterations, r.iteration, r.stopped), (2, 2, true));
        // a break at the last iteration is no early stop
        let r = train(&mut t, 3, &mut |_: &Count, _: &Step<'_>| {
            Ok(ControlFlow::Break(()))
        })
        .unwrap();
        assert!(!r.stopped);
        let e = train(&mut t, 10, &mut |_: &Count, _: &Step<'_>| {
            Err(Error::config("checkpoint", "cannot be written"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("checkpoint"), "{e}");
        assert_eq!(t.0, 4);
        // an iteration's error ends the run
        let mut t = Count(97);
        let e = train(&mut t, 120, &mut |_: &Count, _: &Step<'_>| {
            Ok(ControlFlow::Continue(()))
        });
        assert!(matches!(
            e,
            Err(Error::Numeric {
                iteration: Some(99),
                ..
            })
        ));
    }

    #[test]
    fn the_pausing_loop_pauses_between_iterations_only() {
        let mut t = Count(0);
        let mut pauses = 0;
        let mut go_on = |_: &Count, _: &Step<'_>| Ok(ControlFlow::Continue(()));
        let run = train_pausing(&mut t, 4, &mut go_on, || {
            pauses += 1;
            std::future::ready(())
        });
        let r = match pin!(run).poll(&mut Context::from_waker(Waker::noop())) {
            Poll::Ready(r) => r.unwrap(),
            Poll::Pending => panic!("ready pauses"),
        };
        assert_eq!((r.iterations, pauses), (4, 3));
    }

    #[test]
    fn every_with_zero_is_only_the_last() {
        let m = IterationMetrics::default();
        let s = |iteration| Step {
            iteration,
            until: 5,
            metrics: &m,
        };
        assert!(!s(4).every(0) && s(5).every(0));
        assert!(s(3).every(3) && !s(4).every(3));
    }
}
