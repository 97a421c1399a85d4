//! Running two independent pieces of work at once: on both cores natively (rayon's pool, which
//! the CPU backend's matrix products share), one after the other in wasm, which has no threads
//! here. Callers make the result independent of the order (each side owns its RNG).

/// `(a(), b())`, natively in parallel.
pub fn join<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        rayon::join(a, b)
    }
    #[cfg(target_arch = "wasm32")]
    {
        (a(), b())
    }
}
