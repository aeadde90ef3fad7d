//! The helper thread of a two-tier trace and where the two threads run: the helper
//! traces the stretch from the window's top (`critical::upper`) and locates the folds the
//! trace brackets (`AccurateFolds`).

use super::error::CriticalResult;
use super::tiers::{AccurateFolds, LocatedFold};
use super::upper::{self, UpperStart, UpperStretch};
use crate::model::Bogie;
use continuation::branch::{BranchPoint, ContinuationParams};
use continuation::periodic::PeriodicOrbitProblem;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

/// The helper thread of a two-tier trace: the upper stretch first, if asked for, then
/// the folds the trace brackets. A fold bracketed while the helper is still tracing the
/// stretch is kept, and handed to the helper after the trace's next step once it is
/// free, or located on the trace's thread when the trace waits for the stretch at v_meet
/// or ends first. A fold's location does not depend on the thread it ran on.
pub(super) struct Helper<'scope, 'env> {
    accurate: Option<&'env AccurateFolds>,
    jobs: mpsc::Sender<(usize, FoldJob)>,
    /// The stretch, until it is received.
    upper: Option<mpsc::Receiver<Option<UpperStretch>>>,
    /// The stretch as received (None inside: not found, or not plain).
    stretch: Option<Option<UpperStretch>>,
    /// Folds kept for the trace's thread while the helper traces the stretch.
    deferred: Vec<(usize, FoldJob)>,
    /// Folds located on the trace's thread.
    located_here: Vec<(usize, CriticalResult<LocatedFold>)>,
    /// The number of folds submitted.
    submitted: usize,
    /// The results of the folds handed to the helper, as it finishes them.
    done: mpsc::Receiver<(usize, CriticalResult<LocatedFold>)>,
    /// Joined by the scope, not by [`Helper::finish`]: the blocked helper's wake-up and
    /// exit (0.3 ms in a fresh process) overlap the trace's work after the trace.
    solving: std::thread::ScopedJoinHandle<'scope, ()>,
}

/// Sets the flag that stops the helper's stretch (`upper::trace_down`) when dropped.
pub(super) struct StopsStretch<'a>(pub &'a AtomicBool);

impl Drop for StopsStretch<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// A fold to locate: a copy of the trace's problem as it stood at the fold, and the
/// bracket (the step's two points and the index of the first).
pub(super) type FoldJob = (PeriodicOrbitProblem<Bogie>, BranchPoint, BranchPoint, usize);

impl<'scope, 'env> Helper<'scope, 'env> {
    /// Starts the helper thread in `scope`.
    pub(super) fn spawn(
        scope: &'scope std::thread::Scope<'scope, 'env>,
        accurate: Option<&'env AccurateFolds>,
        cp: &'env ContinuationParams,
        upper: Option<(
            PeriodicOrbitProblem<Bogie>,
            &'env UpperStart,
            &'env AtomicBool,
        )>,
    ) -> Self {
        let (jobs, todo) = mpsc::channel::<(usize, FoldJob)>();
        let (finished, done) = mpsc::channel();
        let (sent, received) = mpsc::channel();
        let wanted = upper.is_some();
        let solving = scope.spawn(move || {
            if let Some((copy, start, unwanted)) = upper {
                // The trace may have gone on alone and dropped the receiver.
                let _ = sent.send(upper::trace_down(copy, start, cp, unwanted));
            }
            let Some(acc) = accurate else {
                return;
            };
            for (k, (mut copy, a, b, after)) in todo {
                // The trace receives every result it handed over before it ends.
                let _ = finished.send((k, acc.locate(&mut copy, &a, &b, after)));
            }
        });
        Self {
            accurate,
            jobs,
            upper: wanted.then_some(received),
            stretch: None,
            deferred: Vec::new(),
            located_here: Vec::new(),
            submitted: 0,
            done,
            solving,
        }
    }

    /// Whether the helper is still tracing the stretch (its result is kept when not).
    fn tracing_stretch(&mut self) -> bool {
        let Some(received) = &self.upper else {
            return false;
        };
        let stretch = match received.try_recv() {
            Ok(stretch) => stretch,
            Err(mpsc::TryRecvError::Empty) => return true,
            Err(mpsc::TryRecvError::Disconnected) => None,
        };
        self.stretch = Some(stretch);
        self.upper = None;
        false
    }

    /// Hands a bracketed fold to the helper, or keeps it for the trace's thread while
    /// the helper traces the stretch.
    pub(super) fn submit(&mut self, job: FoldJob) {
        let k = self.submitted;
        self.submitted += 1;
        if self.tracing_stretch() {
            self.deferred.push((k, job));
        } else {
            self.send((k, job));
        }
    }

    fn send(&self, job: (usize, FoldJob)) {
        self.jobs
            .send(job)
            .expect("the helper takes jobs until the trace ends");
    }

    /// Hands the kept folds to the helper once it has finished the stretch.
    pub(super) fn hand_over_deferred(&mut self) {
        if !self.deferred.is_empty() && !self.tracing_stretch() {
            for job in std::mem::take(&mut self.deferred) {
                self.send(job);
            }
        }
    }

    /// Locates the kept folds on the calling (the trace's) thread.
    fn locate_deferred(&mut self) {
        let Some(acc) = self.accurate else { return };
        for (k, (mut copy, a, b, after)) in self.deferred.drain(..) {
            self.located_here
                .push((k, acc.locate(&mut copy, &a, &b, after)));
        }
    }

    /// The stretch from the top, waiting for it (after locating the kept folds).
    pub(super) fn stretch(&mut self) -> Option<UpperStretch> {
        self.locate_deferred();
        if let Some(received) = self.upper.take() {
            self.stretch = Some(received.recv().ok().flatten());
        }
        self.stretch.take().flatten()
    }

    /// The located folds, in the order they were submitted. The helper is told that no
    /// more come and left to end on its own (its scope joins it).
    pub(super) fn finish(mut self) -> Vec<CriticalResult<LocatedFold>> {
        self.locate_deferred();
        drop(self.jobs);
        // Every fold submitted and neither located here nor kept was handed to the helper.
        let mut all = Vec::with_capacity(self.submitted);
        for _ in 0..self.submitted - self.located_here.len() - self.deferred.len() {
            match self.done.recv() {
                Ok(located) => all.push(located),
                // The helper ended before sending them all: it panicked.
                Err(_) => match self.solving.join() {
                    Err(panic) => std::panic::resume_unwind(panic),
                    Ok(()) => unreachable!("the helper sends every fold it was handed"),
                },
            }
        }
        all.append(&mut self.located_here);
        all.sort_by_key(|(k, _)| *k);
        all.into_iter().map(|(_, located)| located).collect()
    }
}
