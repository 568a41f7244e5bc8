//! Bracketed scalar root finders shared by the bundle, SEMU and inverse-dynamics solvers.

use sim_core::EvalError;

/// Iteration cap of the safeguarded Newton–bisection (each bisection halves the bracket, so
/// 200 steps are far more than the 60 or so a double-precision bracket needs).
const MAX_ITERATIONS: usize = 200;

/// Root of `f` (value, derivative) in `[lo, hi]` with `f(lo) ≥ 0 > f(hi)` (decreasing through
/// the root), to the last bits of the bracket: safeguarded Newton with bisection fallback.
pub(crate) fn decreasing_root(
    f: impl Fn(f64) -> Result<(f64, f64), EvalError>,
    lo: f64,
    hi: f64,
) -> Result<f64, EvalError> {
    increasing_root(
        |x| {
            let (v, d) = f(x)?;
            Ok((-v, -d))
        },
        lo,
        hi,
    )
}

/// Root of `f` (value, derivative) in `[lo, hi]` with `f(lo) ≤ 0 < f(hi)`; returns the
/// point where the bracket has collapsed to adjacent floating-point numbers (or `f = 0`).
pub(crate) fn increasing_root(
    f: impl Fn(f64) -> Result<(f64, f64), EvalError>,
    mut lo: f64,
    mut hi: f64,
) -> Result<f64, EvalError> {
    let mut x = 0.5 * (lo + hi);
    for _ in 0..MAX_ITERATIONS {
        let (v, d) = f(x)?;
        if v == 0.0 {
            return Ok(x);
        }
        if v < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let newton = x - v / d;
        if d > 0.0 && newton > lo && newton < hi {
            if (newton - x).abs() <= 2.0 * f64::EPSILON * x.abs() {
                return Ok(newton);
            }
            x = newton;
        } else {
            x = mid;
        }
        if hi - lo <= 4.0 * f64::EPSILON * lo.abs().max(hi.abs()) {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Bisection for the first sign change of a continuous `f` on `[lo, hi]` with
/// `f(lo) > 0 ≥ f(hi)`, to adjacent floating-point numbers.
pub(crate) fn bisect_sign_change(
    f: impl Fn(f64) -> Result<f64, EvalError>,
    mut lo: f64,
    mut hi: f64,
) -> Result<f64, EvalError> {
    for _ in 0..MAX_ITERATIONS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid)? > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}
