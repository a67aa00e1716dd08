//! Data-parallel helpers over the machine's cores with scoped threads, one kinematics
//! workspace per thread (the model is shared read-only).

use kinematics::{KinState, Robot};

/// Below this many items the work is done on the calling thread (spawning costs more).
pub const MIN_PARALLEL_ITEMS: usize = 16;

/// Worker threads used: the machine's cores, at most 8.
pub fn thread_count() -> usize {
    std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, 8)
}

/// Splits `items` into one contiguous chunk per core, runs `f` on each with its own
/// workspace, and returns the results in chunk order.
pub fn map_chunks<T: Sync, R: Send>(
    items: &[T],
    f: impl Fn(&[T], &mut KinState) -> R + Sync,
    robot: &Robot,
) -> Vec<R> {
    map_chunks_of(items, MIN_PARALLEL_ITEMS, f, robot)
}

/// [`map_chunks`] for items heavy enough (a whole pass of IK probes) to be spread over the
/// cores from two on.
pub fn map_heavy_chunks<T: Sync, R: Send>(
    items: &[T],
    f: impl Fn(&[T], &mut KinState) -> R + Sync,
    robot: &Robot,
) -> Vec<R> {
    map_chunks_of(items, 2, f, robot)
}

fn map_chunks_of<T: Sync, R: Send>(
    items: &[T],
    min_items: usize,
    f: impl Fn(&[T], &mut KinState) -> R + Sync,
    robot: &Robot,
) -> Vec<R> {
    let threads = thread_count();
    let size = items.len().div_ceil(threads).max(1);
    if threads == 1 || items.len() < min_items {
        return vec![f(items, &mut KinState::new(robot))];
    }
    std::thread::scope(|scope| {
        let handles: Vec<_> = items
            .chunks(size)
            .map(|chunk| {
                let f = &f;
                scope.spawn(move || f(chunk, &mut KinState::new(robot)))
            })
            .collect();
        handles
            .into_iter()
            // A worker's panic (a bug) carries on in the caller with its own message.
            .map(|h| {
                h.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            })
            .collect()
    })
}
