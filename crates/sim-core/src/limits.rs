//! Physical ranges of parameters: what a laboratory FAM system can be, from a micro-muscle on
//! a coin cell to an industrial muscle on a hydraulic power unit (issue 19).
//!
//! Every constructor checks each number against one of these ranges (with
//! [`validate::within`](crate::validate::within) or [`validate::up_to`](crate::validate::up_to))
//! besides its own consistency rules, so an input a model was never meant for (a 1 MV supply, a
//! 1 m³/s muscle demand, a 1e300 m braid radius) is refused by name instead of producing a
//! number that means nothing. The ranges are generous on purpose, one to three decades beyond
//! the largest and smallest real devices of each kind; they are not tuned to any scenario.
//! Each constant says why it ends where it does. The table with reasons is also in
//! docs/DECISIONS.md.

/// A closed physical range `[min, max]` in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Smallest meaningful value (for a quantity that must be positive, the smallest
    /// meaningful magnitude).
    pub min: f64,
    /// Largest meaningful value.
    pub max: f64,
}

/// Supply voltage \[V\]: 0.1 V (below any DC motor's brush drop, a micro-motor starts near
/// 0.3 V) to 1000 V (the low-voltage limit of DC drives; above it is a different machine).
pub const VOLTAGE_V: Limit = Limit { min: 0.1, max: 1e3 };

/// A positive pressure or pressure scale \[Pa\] (set pressures, regulation ranges, transition
/// and regularisation scales, source pressures): 1 Pa (below what a lab transducer resolves) to
/// 100 MPa (above the 70 MPa of the highest-pressure industrial hydraulics).
pub const PRESSURE_PA: Limit = Limit { min: 1.0, max: 1e8 };

/// A signed gauge pressure \[Pa\] (initial pressures, switch bands): no lower than minus
/// [`ATMOSPHERIC_PRESSURE_PA`]'s largest value (a full vacuum), no higher than
/// [`PRESSURE_PA`].
pub const GAUGE_PRESSURE_PA: Limit = Limit {
    min: -2e5,
    max: 1e8,
};

/// Ambient pressure \[Pa\]: 0 (the literal gauge-ratio reading of eq. 17 uses 0) to 200 kPa
/// (twice sea level, beyond any laboratory on the ground).
pub const ATMOSPHERIC_PRESSURE_PA: Limit = Limit { min: 0.0, max: 2e5 };

/// Young's modulus of a bladder wall \[Pa\]: 1 kPa (the softest hydrogels) to 1 TPa (stiffer
/// than steel's 200 GPa; no elastomer comes close).
pub const MODULUS_PA: Limit = Limit {
    min: 1e3,
    max: 1e12,
};

/// A volume flow \[m³/s\] (prescribed muscle demands): up to 0.01 m³/s = 600 L/min, the
/// output of a large industrial hydraulic power unit; zero means no demand.
pub const FLOW_M3_PER_S: Limit = Limit {
    min: 0.0,
    max: 1e-2,
};

/// A volume \[m³\] (accumulator and gas volumes): 1e-12 m³ = 1 nL (a micro-muscle's chamber is
/// about 1 µL) to 1 m³ (the largest industrial accumulators hold a few hundred litres).
pub const VOLUME_M3: Limit = Limit {
    min: 1e-12,
    max: 1.0,
};

/// A flow or piston area \[m²\] (orifices, valves, line sections): 1e-14 m² (a 0.1 µm hole,
/// smaller than any micro-valve) to 1 m² (a pipe or piston of over 1 m diameter).
pub const AREA_M2: Limit = Limit {
    min: 1e-14,
    max: 1.0,
};

/// A length \[m\] (muscle length and radius, link lengths, strokes, amplitudes): 1 µm (below a
/// micro-muscle's 50 µm braid radius) to 10 m (longer than any FAM or leg built).
pub const LENGTH_M: Limit = Limit {
    min: 1e-6,
    max: 10.0,
};

/// A mass \[kg\] (robot bodies, hanging loads): 1 mg (a micro-robot) to 10 t (beyond the
/// 600 kg a large industrial muscle lifts).
pub const MASS_KG: Limit = Limit {
    min: 1e-6,
    max: 1e4,
};

