//! Names made at run time that the [`coupled_sim::Model`] interface wants as `&'static str`
//! (column names `block.signal`, ledger terms, per-instance units).
//!
//! Each distinct string and table is leaked once and reused: a sweep that builds the same
//! system a thousand times leaks its names once, so the memory is bounded by the number of
//! distinct names, not of builds.

use std::collections::HashMap;
use std::hash::Hash;
use std::sync::{Mutex, OnceLock, PoisonError};

use sim_core::Signal;

/// Leaked tables by content.
type Pool<T> = OnceLock<Mutex<HashMap<Vec<T>, &'static [T]>>>;

/// The one `&'static` copy of `items` in `pool`.
fn leak_once<T: Clone + Eq + Hash + Send + Sync + 'static>(
    pool: &'static Pool<T>,
    items: &[T],
) -> &'static [T] {
    let mut map = pool
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(PoisonError::into_inner);
    if let Some(&found) = map.get(items) {
        return found;
    }
    let leaked: &'static [T] = Box::leak(items.to_vec().into_boxed_slice());
    map.insert(items.to_vec(), leaked);
    leaked
}

/// The one `&'static` copy of `s`.
pub(crate) fn name(s: &str) -> &'static str {
    static BYTES: Pool<u8> = OnceLock::new();
    // The bytes of a `str` are valid UTF-8, so the leaked copy is too.
    std::str::from_utf8(leak_once(&BYTES, s.as_bytes())).unwrap_or_default()
}

/// The one `&'static` copy of a signal table.
pub(crate) fn signals(table: &[Signal]) -> &'static [Signal] {
    static TABLES: Pool<Signal> = OnceLock::new();
    leak_once(&TABLES, table)
}

/// The one `&'static` copy of a list of names.
pub(crate) fn names(list: &[&'static str]) -> &'static [&'static str] {
    static LISTS: Pool<&'static str> = OnceLock::new();
    leak_once(&LISTS, list)
}
