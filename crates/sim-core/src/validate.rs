//! Validators for parameter constructors and for evaluation domains.
//!
//! Each returns the value on success, so a constructor reads as one line per field:
//! `let r0 = validate::positive("braid_radius_m", p.braid_radius_m)?;`. Every check rejects NaN.

use crate::error::{Bound, EvalError, ParamError, Range};
use crate::limits::Limit;

fn check(name: &'static str, value: f64, range: Range) -> Result<f64, ParamError> {
    if range.contains(value) && value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::OutOfRange { name, value, range })
    }
}

/// `value` in the physical range `[limit.min, limit.max]` of its kind (see
/// [`limits`](crate::limits)).
pub fn within(name: &'static str, value: f64, limit: Limit) -> Result<f64, ParamError> {
    in_closed(name, value, limit.min, limit.max)
}

/// `value` in `[0, limit.max]`: a quantity of the kind of `limit` that may also be absent
/// (no leakage, no friction, no damping).
pub fn up_to(name: &'static str, value: f64, limit: Limit) -> Result<f64, ParamError> {
    in_closed(name, value, 0.0, limit.max)
}

/// `value` finite and `> 0`.
pub fn positive(name: &'static str, value: f64) -> Result<f64, ParamError> {
    check(
        name,
        value,
        Range {
            min: Bound::Exclusive(0.0),
            max: Bound::Unbounded,
        },
    )
}

/// `value` finite and `>= 0`.
pub fn non_negative(name: &'static str, value: f64) -> Result<f64, ParamError> {
    check(
        name,
        value,
        Range {
            min: Bound::Inclusive(0.0),
            max: Bound::Unbounded,
        },
    )
}

/// `value` finite (any sign).
pub fn finite(name: &'static str, value: f64) -> Result<f64, ParamError> {
    check(
        name,
        value,
        Range {
            min: Bound::Unbounded,
            max: Bound::Unbounded,
        },
    )
}

/// `value` in the open interval `(min, max)`.
pub fn in_open(name: &'static str, value: f64, min: f64, max: f64) -> Result<f64, ParamError> {
    check(
        name,
        value,
        Range {
            min: Bound::Exclusive(min),
            max: Bound::Exclusive(max),
        },
    )
}

/// `value` in the closed interval `[min, max]`.
pub fn in_closed(name: &'static str, value: f64, min: f64, max: f64) -> Result<f64, ParamError> {
    check(
        name,
        value,
        Range {
            min: Bound::Inclusive(min),
            max: Bound::Inclusive(max),
        },
    )
}

/// Evaluation-time domain check: `value` in `[min, max]` (NaN rejected), or
/// [`EvalError::OutOfDomain`] naming `subsystem` and `quantity`.
pub fn domain(
    subsystem: &'static str,
    quantity: &'static str,
    value: f64,
    min: f64,
    max: f64,
) -> Result<f64, EvalError> {
    let range = Range {
        min: Bound::Inclusive(min),
        max: Bound::Inclusive(max),
    };
    if range.contains(value) {
        Ok(value)
    } else {
        Err(EvalError::OutOfDomain {
            subsystem,
            quantity,
            value,
            range,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_rejects_zero_nan_and_infinity_and_names_the_field() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = positive("braid_radius_m", bad).unwrap_err();
            let ParamError::OutOfRange { name, .. } = &err else {
                panic!("wrong variant {err:?}");
            };
            assert_eq!(*name, "braid_radius_m");
            assert!(err.to_string().contains("braid_radius_m"));
            assert!(err.to_string().contains("(0, +inf)"));
        }
        assert_eq!(positive("x", 2.5), Ok(2.5));
    }

    #[test]
    fn open_and_closed_intervals_differ_at_the_ends() {
        assert!(in_open("a", 1.0, 0.0, 1.0).is_err());
        assert_eq!(in_closed("a", 1.0, 0.0, 1.0), Ok(1.0));
        assert!(in_closed("a", f64::NAN, 0.0, 1.0).is_err());
        assert!(non_negative("a", -0.0).is_ok());
    }

    #[test]
    fn physical_ranges_refuse_the_extremes_of_issue_19_and_print_them_readably() {
        use crate::limits::{LENGTH_M, VOLTAGE_V};
        for bad in [1e12, 1e6, 1e-300, 0.0, -8.0] {
            let err = within("voltage_v", bad, VOLTAGE_V).unwrap_err();
            assert!(err.to_string().contains("[0.1, 1000]"), "{err}");
        }
        assert_eq!(within("voltage_v", 8.0, VOLTAGE_V), Ok(8.0));
        let err = within("initial_braid_radius_m", 1e300, LENGTH_M).unwrap_err();
        assert_eq!(
            err.to_string(),
            "parameter `initial_braid_radius_m` = 1e300 is outside the allowed range [1e-6, 10]"
        );
        assert_eq!(up_to("leakage_area_m2", 0.0, LENGTH_M), Ok(0.0));
        assert!(up_to("leakage_area_m2", -1e-9, LENGTH_M).is_err());
        let err = in_closed("start_s", -1.0, 0.0, f64::MAX).unwrap_err();
        assert!(
            err.to_string().ends_with("[0, 1.7976931348623157e308]"),
            "{err}"
        );
    }

    #[test]
    fn domain_check_reports_quantity_and_range() {
        let err = domain("fam", "contraction", 1.5, 0.0, 1.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            "fam: `contraction` = 1.5 is outside the valid range [0, 1]"
        );
    }
}
