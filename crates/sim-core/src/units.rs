//! Conversion factors from the units printed in the dissertation and datasheets to SI.
//!
//! Multiply a value in the named unit by the constant to get SI: `30.0 * DEG` is 30° in rad,
//! `689.0 * KPA` is 689 kPa in Pa. Divide to print. These are the only unit conversions in the
//! workspace; everything else is SI already.

/// One degree \[rad\].
pub const DEG: f64 = std::f64::consts::PI / 180.0;
/// One kilopascal \[Pa\].
pub const KPA: f64 = 1.0e3;
/// One megapascal \[Pa\].
pub const MPA: f64 = 1.0e6;
/// One pound-force per square inch \[Pa\] (exact from the international pound and inch).
pub const PSI: f64 = 6_894.757_293_168_361;
/// One millimetre \[m\].
pub const MM: f64 = 1.0e-3;
/// One cubic centimetre \[m³\].
pub const CM3: f64 = 1.0e-6;
/// One revolution per minute [rad/s].
pub const RPM: f64 = 2.0 * std::f64::consts::PI / 60.0;
/// Standard gravity $g$ [m/s²].
pub const STANDARD_GRAVITY: f64 = 9.806_65;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_match_their_definitions() {
        assert!((180.0 * DEG - std::f64::consts::PI).abs() < 1e-15);
        // 100 psi is the dissertation's 689 kPa operating pressure.
        assert!((100.0 * PSI / KPA - 689.475_729).abs() < 1e-6);
        // 60 rpm is one revolution per second.
        assert!((60.0 * RPM - 2.0 * std::f64::consts::PI).abs() < 1e-14);
    }
}
