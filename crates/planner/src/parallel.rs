//! Data-parallel helpers over the machine's cores on the shared thread pool (rayon), one
//! workspace per task (a copy of the one given: the model itself is shared read-only).

use rayon::prelude::*;

/// Below this many items the work is done on the calling thread (spawning costs more).
const MIN_PARALLEL_ITEMS: usize = 16;

/// Threads of the shared pool (the machine's cores unless `RAYON_NUM_THREADS` says
/// otherwise), used at most 8 at a time.
pub(crate) fn thread_count() -> usize {
    rayon::current_num_threads().clamp(1, 8)
}

/// Splits `items` into one contiguous chunk per core, runs `f` on each with its own copy of
/// the workspace `ws`, and returns the results in chunk order.
pub fn map_chunks<T: Sync, R: Send, W: Clone + Send + Sync>(
    items: &[T],
    f: impl Fn(&[T], &mut W) -> R + Sync,
    ws: &W,
) -> Vec<R> {
    map_chunks_of(items, MIN_PARALLEL_ITEMS, f, ws)
}

/// [`map_chunks`] for items heavy enough (a whole pass of IK probes) to be spread over the
/// cores from two on.
pub(crate) fn map_heavy_chunks<T: Sync, R: Send, W: Clone + Send + Sync>(
    items: &[T],
    f: impl Fn(&[T], &mut W) -> R + Sync,
    ws: &W,
) -> Vec<R> {
    map_chunks_of(items, 2, f, ws)
}

fn map_chunks_of<T: Sync, R: Send, W: Clone + Send + Sync>(
    items: &[T],
    min_items: usize,
    f: impl Fn(&[T], &mut W) -> R + Sync,
    ws: &W,
) -> Vec<R> {
    let threads = thread_count();
    let size = items.len().div_ceil(threads).max(1);
    if threads == 1 || items.len() < min_items {
        return vec![f(items, &mut ws.clone())];
    }
    // One chunk per core on the shared pool; `collect` keeps chunk order, so the result does
    // not depend on which thread ran what.
    items
        .par_chunks(size)
        .map_init(|| ws.clone(), |ws, chunk| f(chunk, ws))
        .collect()
}
