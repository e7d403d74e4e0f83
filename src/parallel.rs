//! Two pieces of the solver's work at once, where the machine has a spare core: [`join`] runs
//! its second closure on a helper thread while the caller runs the first.
//!
//! The pieces are short (a trial point of a compass search, half the columns of a
//! finite-difference Jacobian: 10-100 us), and they come between stretches of work that cannot
//! be split. A thread that sleeps between them is too slow to wake: on the 2-core machine these
//! benchmarks run on a wake-up through the kernel takes about 75 us, and `rayon::join` made the
//! slider box's slowest solves slower, not faster (session 34, and again here: pairs of 40 us
//! pieces with 40 us of other work between them took 146 us instead of 120). So the helper
//! spins for [`SPIN`] after each piece before it parks, and a caller that finds it still parked,
//! or busy with another thread's piece, runs both pieces itself: [`join`] is never slower than
//! running them in turn by more than the cost of posting the piece.
//!
//! [`share`] deals out a list of such pieces (a compass step's trial points, a Jacobian's
//! columns) to both threads, each taking the next as it finishes one, and gives up the pieces
//! after the first whose result settles the matter: pieces of uneven length no longer leave
//! one thread waiting for the other's (with pairs of [`join`], the caller of the slider box's
//! slowest solves spent about a tenth of its time waiting so; measured in session 36).
//!
//! [`speculate`] is the same for work the caller may not need (the cold starts' friction
//! continuation, used only where another start fails): where no helper takes it, it is not run
//! at all, and the caller runs it afterwards if it turns out to need it.
//!
//! There is no helper in wasm (a page has one thread), on a machine with one core, or on the
//! threads of a rayon pool (the batch solver already keeps every core busy). The results are the
//! same either way: [`join`], [`share`] and [`speculate`] only change where the closures run.

/// How long the helper spins for new work after a piece before it parks. Consecutive solves
/// (the bench, a sweep, the CLI) keep it awake; after the last one it uses a core for this long.
#[cfg(not(target_arch = "wasm32"))]
const SPIN: std::time::Duration = std::time::Duration::from_millis(2);

/// `(a(), b())`, with `b` run on the helper thread when one is free (see the module doc). A
/// panic in either closure is resumed in the caller once both have finished.
pub(crate) fn join<A, B, RA, RB>(a: A, b: B) -> (RA, RB)
where
    A: FnOnce() -> RA,
    B: FnOnce() -> RB + Send,
    RB: Send,
{
    #[cfg(not(target_arch = "wasm32"))]
    {
        let (ra, rb) = helper::both(a, b, true);
        match rb {
            Some(rb) => (ra, rb),
            None => unreachable!("`both` runs `b` when it must"),
        }
    }
    #[cfg(target_arch = "wasm32")]
    {
        (a(), b())
    }
}

/// `(a(), b())` where the helper takes `b`, else `(a(), None)`: for work the caller may not
/// need (`b` is dropped unrun where no helper took it; the caller runs it itself if it turns
/// out to need it). `b` should stop early once `a`'s result makes it useless: the caller waits
/// for a `b` the helper took.
pub(crate) fn speculate<A, B, RA, RB>(a: A, b: B) -> (RA, Option<RB>)
where
    A: FnOnce() -> RA,
    B: FnOnce() -> RB + Send,
    RB: Send,
{
    #[cfg(not(target_arch = "wasm32"))]
    {
        helper::both(a, b, false)
    }
    #[cfg(target_arch = "wasm32")]
    {
        drop(b);
        (a(), None)
    }
}

/// Items `0..n` shared out between the caller, which runs `mine`, and the helper, which runs
/// `theirs`, each taking the next item as it finishes one (pieces of uneven length keep both
/// busy, where [`join`]'s pairs leave one waiting for the other): the results by item. Once an
/// item's result is `enough`, no later item is started, and those under way are told to give
/// up (the `cancelled` probe each gets turns true) and are dropped. `None` for each item not
/// run or dropped (the caller runs those itself where it needs them); every item before the
/// first that is `enough` has its result. Where no helper takes its share, the caller runs the
/// items in turn up to the first that is `enough`.
#[inline]
pub(crate) fn share<R: Send>(
    n: usize,
    mine: &mut dyn FnMut(usize, &dyn Fn() -> bool) -> R,
    theirs: &mut (dyn FnMut(usize, &dyn Fn() -> bool) -> R + Send),
    enough: &(dyn Fn(&R) -> bool + Sync),
) -> Vec<Option<R>> {
    #[cfg(target_arch = "wasm32")]
    {
        // (one thread: `theirs` is never called, and the build keeps no copy of it)
        let _ = theirs;
        let mut out: Vec<Option<R>> = (0..n).map(|_| None).collect();
        for (i, slot) in out.iter_mut().enumerate() {
            let r = mine(i, &|| false);
            let last = enough(&r);
            *slot = Some(r);
            if last {
                break;
            }
        }
        out
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        shared(n, mine, theirs, enough)
    }
}

