//! The order in which [`super::NeighbourGrid::for_each_pair`] visits the cell columns (and
//! the lanes' driver, `lanes.rs`, its groups of cluster strips): each column as soon as the
//! columns it conflicts with, of the earlier rounds, are done.
//!
//! A column's task writes the sums of the slots in its own column and the two beside it, so
//! two tasks conflict when their columns are at most two apart. The columns are ranked in
//! three rounds (column index mod 3); of two conflicting columns the one of the earlier
//! round goes first. Waiting for a whole round before starting the next would idle a thread
//! at each of the three barriers per pass (13 equal columns per round on 2 threads: 7
//! against 6); here a column waits only for its own earlier-round conflicts, a countdown per
//! column. Every sum entry still receives its terms from the same tasks in the same order
//! (the columns within one column of it conflict pairwise, so their order is fixed by
//! rank), so the results do not depend on the thread count or on timing.
//!
//! The ready columns go to a fixed array, filled as the countdowns reach zero and drained
//! by one parallel loop of workers: nothing is allocated per pass.

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicUsize, Ordering};

/// No column in this slot of the ready array yet.
const EMPTY: u32 = u32::MAX;

/// Countdowns and the ready array for the `nx` cell columns of a grid.
#[derive(Debug)]
pub(super) struct ColumnSchedule {
    /// Per column: how many conflicting columns of earlier rounds there are.
    waits_for: Vec<u32>,
    /// Per column: how many of those are not done yet in the running pass.
    remaining: Vec<AtomicU32>,
    /// The columns in the order they became ready; `EMPTY` where none has been put yet.
    ready: Vec<AtomicU32>,
    /// Slots of `ready` given out to the columns that became ready.
    filled: AtomicUsize,
    /// Slots of `ready` claimed by the workers.
    claimed: AtomicUsize,
    /// A column task panicked: the columns waiting for it will never be ready, so the other
    /// workers stop waiting and the panic reaches the caller instead of a hang.
    abandoned: AtomicBool,
}

impl ColumnSchedule {
    /// The schedule for `nx` columns.
    pub(super) fn new(nx: usize) -> Self {
        let mut schedule = Self {
            waits_for: Vec::new(),
            remaining: Vec::new(),
            ready: Vec::new(),
            filled: AtomicUsize::new(0),
            claimed: AtomicUsize::new(0),
            abandoned: AtomicBool::new(false),
        };
        schedule.resize(nx);
        schedule
    }

    /// Makes this the schedule for `nx` columns, in the capacity it has where that holds
    /// them (a widened skin has fewer columns: changing the skin back and forth allocates
    /// nothing).
    pub(super) fn resize(&mut self, nx: usize) {
        self.waits_for.clear();
        self.waits_for
            .extend((0..nx).map(|c| conflicts(c, nx).filter(|&d| d % 3 < c % 3).count() as u32));
        self.remaining.resize_with(nx, || AtomicU32::new(0));
        self.ready.resize_with(nx, || AtomicU32::new(EMPTY));
    }

    /// Number of columns.
    pub(super) fn columns(&self) -> usize {
        self.waits_for.len()
    }

    /// Runs `column(c)` once for every column, each after its earlier-round conflicts, on
    /// as many rayon workers as the pool has threads (`&mut self`: one pass at a time).
    pub(super) fn run(&mut self, column: impl Fn(usize) + Sync) {
        use rayon::prelude::*;
        let nx = self.waits_for.len();
        for (remaining, &n) in self.remaining.iter_mut().zip(&self.waits_for) {
            *remaining.get_mut() = n;
        }
        for slot in &mut self.ready {
            *slot.get_mut() = EMPTY;
        }
        *self.claimed.get_mut() = 0;
        *self.filled.get_mut() = 0;
        *self.abandoned.get_mut() = false;
        for c in 0..nx {
            if self.waits_for[c] == 0 {
                let k = self.filled.get_mut();
                *self.ready[*k].get_mut() = c as u32;
                *k += 1;
            }
        }
        let this = &*self;
        let workers = rayon::current_num_threads().min(nx);
        (0..workers)
            .into_par_iter()
            .for_each(|_| this.work(nx, &column));
    }

