//! Runs that depend on one another, side by side: each starts on the first free
//! worker once the runs it needs have finished, the earliest in the list first. A
//! reproduction's activities and its level-3 task are such runs: the task needs the
//! activities it acts with, not the postures and the gesture, and learns beside them
//! ([`crate::levels::activity::activities_of_run`]).
//!
//! Written here rather than taken from rayon: a rayon pool runs what is ready, but
//! has no way to hold a job back until others are done without blocking one of its
//! threads on it, and on two cores that thread is half the machine.

use std::sync::{Condvar, Mutex};

use crate::runner::error::Result;

/// One run: what it needs (indices of earlier or later jobs in the same list) and
/// the work.
pub struct Job<'a, T> {
    /// The jobs that must have finished before this one starts.
    pub needs: Vec<usize>,
    /// The work.
    pub run: Box<dyn FnOnce() -> Result<T> + Send + 'a>,
}

impl<'a, T> Job<'a, T> {
    /// A job that needs `needs`.
    pub fn new(needs: Vec<usize>, run: impl FnOnce() -> Result<T> + Send + 'a) -> Self {
        Job {
            needs,
            run: Box::new(run),
        }
    }
}

enum Slot<'a, T> {
    Waiting(Box<dyn FnOnce() -> Result<T> + Send + 'a>),
    Running,
    Done(Result<T>),
}