/// [`share`] with the helper.
#[cfg(not(target_arch = "wasm32"))]
fn shared<R: Send>(
    n: usize,
    mine: &mut dyn FnMut(usize, &dyn Fn() -> bool) -> R,
    theirs: &mut (dyn FnMut(usize, &dyn Fn() -> bool) -> R + Send),
    enough: &(dyn Fn(&R) -> bool + Sync),
) -> Vec<Option<R>> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    // the first item found `enough` so far (items after it are not needed)
    let first = AtomicUsize::new(usize::MAX);
    let work = |f: &mut dyn FnMut(usize, &dyn Fn() -> bool) -> R| {
        let mut done = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= n || i > first.load(Ordering::Relaxed) {
                return done;
            }
            let cancelled = || first.load(Ordering::Relaxed) < i;
            let r = f(i, &cancelled);
            if cancelled() {
                continue;
            }
            if enough(&r) {
                first.fetch_min(i, Ordering::Relaxed);
            }
            done.push((i, r));
        }
    };
    let (a, b) = join(|| work(mine), || work(theirs));
    let mut out: Vec<Option<R>> = (0..n).map(|_| None).collect();
    for (i, r) in a.into_iter().chain(b) {
        out[i] = Some(r);
    }
    out
}

#[cfg(not(target_arch = "wasm32"))]
mod helper {
    use super::SPIN;
    use std::cell::UnsafeCell;
    use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
    use std::sync::atomic::{AtomicU8, Ordering};
    use std::sync::OnceLock;
    use std::thread::{self, Thread};
    use std::time::Instant;

    // The states of the one job slot. A caller moves it EMPTY -> CLAIMED (it owns the slot),
    // writes the job, then -> POSTED; the helper takes it POSTED -> TAKEN and ends it -> DONE; or
    // the caller takes it back POSTED -> CLAIMED and runs the job itself. The caller sets EMPTY.
    const EMPTY: u8 = 0;
    const CLAIMED: u8 = 1;
    const POSTED: u8 = 2;
    const TAKEN: u8 = 3;
    const DONE: u8 = 4;

    /// A job on the caller's stack, type-erased: `run(data)` runs it once.
    #[derive(Clone, Copy)]
    struct JobRef {
        data: *const (),
        run: unsafe fn(*const ()),
    }

    struct Slot {
        state: AtomicU8,
        job: UnsafeCell<Option<JobRef>>,
        helper: OnceLock<Option<Thread>>,
    }

    // SAFETY: `job` is written only by the thread that moved `state` to CLAIMED, and read by the
    // helper only after it moved `state` from POSTED to TAKEN (acquire, after the caller's
    // release store of POSTED); the job it points to outlives that use because the caller does
    // not return before the state is DONE or it took the job back.
    unsafe impl Sync for Slot {}
    unsafe impl Send for JobRef {}

    static SLOT: Slot = Slot { state: AtomicU8::new(EMPTY), job: UnsafeCell::new(None), helper: OnceLock::new() };

    /// The closure and its result, on the caller's stack.
    struct StackJob<F, R> {
        f: UnsafeCell<Option<F>>,
        result: UnsafeCell<Option<thread::Result<R>>>,
    }

    impl<F: FnOnce() -> R, R> StackJob<F, R> {
        /// SAFETY: `data` points to a live `StackJob<F, R>` that no other thread touches until
        /// this returns.
        unsafe fn run(data: *const ()) {
            let job = unsafe { &*(data as *const Self) };
            if let Some(f) = unsafe { (*job.f.get()).take() } {
                let r = catch_unwind(AssertUnwindSafe(f));
                unsafe { *job.result.get() = Some(r) };
            }
        }
    }

