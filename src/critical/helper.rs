//! The helper thread of a two-tier trace and where the two threads run: the helper
//! traces the stretch from the window's top (`critical::upper`) and locates the folds the
//! trace brackets (`AccurateFolds`), and each thread keeps to its own CPU while both work.

use super::branch::{AccurateFolds, LocatedFold};
use super::error::CriticalResult;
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
    /// Starts the helper on a CPU other than the trace's `trace_cpu`.
    pub(super) fn spawn(
        scope: &'scope std::thread::Scope<'scope, 'env>,
        accurate: Option<&'env AccurateFolds>,
        cp: &'env ContinuationParams,
        upper: Option<(
            PeriodicOrbitProblem<Bogie>,
            &'env UpperStart,
            &'env AtomicBool,
        )>,
        trace_cpu: Option<usize>,
    ) -> Self {
        let (jobs, todo) = mpsc::channel::<(usize, FoldJob)>();
        let (finished, done) = mpsc::channel();
        let (sent, received) = mpsc::channel();
        let wanted = upper.is_some();
        let solving = scope.spawn(move || {
            keep_off_cpu(trace_cpu);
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

/// The CPU the calling thread runs on (Linux; None elsewhere or when unknown).
pub(super) fn current_cpu() -> Option<usize> {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: sched_getcpu takes no arguments and only reads the calling thread's
        // state.
        usize::try_from(unsafe { libc::sched_getcpu() }).ok()
    }
    #[cfg(not(target_os = "linux"))]
    None
}

/// Keeps the calling thread off CPU `cpu` where it may run on another one (Linux; a
/// no-op elsewhere). The fold helper calls it with the trace's CPU: Linux often started
/// the freshly spawned helper on the trace's own CPU and left it there for the few
/// milliseconds of the trace, which then shared one CPU with it (in 3 of 10 fresh
/// `critical` processes measured; the first analysis of a process took 13.7 ms then;
/// medians of 25: 12.3 ms with the helper left alone, 11.6 ms with it kept off, 13.75 ms
/// with the code before the helper).
fn keep_off_cpu(cpu: Option<usize>) {
    #[cfg(target_os = "linux")]
    if let Some(cpu) = cpu.filter(|&c| c < libc::CPU_SETSIZE as usize) {
        let size = std::mem::size_of::<libc::cpu_set_t>();
        // SAFETY: the set is a plain bit mask, zeroed and then filled by the kernel
        // (pid 0: the calling thread); CPU_ISSET and CPU_CLR index within
        // CPU_SETSIZE, checked above. A failure leaves the affinity as it was.
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            if libc::sched_getaffinity(0, size, &mut set) == 0
                && libc::CPU_COUNT(&set) > 1
                && libc::CPU_ISSET(cpu, &set)
            {
                libc::CPU_CLR(cpu, &mut set);
                libc::sched_setaffinity(0, size, &set);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = cpu;
}

/// The calling thread held on its current CPU until dropped, when its former affinity is
/// restored (Linux; a no-op elsewhere). The trace holds itself on its CPU while the
/// helper, kept off that CPU, works beside it: otherwise Linux moved the trace onto the
/// helper's CPU in 4 of 6 fresh `critical` processes measured, and the trace ran at half
/// speed beside the helper (its fold bracketed after 7.2 ms instead of 3.3 ms).
pub(super) struct HeldOnCpu {
    #[cfg(target_os = "linux")]
    former: Option<libc::cpu_set_t>,
    /// Not Send: the guard restores the affinity of the thread that made it.
    _here: std::marker::PhantomData<*const ()>,
}

impl HeldOnCpu {
    pub(super) fn here(cpu: Option<usize>) -> Self {
        #[cfg(target_os = "linux")]
        {
            let former = cpu
                .filter(|&c| c < libc::CPU_SETSIZE as usize)
                .and_then(|cpu| {
                    let size = std::mem::size_of::<libc::cpu_set_t>();
                    // SAFETY: as in `keep_off_cpu`: plain bit masks, indices checked
                    // above, pid 0 the calling thread; a failure leaves the affinity as
                    // it was and nothing to restore.
                    unsafe {
                        let mut former: libc::cpu_set_t = std::mem::zeroed();
                        if libc::sched_getaffinity(0, size, &mut former) != 0
                            || libc::CPU_COUNT(&former) < 2
                            || !libc::CPU_ISSET(cpu, &former)
                        {
                            return None;
                        }
                        let mut only: libc::cpu_set_t = std::mem::zeroed();
                        libc::CPU_SET(cpu, &mut only);
                        (libc::sched_setaffinity(0, size, &only) == 0).then_some(former)
                    }
                });
            Self {
                former,
                _here: std::marker::PhantomData,
            }
        }
        #[cfg(not(target_os = "linux"))]
        {
            let _ = cpu;
            Self {
                _here: std::marker::PhantomData,
            }
        }
    }
}

impl Drop for HeldOnCpu {
    fn drop(&mut self) {
        #[cfg(target_os = "linux")]
        if let Some(former) = &self.former {
            // SAFETY: restores the mask read in `here` for the calling thread, the one
            // that made the guard (it is not Send).
            unsafe {
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), former);
            }
        }
    }
}
