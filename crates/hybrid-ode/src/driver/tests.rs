//! Unit tests of the event-layer rules that no closed-form problem triggers deterministically.
#![allow(clippy::unwrap_used)]

use super::rules::is_redundant_redetection;
use crate::system::EventKind;
use crate::trajectory::EventRecord;

fn record(event: EventKind, t_s: f64) -> EventRecord {
    EventRecord {
        t_s,
        event,
        old_mode: vec![0],
        new_mode: vec![1],
        x_before: vec![0.5],
        x_after: vec![0.5],
    }
}

#[test]
fn redetection_rule_drops_only_same_guard_same_instant_no_change() {
    let last = record(EventKind::Guard(2), 1.0);
    let same = (&[1][..], &[1][..]);
    let unchanged = (&[0.5][..], &[0.5][..]);
    // Same guard, 1 ns later, nothing changes: dropped.
    assert!(is_redundant_redetection(
        Some(&last),
        EventKind::Guard(2),
        1.0 + 1e-9,
        1e-8,
        same,
        unchanged
    ));
    // Outside the window: a genuine event.
    assert!(!is_redundant_redetection(
        Some(&last),
        EventKind::Guard(2),
        1.0 + 1e-7,
        1e-8,
        same,
        unchanged
    ));
    // Another guard: a genuine event.
    assert!(!is_redundant_redetection(
        Some(&last),
        EventKind::Guard(1),
        1.0,
        1e-8,
        same,
        unchanged
    ));
    // The reset changes the mode or the state: a genuine event (counts towards Zeno).
    assert!(!is_redundant_redetection(
        Some(&last),
        EventKind::Guard(2),
        1.0,
        1e-8,
        (&[1], &[0]),
        unchanged
    ));
    assert!(!is_redundant_redetection(
        Some(&last),
        EventKind::Guard(2),
        1.0,
        1e-8,
        same,
        (&[0.5], &[0.4])
    ));
    // No previous event.
    assert!(!is_redundant_redetection(
        None,
        EventKind::Guard(2),
        1.0,
        1e-8,
        same,
        unchanged
    ));
}
