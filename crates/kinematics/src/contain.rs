//! Containing panics of third-party parsers: malformed input must give an error, and a
//! dependency that panics on it (RustyXML, under urdf-rs, does on some namespaced XML) must
//! not take the process down or print a backtrace.

use std::cell::Cell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    /// Set while this thread runs contained code: its panics are not reported by the hook.
    static CONTAINED: Cell<bool> = const { Cell::new(false) };
}

static QUIET_HOOK: Once = Once::new();

/// Runs `f`; a panic inside it comes back as `Err(message)`. Panics elsewhere are reported
/// as before (the previous hook is kept for them).
pub fn contain_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    QUIET_HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !CONTAINED.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let was = CONTAINED.with(|c| c.replace(true));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    CONTAINED.with(|c| c.set(was));
    result.map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into())
    })
}

#[cfg(test)]
mod tests {
    use super::contain_panic;

    #[test]
    fn a_panic_becomes_an_error_and_values_pass_through() {
        assert_eq!(contain_panic(|| 7), Ok(7));
        let e = contain_panic(|| -> u8 { panic!("parser exploded at {}", 3) }).unwrap_err();
        assert_eq!(e, "parser exploded at 3");
        assert_eq!(
            contain_panic(|| -> u8 { panic!("static") }),
            Err("static".into())
        );
    }
}
