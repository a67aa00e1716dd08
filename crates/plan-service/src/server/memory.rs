//! Giving freed memory back to the system: glibc's allocator keeps what the plans freed
//! unless told otherwise.

/// Makes glibc give freed memory back to the system, for a process that does nothing but
/// serve (`planner-cli serve` calls it; [`serve`](super::serve) does not, as it changes the whole
/// process's allocator). By default glibc raises its mmap and trim thresholds after every
/// large free (up to 32 / 64 MB) and keeps what lies below them in each thread's arena; with
/// the planner's helper threads on several arenas a server that planned a hundred wall plans
/// kept ~30 MB more than it started with (measured here, with the `malloc_trim` of
/// `give_back_freed_memory`; ~60 MB without). Fixed thresholds: blocks over 1 MiB are mapped
/// and unmapped on their own, an arena's free top beyond 1 MiB is returned. The price: big
/// allocations are fresh pages every time (an in-process client copying a 4 MB reply out
/// pays ~1 ms more).
pub fn tune_allocator() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes allocator parameters; these are valid values.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 20);
    }
}

/// Returns the free pages of every arena to the system. glibc keeps freed memory in its
/// arenas; without this a server that planned a hundred wall plans kept ~40 MB more than it
/// started with (measured here, even with [`tune_allocator`]). It locks each arena while it
/// trims it, so a thread allocating meanwhile waits (the main thread's way to a cached reply
/// allocates nothing).
pub(super) fn give_back_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim has no preconditions; it only releases free heap pages.
    unsafe {
        libc::malloc_trim(0);
    }
}
