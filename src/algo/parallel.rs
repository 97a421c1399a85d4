//! Running two pieces of work at once, on both cores natively and one after the other in wasm
//! (no threads there), and small-tensor work on one thread. Callers make the result independent
//! of the order (each side owns its RNG, or hands a shared one over in a fixed order).

/// `f()` on one thread natively (the first of [`lanes`]' pools), so that the CPU backend's
/// kernels do not split small tensors across cores, which costs more than it saves for the
/// per-step forward passes of a rollout; in wasm simply `f()`.
pub fn one_lane<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    #[cfg(not(target_arch = "wasm32"))]
    {
        match lane_pools() {
            Some([pa, _]) => pa.install(f),
            None => f(),
        }
    }
    #[cfg(target_arch = "wasm32")]
    {
        f()
    }
}

/// The two one-thread pools of [`lanes`], made once (`None` if threads cannot be had).
#[cfg(not(target_arch = "wasm32"))]
fn lane_pools() -> Option<&'static [rayon::ThreadPool; 2]> {
    use std::sync::OnceLock;
    static LANES: OnceLock<Option<[rayon::ThreadPool; 2]>> = OnceLock::new();
    LANES
        .get_or_init(|| {
            let pool = || rayon::ThreadPoolBuilder::new().num_threads(1).build().ok();
            Some([pool()?, pool()?])
        })
        .as_ref()
}

#[cfg(not(target_arch = "wasm32"))]
thread_local! {
    static IN_TURN: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `f()` with every [`lanes`] it calls on this thread run one after the other, as in wasm (the
/// check that the schedule does not change a result).
pub fn in_turn<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let before = IN_TURN.with(|t| t.replace(true));
        let r = f();
        IN_TURN.with(|t| t.set(before));
        r
    }
    #[cfg(target_arch = "wasm32")]
    {
        f()
    }
}

/// `(a(), b())` on two lanes: natively each runs on its own one-thread rayon pool, so the CPU
/// backend's parallel kernels inside it stay on its lane instead of splitting across cores the
/// other lane is using; in wasm `a` runs, then `b`. `b` may wait for something `a` sends
/// (never the other way round).
pub fn lanes<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        match lane_pools().filter(|_| !IN_TURN.with(|t| t.get())) {
            Some([pa, pb]) => std::thread::scope(|s| {
                let b = s.spawn(|| pb.install(b));
                let a = pa.install(a);
                (a, b.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            }),
            // in turn, `a` first (asked for, or no threads to be had)
            None => (a(), b()),
        }
    }
    #[cfg(target_arch = "wasm32")]
    {
        (a(), b())
    }
}

/// A hand-over between the two [`lanes`]: the first lane gives a value part-way through its
/// work, the second takes it when it needs it (natively it waits for it; in wasm, where the first
/// lane has run to its end before the second starts, it is there). One value, once.
pub fn hand_over<T: Send>() -> (Giver<T>, Taker<T>) {
    let (tx, rx) = std::sync::mpsc::sync_channel(1);
    (Giver(tx), Taker(rx))
}

/// The first lane's end of a [`hand_over`].
pub struct Giver<T>(std::sync::mpsc::SyncSender<Option<T>>);

impl<T> Giver<T> {
    /// Give `v` (`None`: nothing to give, the taker goes without).
    pub fn give(self, v: Option<T>) {
        // the taker may be gone (its lane failed); then nobody needs the value
        let _ = self.0.send(v);
    }
}

/// The second lane's end of a [`hand_over`].
pub struct Taker<T>(std::sync::mpsc::Receiver<Option<T>>);

impl<T> Taker<T> {
    /// What the giver gave; `None` if it gave nothing or dropped its end without giving.
    pub fn take(self) -> Option<T> {
        self.0.recv().ok().flatten()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_second_lane_may_wait_for_the_first() {
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        let (a, b) = lanes(
            move || {
                tx.send(41).unwrap();
                1
            },
            move || rx.recv().unwrap() + 1,
        );
        assert_eq!((a, b), (1, 42));
    }

    #[test]
    fn lanes_called_from_several_threads_at_once_all_finish() {
        // the two pools are shared; a second lane waiting for its first must not hold up
        // anyone else's first lane
        let results: Vec<(u64, u64)> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..6u64)
                .map(|i| {
                    s.spawn(move || {
                        let (tx, rx) = std::sync::mpsc::sync_channel(1);
                        lanes(
                            move || {
                                std::thread::sleep(std::time::Duration::from_millis(5));
                                let inner = one_lane(|| i * 10);
                                tx.send(inner).unwrap();
                                i
                            },
                            move || rx.recv().unwrap() + 1,
                        )
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (i, r) in results.into_iter().enumerate() {
            assert_eq!(r, (i as u64, i as u64 * 10 + 1));
        }
    }

    #[test]
    fn in_turn_runs_the_first_lane_first_on_the_callers_thread() {
        let caller = std::thread::current().id();
        let (a, b) = in_turn(|| {
            lanes(
                || std::thread::current().id(),
                || std::thread::current().id(),
            )
        });
        assert_eq!((a, b), (caller, caller));
        let (a, _) = lanes(|| std::thread::current().id(), || ());
        assert_ne!(a, caller, "without in_turn the first lane runs on its pool");
    }
}