/// Runs `jobs` on `workers` threads (at least one): a free worker takes the first
/// job in the list whose needs have all finished. After a job fails no other one
/// starts; those under way finish. The results, in the list's order; the first
/// failure in the list's order, if any.
///
/// A job that needs itself, or one outside the list, or a cycle of jobs, never
/// becomes ready: it is refused before anything runs.
pub fn run_jobs<T: Send>(jobs: Vec<Job<'_, T>>, workers: usize) -> Result<Vec<T>> {
    let n = jobs.len();
    let needs: Vec<Vec<usize>> = jobs.iter().map(|j| j.needs.clone()).collect();
    check_order(&needs);
    let slots: Vec<Slot<'_, T>> = jobs.into_iter().map(|j| Slot::Waiting(j.run)).collect();
    let state = Mutex::new((slots, false));
    let changed = Condvar::new();
    let worker = || {
        loop {
            let (k, run) = {
                let mut guard = state.lock().expect("no job panicked");
                loop {
                    let (slots, failed) = &mut *guard;
                    if *failed {
                        return;
                    }
                    let done = |i: usize| matches!(slots[i], Slot::Done(_));
                    let ready = (0..n).find(|&k| {
                        matches!(slots[k], Slot::Waiting(_)) && needs[k].iter().all(|&i| done(i))
                    });
                    if let Some(k) = ready {
                        let Slot::Waiting(run) = std::mem::replace(&mut slots[k], Slot::Running)
                        else {
                            unreachable!("the job found is waiting")
                        };
                        break (k, run);
                    }
                    if !slots.iter().any(|s| matches!(s, Slot::Waiting(_))) {
                        return;
                    }
                    guard = changed.wait(guard).expect("no job panicked");
                }
            };
            // A job that panics stops the others from starting (and from waiting on
            // it for ever); the panic goes on to the caller.
            let result = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)) {
                Ok(result) => result,
                Err(panic) => {
                    state.lock().expect("no job panicked").1 = true;
                    changed.notify_all();
                    std::panic::resume_unwind(panic);
                }
            };
            let mut guard = state.lock().expect("no job panicked");
            guard.1 |= result.is_err();
            guard.0[k] = Slot::Done(result);
            changed.notify_all();
        }
    };
    let panicked = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers.max(1)).map(|_| s.spawn(worker)).collect();
        handles.into_iter().filter_map(|h| h.join().err()).next()
    });
    if let Some(panic) = panicked {
        std::panic::resume_unwind(panic);
    }
    let (slots, _) = state.into_inner().expect("no job panicked");
    let mut out = Vec::with_capacity(n);
    let mut first_error = None;
    for slot in slots {
        match slot {
            Slot::Done(Ok(v)) => out.push(v),
            Slot::Done(Err(e)) => {
                first_error.get_or_insert(e);
            }
            // Left waiting after a failure.
            Slot::Waiting(_) | Slot::Running => {}
        }
    }
    match first_error {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// Panics unless every job's needs are other jobs of the list and no cycle holds
/// them back: a caller's mistake, found before anything runs.
fn check_order(needs: &[Vec<usize>]) {
    let n = needs.len();
    let mut done = vec![false; n];
    for _ in 0..n {
        let Some(k) = (0..n).find(|&k| !done[k] && needs[k].iter().all(|&i| i < n && done[i]))
        else {
            panic!("jobs that can never start: {needs:?}");
        };
        done[k] = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::error::RunError;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::Duration;

    #[test]
    fn a_job_starts_once_its_needs_have_finished_and_results_keep_the_list_order() {
        // Job 0 needs 2 and 3; 1 needs nothing. With one worker the order of starts
        // is the first ready job each time: 1, 2, 3, 0.
        let order = Mutex::new(Vec::new());
        let job = |k: usize, needs: Vec<usize>| {
            let order = &order;
            Job::new(needs, move || {
                order.lock().unwrap().push(k);
                Ok(10 * k)
            })
        };
        let jobs = vec![
            job(0, vec![2, 3]),
            job(1, vec![]),
            job(2, vec![]),
            job(3, vec![]),
        ];
        assert_eq!(run_jobs(jobs, 1).unwrap(), vec![0, 10, 20, 30]);
        assert_eq!(*order.lock().unwrap(), vec![1, 2, 3, 0]);
    }

    #[test]
    fn two_workers_run_side_by_side_and_a_waiting_job_takes_the_first_free_one() {
        // Two slow jobs run at once; the job that needs the first starts before the
        // second has finished.
        let running = AtomicUsize::new(0);
        let most = AtomicUsize::new(0);
        let log = Mutex::new(Vec::new());
        let slow = |k: usize, ms: u64, needs: Vec<usize>| {
            let (running, most, log) = (&running, &most, &log);
            Job::new(needs, move || {
                let now = running.fetch_add(1, Ordering::SeqCst) + 1;
                most.fetch_max(now, Ordering::SeqCst);
                log.lock().unwrap().push(format!("start {k}"));
                std::thread::sleep(Duration::from_millis(ms));
                log.lock().unwrap().push(format!("end {k}"));
                running.fetch_sub(1, Ordering::SeqCst);
                Ok(k)
            })
        };
        let jobs = vec![
            slow(0, 20, vec![]),
            slow(1, 300, vec![]),
            slow(2, 20, vec![0]),
        ];
        assert_eq!(run_jobs(jobs, 2).unwrap(), vec![0, 1, 2]);
        assert_eq!(most.load(Ordering::SeqCst), 2);
        let log = log.into_inner().unwrap();
        let at = |s: &str| log.iter().position(|l| l == s).unwrap();
        assert!(
            at("start 2") > at("end 0") && at("start 2") < at("end 1"),
            "{log:?}"
        );
    }

    #[test]
    fn after_a_failure_no_job_starts_and_the_first_failure_is_returned() {
        let started = AtomicUsize::new(0);
        let job = |fail: bool, needs: Vec<usize>| {
            let started = &started;
            Job::new(needs, move || {
                started.fetch_add(1, Ordering::SeqCst);
                if fail {
                    Err(RunError::argument("--x", 1, "fails"))
                } else {
                    Ok(())
                }
            })
        };
        let jobs = vec![job(false, vec![1]), job(true, vec![]), job(false, vec![])];
        let err = run_jobs(jobs, 1).unwrap_err().to_string();
        assert!(err.contains("fails"), "{err}");
        // Job 1 ran and failed; job 0 needed it and job 2 came after: neither ran.
        assert_eq!(started.load(Ordering::SeqCst), 1);
    }

    #[test]
    fn a_job_that_panics_hands_its_panic_on_and_holds_no_one_waiting() {
        let jobs: Vec<Job<'_, ()>> = vec![
            Job::new(vec![], || panic!("the job's own panic")),
            Job::new(vec![0], || Ok(())),
        ];
        let panic = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_jobs(jobs, 2)))
            .unwrap_err();
        let text = panic.downcast_ref::<&str>().copied().unwrap_or_default();
        assert_eq!(text, "the job's own panic");
    }

    #[test]
    #[should_panic(expected = "can never start")]
    fn jobs_that_need_each_other_are_refused_before_anything_runs() {
        let jobs: Vec<Job<'_, ()>> =
            vec![Job::new(vec![1], || Ok(())), Job::new(vec![0], || Ok(()))];
        let _ = run_jobs(jobs, 2);
    }
}
