//! A small work queue over scoped threads.
//!
//! burn's CPU backend computes each operation on one thread, so the parallelism this machine has
//! to offer is between independent pieces of work: prediction batches, or whole (model, scene)
//! jobs of `bench table`. Results are indexed by job, never by which thread ran them, so they do
//! not depend on the thread count.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The machine's available parallelism when `requested` is 0, else `requested`; at least 1 and
/// at most `jobs`.
pub fn worker_count(requested: usize, jobs: usize) -> usize {
    let t = if requested == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        requested
    };
    t.clamp(1, jobs.max(1))
}

/// Runs `f(state, job)` for the jobs in `order` (taken in that order), one thread per element of
/// `states` (each thread owns its state, e.g. its own copy of a model). After the first error no
/// further job is started. Returns, per job index `< jobs`, its result or `None` if it never ran.
pub fn run_queue<S, T, E, F>(
    jobs: usize,
    order: &[usize],
    states: Vec<S>,
    f: F,
) -> Vec<Option<Result<T, E>>>
where
    S: Send,
    T: Send,
    E: Send,
    F: Fn(&mut S, usize) -> Result<T, E> + Sync,
{
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let mut slots: Vec<Option<Result<T, E>>> = (0..jobs).map(|_| None).collect();
    let work = |mut state: S| {
        let mut done = Vec::new();
        while !failed.load(Ordering::Relaxed) {
            let Some(&i) = order.get(next.fetch_add(1, Ordering::Relaxed)) else {
                break;
            };
            let r = f(&mut state, i);
            if r.is_err() {
                failed.store(true, Ordering::Relaxed);
            }
            done.push((i, r));
        }
        done
    };
    let finished: Vec<Vec<(usize, Result<T, E>)>> = if states.len() <= 1 {
        states.into_iter().map(work).collect()
    } else {
        std::thread::scope(|scope| {
            let handles: Vec<_> = states
                .into_iter()
                .map(|s| {
                    let work = &work;
                    scope.spawn(move || work(s))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                .collect()
        })
    };
    for (i, r) in finished.into_iter().flatten() {
        if let Some(slot) = slots.get_mut(i) {
            *slot = Some(r);
        }
    }
    slots
}

/// The results of [`run_queue`] in job order; if a job failed, the first error in job order (a
/// job that never ran, which only happens after a failure, gets `missing(index)` when no error
/// is found).
pub fn into_results<T, E>(
    slots: Vec<Option<Result<T, E>>>,
    missing: impl Fn(usize) -> E,
) -> Result<Vec<T>, E> {
    let mut out = Vec::with_capacity(slots.len());
    let mut never_ran = None;
    for (i, s) in slots.into_iter().enumerate() {
        match s {
            Some(Ok(v)) => out.push(v),
            Some(Err(e)) => return Err(e),
            None => {
                never_ran.get_or_insert(i);
            }
        }
    }
    match never_ran {
        Some(i) => Err(missing(i)),
        None => Ok(out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_are_in_job_order_whatever_the_threads() {
        for threads in [1, 2, 3] {
            let order: Vec<usize> = (0..20).rev().collect();
            let states: Vec<usize> = (0..threads).collect();
            let out = run_queue(20, &order, states, |_, i| Ok::<_, ()>(i * i));
            let got: Vec<usize> = out.into_iter().map(|r| r.unwrap().unwrap()).collect();
            assert_eq!(got, (0..20).map(|i| i * i).collect::<Vec<_>>());
        }
    }

    #[test]
    fn no_job_starts_after_an_error() {
        let order: Vec<usize> = (0..10).collect();
        let out = run_queue(
            10,
            &order,
            vec![()],
            |_, i| if i == 3 { Err(i) } else { Ok(i) },
        );
        assert_eq!(out[3], Some(Err(3)));
        assert!(out[4..].iter().all(Option::is_none));
    }

    #[test]
    fn the_error_is_reported_not_the_jobs_that_never_ran() {
        // Job 5 runs first and fails; jobs 0-4 never run.
        let order: Vec<usize> = (0..10).rev().skip(4).chain(0..4).collect();
        let out = run_queue(
            10,
            &order,
            vec![()],
            |_, i| if i == 5 { Err(i) } else { Ok(i) },
        );
        assert_eq!(into_results(out, |_| 99), Err(5));
        let ok = run_queue(3, &[0, 1, 2], vec![(), ()], |_, i| Ok::<_, usize>(i));
        assert_eq!(into_results(ok, |_| 99), Ok(vec![0, 1, 2]));
    }
}