    /// The helper thread, started on first use; `None` with one core or where it cannot start.
    fn helper() -> Option<&'static Thread> {
        SLOT.helper
            .get_or_init(|| {
                if thread::available_parallelism().map_or(true, |n| n.get() < 2) {
                    return None;
                }
                thread::Builder::new().name("frictopt-helper".into()).spawn(serve).ok().map(|h| h.thread().clone())
            })
            .as_ref()
    }

    /// The helper's loop: take posted jobs, spinning for [`SPIN`] after each, then park.
    fn serve() {
        loop {
            let mut idle = Instant::now();
            let mut spins: u32 = 0;
            loop {
                if SLOT.state.load(Ordering::Acquire) == POSTED && SLOT.state.compare_exchange(POSTED, TAKEN, Ordering::Acquire, Ordering::Relaxed).is_ok() {
                    // SAFETY: see `Slot`: the job was written before POSTED and lives until DONE.
                    if let Some(job) = unsafe { *SLOT.job.get() } {
                        unsafe { (job.run)(job.data) };
                    }
                    SLOT.state.store(DONE, Ordering::Release);
                    idle = Instant::now();
                    continue;
                }
                spins = spins.wrapping_add(1);
                if spins % 256 == 0 && idle.elapsed() > SPIN {
                    break;
                }
                std::hint::spin_loop();
            }
            // (a job posted from here on unparks this thread: `unpark` before `park` makes
            // `park` return at once)
            thread::park();
        }
    }

    /// `a()`, and `b()` on the helper if it takes it; where it does not (none free, or not
    /// in time), `b()` here with `must`, else not at all.
    pub(super) fn both<A, B, RA, RB>(a: A, b: B, must: bool) -> (RA, Option<RB>)
    where
        A: FnOnce() -> RA,
        B: FnOnce() -> RB + Send,
        RB: Send,
    {
        let alone = |a: A, b: B| (a(), must.then(b));
        // A rayon worker (the batch) keeps its core busy itself; a job of the helper's own (a
        // nested join) and a slot in use by another thread run here.
        let thread = match helper() {
            Some(t) if rayon::current_thread_index().is_none() && thread::current().id() != t.id() => t,
            _ => return alone(a, b),
        };
        if SLOT.state.compare_exchange(EMPTY, CLAIMED, Ordering::Acquire, Ordering::Relaxed).is_err() {
            return alone(a, b);
        }
        let job = StackJob { f: UnsafeCell::new(Some(b)), result: UnsafeCell::new(None) };
        // SAFETY: this thread owns the slot (CLAIMED); `job` outlives every use (below).
        unsafe { *SLOT.job.get() = Some(JobRef { data: &job as *const StackJob<B, RB> as *const (), run: StackJob::<B, RB>::run }) };
        SLOT.state.store(POSTED, Ordering::Release);
        thread.unpark();
        let ra = catch_unwind(AssertUnwindSafe(a));
        let rb = if SLOT.state.compare_exchange(POSTED, CLAIMED, Ordering::Acquire, Ordering::Acquire).is_ok() {
            // Not taken yet (the helper was parked or slow to look): run it here, if it must.
            unsafe { *SLOT.job.get() = None };
            SLOT.state.store(EMPTY, Ordering::Release);
            match job.f.into_inner() {
                Some(f) if must => catch_unwind(AssertUnwindSafe(|| Some(f()))),
                Some(_) => Ok(None),
                None => unreachable!("a job taken back is not run"),
            }
        } else {
            while SLOT.state.load(Ordering::Acquire) != DONE {
                std::hint::spin_loop();
            }
            unsafe { *SLOT.job.get() = None };
            let r = job.result.into_inner();
            SLOT.state.store(EMPTY, Ordering::Release);
            match r {
                Some(r) => r.map(Some),
                None => unreachable!("the helper ran the job"),
            }
        };
        match (ra, rb) {
            (Ok(ra), Ok(rb)) => (ra, rb),
            (Err(p), _) | (_, Err(p)) => resume_unwind(p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::join;

    #[test]
    fn join_returns_both_results_in_order_from_any_thread() {
        let data: Vec<u64> = (0..1000).collect();
        let handles: Vec<_> = (0..3)
            .map(|k| {
                let data = data.clone();
                std::thread::spawn(move || {
                    for i in 0..2000u64 {
                        let (a, b) = join(|| data.iter().map(|x| x * (i + k)).sum::<u64>(), || data.iter().map(|x| x + i + k).sum::<u64>());
                        assert_eq!(a, 499_500 * (i + k));
                        assert_eq!(b, 499_500 + 1000 * (i + k));
                    }
                })
            })
            .collect();
        for h in handles {
            h.join().unwrap();
        }
    }

    #[test]
    fn speculate_gives_the_second_result_only_where_it_ran() {
        for i in 0..2000u64 {
            let (a, b) = super::speculate(|| i * 3, || i * 5);
            assert_eq!(a, i * 3);
            assert!(b.map_or(true, |b| b == i * 5));
        }
    }

    #[test]
    fn share_gives_every_result_before_the_first_that_is_enough() {
        // Items of uneven length (item i spins i % 7 thousand times), `enough` at the items
        // listed: every result up to the first such item is there and right, whichever thread
        // ran it; later ones are there only where they ran to the end, and are right too. (Where
        // another test holds the helper, the caller runs them all: the same outcome.)
        let work = |i: usize| -> usize {
            let mut x = i;
            for _ in 0..(i % 7) * 1000 {
                x = std::hint::black_box(x.wrapping_mul(31).wrapping_add(7));
            }
            std::hint::black_box(x);
            i * i
        };
        for round in 0..300 {
            let stop = [None, Some(0), Some(5), Some(17), Some(39)][round % 5];
            let out = super::share(40, &mut |i, _| work(i), &mut |i, _| work(i), &|r| stop.is_some_and(|s| *r == s * s));
            assert_eq!(out.len(), 40);
            for (i, r) in out.iter().enumerate() {
                match r {
                    Some(r) => assert_eq!(*r, i * i),
                    None => assert!(stop.is_some_and(|s| i > s), "item {i} missing, first enough {stop:?}"),
                }
            }
        }
    }

    #[test]
    fn a_nested_join_runs_and_a_panic_reaches_the_caller() {
        let (a, (b, c)) = join(|| 1, || join(|| 2, || 3));
        assert_eq!((a, b, c), (1, 2, 3));
        let caught = std::panic::catch_unwind(|| join(|| 1, || -> i32 { panic!("in the second closure") }));
        assert!(caught.is_err());
        // the slot is free again afterwards
        assert_eq!(join(|| 4, || 5), (4, 5));
    }
}