/// A force or force scale \[N\] (blocked forces, stiffness and buckling scales): 1 µN
/// (a micro-muscle produces mN) to 1 MN (over the 6 kN of the largest commercial muscles a
/// hundredfold).
pub const FORCE_N: Limit = Limit {
    min: 1e-6,
    max: 1e6,
};

/// A duration \[s\] (run lengths, dwell times, maximum durations, cycle periods): 1 µs (below
/// the fastest valve switching) to 1e6 s (11.6 days, longer than any laboratory test run of a
/// stiff model is worth integrating in one piece).
pub const DURATION_S: Limit = Limit {
    min: 1e-6,
    max: 1e6,
};

/// A linear speed or speed scale \[m/s\] (Stribeck, smoothing and rest velocities): 1 nm/s (far
/// below any creep a lab resolves) to 100 m/s (faster than any muscle contracts).
pub const SPEED_M_PER_S: Limit = Limit {
    min: 1e-9,
    max: 100.0,
};

/// An angular speed or speed scale \[rad/s\] (no-load speeds, regularisation scales): 1e-6 rad/s
/// to 1e5 rad/s (about 1 M rpm; the fastest micro-motors run near 100 000 rpm ≈ 1e4 rad/s).
pub const ANGULAR_SPEED_RAD_PER_S: Limit = Limit {
    min: 1e-6,
    max: 1e5,
};

/// A frequency \[Hz or rad/s\] (path frequencies, controller bandwidths): 1e-6 (one cycle in
/// 11 days) to 1e5 (far above any hydraulic actuator's bandwidth of tens of Hz).
pub const FREQUENCY: Limit = Limit {
    min: 1e-6,
    max: 1e5,
};

/// A motor current \[A\]: up to 1 kA (a large industrial DC drive).
pub const CURRENT_A: Limit = Limit { min: 0.0, max: 1e3 };

/// Armature resistance \[Ω\]: 0.1 mΩ (a kW motor) to 10 kΩ (beyond the coil of a µW motor).
pub const RESISTANCE_OHM: Limit = Limit {
    min: 1e-4,
    max: 1e4,
};

/// Armature inductance \[H\]: 1 nH to 10 H (iron-cored kW armatures are in the mH range).
pub const INDUCTANCE_H: Limit = Limit {
    min: 1e-9,
    max: 10.0,
};

/// Torque or back-EMF constant \[N·m/A = V·s/rad\]: 1e-5 (a micro-motor is near 1e-3) to 10 (a
/// large low-speed DC motor is near 1).
pub const MOTOR_CONSTANT_N_M_PER_A: Limit = Limit {
    min: 1e-5,
    max: 10.0,
};

/// Rotor (plus pump) inertia \[kg·m²\]: 1e-12 (a 6 mm micro-motor is near 1e-10) to 100
/// (a flywheel-class industrial drive).
pub const INERTIA_KG_M2: Limit = Limit {
    min: 1e-12,
    max: 100.0,
};

/// Viscous rotary friction \[N·m·s/rad\]: 0 (none) to 10 (a kW motor is near 1e-3).
pub const ROTARY_DAMPING_N_M_S_PER_RAD: Limit = Limit {
    min: 0.0,
    max: 10.0,
};

/// A torque \[N·m\] (Coulomb friction torque): 0 to 10 kN·m (far above any pump drive).
pub const TORQUE_N_M: Limit = Limit { min: 0.0, max: 1e4 };

/// Pump displacement \[m³/rev\]: 1e-11 (10 nL/rev, a micro-pump) to 0.01 (10 L/rev, the largest
/// industrial piston pumps are near 1 L/rev).
pub const DISPLACEMENT_M3_PER_REV: Limit = Limit {
    min: 1e-11,
    max: 1e-2,
};

/// Liquid density \[kg/m³\]: 500 (lighter than any hydraulic liquid; gases are not modelled,
/// the liquid is incompressible) to 20 000 (denser than mercury's 13 534).
pub const DENSITY_KG_PER_M3: Limit = Limit {
    min: 500.0,
    max: 2e4,
};

/// Gravitational acceleration \[m/s²\]: 0.01 (a small asteroid; the Moon is 1.62) to 100 (ten
/// Earth gravities, a centrifuge test).
pub const GRAVITY_M_PER_S2: Limit = Limit {
    min: 0.01,
    max: 100.0,
};

