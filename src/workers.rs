//! The rayon pool's workers kept awake through a step.
//!
//! A step runs many parallel regions (four pair passes, and the short loops over the
//! particles beside them) with sequential work between them. A rayon worker that finds no job
//! spins briefly and then sleeps; the next region must wake it (a futex wake) and, at its
//! end, the thread that waits for the other's half may have gone to sleep too: stamped
//! inside the pair passes, that hand-off was a measurable share of a Case 1 step on two
//! threads.
//!
//! [`with_workers_awake`] runs the step beside one job per other worker that, until the step
//! is done, executes whatever jobs the step's regions offer and, between them, yields its
//! core to the operating system (`sched_yield`, back at once when nothing else wants the
//! core), so no region waits for a wake-up. Yielding, not spinning: with a second process
//! on the same cores, spinning keepers took the cores its threads needed, and two Case 1
//! benches side by side ran twice as long as without keepers. Alone, a keeper's core is
//! busy for the whole step, at about the CPU time rayon's own idle spinning and futex calls
//! cost before; between steps (output, checkpoints) the workers sleep as before. Nothing
//! changes in what is computed (docs/notes/performance-journal.md, "Workers kept awake
//! through the step", has the measurements).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Steps running now, in this process.
static STEPPING: AtomicUsize = AtomicUsize::new(0);

/// Runs `step` on the calling thread while the other workers of its rayon pool, if it runs
/// in one with more than one thread, stay awake taking the jobs it offers. Outside a pool,
/// on one thread, or while another step runs (several simulations stepped at once), it just
/// runs `step`.
///
/// No allocation: the keeper jobs are `rayon::join`'s, on the stack. No deadlock: a keeper
/// that ends up on the calling thread itself (no other worker took it before the calling
/// thread came to wait for it) returns at once; a keeper is the oldest job of the step on
/// the calling thread's queue, so a worker that takes it holds no other job of the step
/// beneath it; and every keeper stops when the step ends, also when it unwinds. A keeper
/// also stops as soon as a second step starts anywhere: a thread that runs another
/// simulation's step and takes the keeper while it waits for a job is not held up.
pub fn with_workers_awake<R: Send>(step: impl FnOnce() -> R + Send) -> R {
    let alone = STEPPING.fetch_add(1, Ordering::AcqRel) == 0;
    let _stepping = Leave;
    match rayon::current_thread_index() {
        Some(caller) if alone && rayon::current_num_threads() > 1 => {
            keep_awake(caller, rayon::current_num_threads() - 1, step)
        }
        _ => step(),
    }
}

/// Runs `step` beside `keepers` keeper jobs (one per other worker, by recursion).
fn keep_awake<R: Send>(caller: usize, keepers: usize, step: impl FnOnce() -> R + Send) -> R {
    if keepers == 0 {
        return step();
    }
    let done = AtomicBool::new(false);
    let (result, ()) = rayon::join(
        || {
            let _done = SetOnDrop(&done);
            keep_awake(caller, keepers - 1, step)
        },
        || {
            if rayon::current_thread_index() == Some(caller) {
                return;
            }
            while !done.load(Ordering::Acquire) && STEPPING.load(Ordering::Relaxed) == 1 {
                if rayon::yield_now() != Some(rayon::Yield::Executed) {
                    std::thread::yield_now();
                }
            }
        },
    );
    result
}

/// Counts a step out of [`STEPPING`] when dropped: when it returns or unwinds.
struct Leave;

impl Drop for Leave {
    fn drop(&mut self) {
        STEPPING.fetch_sub(1, Ordering::AcqRel);
    }
}

/// Sets the flag when dropped: when the step returns or unwinds.
struct SetOnDrop<'a>(&'a AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    }

    #[test]
    fn the_step_runs_once_with_its_parallel_work_and_returns_its_result() {
        for threads in [1, 2, 3, 5] {
            let sum = pool(threads).install(|| {
                with_workers_awake(|| {
                    (0..10_000u32)
                        .into_par_iter()
                        .with_min_len(64)
                        .map(|k| u64::from(k) * u64::from(k))
                        .sum::<u64>()
                })
            });
            assert_eq!(sum, (0..10_000u64).map(|k| k * k).sum::<u64>(), "{threads}");
        }
        // Outside a pool it just runs.
        assert_eq!(with_workers_awake(|| 7), 7);
    }

    #[test]
    fn several_steps_at_once_on_one_pool_all_finish() {
        let total = pool(3).install(|| {
            (0..8u64)
                .into_par_iter()
                .map(|s| {
                    (0..20)
                        .map(|_| {
                            with_workers_awake(|| {
                                (0..2_000u32)
                                    .into_par_iter()
                                    .with_min_len(16)
                                    .map(|k| u64::from(k) + s)
                                    .sum::<u64>()
                            })
                        })
                        .sum::<u64>()
                })
                .sum::<u64>()
        });
        let one = |s: u64| 20 * (0..2_000u64).map(|k| k + s).sum::<u64>();
        assert_eq!(total, (0..8).map(one).sum::<u64>());
    }

    #[test]
    fn a_panicking_step_reaches_the_caller_instead_of_hanging() {
        let pool = pool(3);
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| with_workers_awake(|| panic!("the step fails")))
        }));
        assert!(outcome.is_err());
        assert_eq!(pool.install(|| with_workers_awake(|| 1)), 1);
    }
}