    /// One worker: claims the next slot of the ready array, waits until a column is put in
    /// it, runs it, and releases the columns waiting for it, until all columns are claimed.
    ///
    /// The wait always ends: the slots are claimed in order, and while some column is not
    /// done, one whose conflicts are all done has been put in the array (its last conflict
    /// put it there on finishing). A worker that runs alone does every column in turn.
    fn work(&self, nx: usize, column: &impl Fn(usize)) {
        loop {
            let k = self.claimed.fetch_add(1, Ordering::Relaxed);
            if k >= nx {
                return;
            }
            let Some(c) = self.wait_for_slot(k) else {
                return;
            };
            let unwinding = AbandonOnUnwind(&self.abandoned);
            run_column(column, c);
            std::mem::forget(unwinding);
            for d in conflicts(c, nx).filter(|&d| d % 3 > c % 3) {
                // AcqRel: the last one down sees every earlier conflict's writes, and
                // passes them on through the ready slot.
                if self.remaining[d].fetch_sub(1, Ordering::AcqRel) == 1 {
                    let slot = self.filled.fetch_add(1, Ordering::Relaxed);
                    self.ready[slot].store(d as u32, Ordering::Release);
                }
            }
        }
    }

    /// The column in ready slot `k`, once one is put there; `None` if a column task
    /// panicked.
    fn wait_for_slot(&self, k: usize) -> Option<usize> {
        let mut spins = 0u32;
        loop {
            let c = self.ready[k].load(Ordering::Acquire);
            if c != EMPTY {
                return Some(c as usize);
            }
            if self.abandoned.load(Ordering::Relaxed) {
                return None;
            }
            spins += 1;
            if spins < 64 {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    }
}

/// Runs one column task, compiled as a function of its own: inlined into the worker loop,
/// beside its atomics, the pair loop ran slower (docs/notes/performance-journal.md).
#[inline(never)]
fn run_column(column: &impl Fn(usize), c: usize) {
    column(c)
}

/// Marks the pass abandoned when dropped, i.e. when the column task it guards unwinds
/// (it is forgotten when the task returns).
struct AbandonOnUnwind<'a>(&'a AtomicBool);

impl Drop for AbandonOnUnwind<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// The columns other than `c` within two columns of it (those whose tasks touch a sum
/// entry that c's task touches), in a grid of `nx` columns.
fn conflicts(c: usize, nx: usize) -> impl Iterator<Item = usize> {
    (c.saturating_sub(2)..(c + 3).min(nx)).filter(move |&d| d != c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    /// Runs a schedule on `threads` threads and returns the columns in the order they ran.
    fn order(nx: usize, threads: usize) -> Vec<usize> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut schedule = ColumnSchedule::new(nx);
        let ran = Mutex::new(Vec::new());
        pool.install(|| schedule.run(|c| ran.lock().unwrap().push(c)));
        ran.into_inner().unwrap()
    }

    #[test]
    fn every_column_runs_once_and_after_its_earlier_round_conflicts() {
        for nx in [1, 2, 3, 4, 5, 13, 40] {
            for threads in [1, 2, 3, 7] {
                for _ in 0..20 {
                    let ran = order(nx, threads);
                    let mut sorted = ran.clone();
                    sorted.sort_unstable();
                    assert_eq!(sorted, (0..nx).collect::<Vec<_>>(), "nx {nx}");
                    let at = |c: usize| ran.iter().position(|&x| x == c).unwrap();
                    for c in 0..nx {
                        for d in conflicts(c, nx).filter(|&d| d % 3 < c % 3) {
                            assert!(at(d) < at(c), "nx {nx}: column {d} before {c}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_panicking_column_reaches_the_caller_instead_of_hanging() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let mut schedule = ColumnSchedule::new(40);
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| schedule.run(|c| assert_ne!(c, 0, "column 0 fails")))
        }));
        assert!(outcome.is_err());
        // The schedule is reset by the next pass.
        let ran = AtomicUsize::new(0);
        pool.install(|| {
            schedule.run(|_| {
                ran.fetch_add(1, Ordering::Relaxed);
            })
        });
        assert_eq!(ran.into_inner(), 40);
    }

    #[test]
    fn conflicting_columns_never_run_at_once() {
        let nx = 40;
        let busy: Vec<AtomicBool> = (0..nx).map(|_| AtomicBool::new(false)).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        let mut schedule = ColumnSchedule::new(nx);
        for _ in 0..50 {
            pool.install(|| {
                schedule.run(|c| {
                    busy[c].store(true, Ordering::SeqCst);
                    for d in conflicts(c, nx) {
                        assert!(!busy[d].load(Ordering::SeqCst), "{c} beside {d}");
                    }
                    std::thread::yield_now();
                    busy[c].store(false, Ordering::SeqCst);
                })
            });
        }
    }
}