/// A linear spring rate \[N/m\]: 0 (no spring) to 1e9 (a steel stop; a return spring is near
/// 1e2).
pub const SPRING_RATE_N_PER_M: Limit = Limit { min: 0.0, max: 1e9 };

/// A linear damping coefficient \[N·s/m\]: 0 (none) to 1e7 (an industrial shock absorber is near
/// 1e5).
pub const DAMPING_N_S_PER_M: Limit = Limit { min: 0.0, max: 1e7 };

/// A friction coefficient \[-\]: 0 (none) to 10 (rubber on rough steel is about 1-3).
pub const FRICTION_COEFFICIENT: Limit = Limit {
    min: 0.0,
    max: 10.0,
};

/// A minor-loss coefficient \[-\]: 0 (none) to 1e4 (a nearly closed valve is near 1e3).
pub const LOSS_COEFFICIENT: Limit = Limit { min: 0.0, max: 1e4 };

/// A dimensionless correction factor or geometric ratio \[-\] (force and strain corrections,
/// contact and claw ratios): 0.01 to 100; outside that the corrected model is no longer the
/// model it corrects.
pub const RATIO: Limit = Limit {
    min: 1e-2,
    max: 100.0,
};

/// A damping ratio \[-\]: 0.001 (nearly undamped) to 100 (heavily overdamped).
pub const DAMPING_RATIO: Limit = Limit {
    min: 1e-3,
    max: 100.0,
};

/// A count of identical parts \[-\] (muscles per unit, active legs): 1 to 10 000 (a bundle of
/// micro-muscles; a whole number in every case).
pub const COUNT: Limit = Limit { min: 1.0, max: 1e4 };

/// A count of repetitions \[-\] (gait steps): 1 to 1e6.
pub const REPETITIONS: Limit = Limit { min: 1.0, max: 1e6 };

/// Samples per run \[-\]: at most 1e7 rows (about 1 GB of CSV for a robot run); more is a
/// mistake in the sample interval, not a wish for data.
pub const SAMPLES_PER_RUN: Limit = Limit { min: 0.0, max: 1e7 };

/// Integrator relative tolerance \[-\]: 1e-13 (a few hundred ulps, the floor below which error
/// estimates are rounding noise) to 0.1 (coarser is no solution).
pub const RTOL: Limit = Limit {
    min: 1e-13,
    max: 0.1,
};

/// An angle in degrees (calibration targets and tolerances) \[deg\]: 1e-6 to 90 (a braid angle
/// lies below 90 degrees).
pub const ANGLE_DEG: Limit = Limit {
    min: 1e-6,
    max: 90.0,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_limit_is_a_nonempty_finite_interval() {
        let all = [
            VOLTAGE_V,
            PRESSURE_PA,
            GAUGE_PRESSURE_PA,
            ATMOSPHERIC_PRESSURE_PA,
            MODULUS_PA,
            FLOW_M3_PER_S,
            VOLUME_M3,
            AREA_M2,
            LENGTH_M,
            MASS_KG,
            FORCE_N,
            DURATION_S,
            SPEED_M_PER_S,
            ANGULAR_SPEED_RAD_PER_S,
            FREQUENCY,
            CURRENT_A,
            RESISTANCE_OHM,
            INDUCTANCE_H,
            MOTOR_CONSTANT_N_M_PER_A,
            INERTIA_KG_M2,
            ROTARY_DAMPING_N_M_S_PER_RAD,
            TORQUE_N_M,
            DISPLACEMENT_M3_PER_REV,
            DENSITY_KG_PER_M3,
            GRAVITY_M_PER_S2,
            SPRING_RATE_N_PER_M,
            DAMPING_N_S_PER_M,
            FRICTION_COEFFICIENT,
            LOSS_COEFFICIENT,
            RATIO,
            DAMPING_RATIO,
            COUNT,
            REPETITIONS,
            SAMPLES_PER_RUN,
            RTOL,
            ANGLE_DEG,
        ];
        for limit in all {
            assert!(limit.min.is_finite() && limit.max.is_finite());
            assert!(limit.min < limit.max, "{limit:?}");
        }
    }
}
