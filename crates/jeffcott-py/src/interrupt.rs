//! A long library call on rayon's pool, interruptible from Python: the job runs on the
//! pool (whose threads compute the cells) with the GIL released, while the calling
//! (main) thread checks Python's signals every 20 ms and raises the job's cancel flag on
//! an exception (`KeyboardInterrupt` on Ctrl-C), which the library's loops poll.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Run `job(cancel)` as a job of rayon's pool: `Err` the signal's exception if one came
/// (after the job has stopped), `Ok(None)` if the job panicked, else its value and its
/// wall time in seconds.
pub fn run_interruptible<T, F>(py: Python<'_>, job: F) -> PyResult<Option<(T, f64)>>
where
    T: Send,
    F: FnOnce(&AtomicBool) -> T + Send,
{
    let cancel = AtomicBool::new(false);
    let mut signal: Option<PyErr> = None;
    let (tx, rx) = std::sync::mpsc::channel();
    // A Mutex makes the receiver shareable with the GIL-free closure below.
    let rx = std::sync::Mutex::new(rx);
    // The computation is a job of rayon's pool, not a thread of its own: no thread to
    // start, and one hand-over at the end as when Rust calls the library directly.
    let cancel_ref = &cancel;
    let out = rayon::in_place_scope(|s| {
        s.spawn(move |_| {
            let t0 = std::time::Instant::now();
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(cancel_ref)));
            if let Ok(r) = r {
                let _ = tx.send((r, t0.elapsed().as_secs_f64()));
            }
        });
        loop {
            // Wait for the result without the GIL, at most 20 ms between signal checks.
            match py.detach(|| {
                rx.lock()
                    .expect("receiver")
                    .recv_timeout(Duration::from_millis(20))
            }) {
                Ok(r) => break Some(r),
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break None,
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            }
            if signal.is_none() {
                if let Err(e) = py.check_signals() {
                    signal = Some(e);
                    cancel.store(true, Ordering::Relaxed);
                }
            }
        }
    });
    match signal {
        Some(e) => Err(e),
        None => Ok(out),
    }
}
