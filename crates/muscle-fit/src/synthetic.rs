//! Synthetic measurements: the model's own forces at a planned grid of pressures, strains and
//! contraction rates, plus seeded Gaussian noise on the force. For tests (a fit must recover
//! the parameters the data were made from), for planning an experiment (which parameters a
//! test plan can identify) and for the example table `data/measurements/`.
//!
//! The generator is `rand_xorshift`'s `XorShiftRng` seeded by `seed_from_u64` (a fixed,
//! documented algorithm, so a seed gives the same table on every platform and release) and the
//! Box–Muller transform `z = sqrt(−2 ln u1) cos(2π u2)`, `u1 ∈ (0, 1]`, `u2 ∈ [0, 1)`.

use fam_model::{Fam, ForceLaw, QuasiStaticActuator};
use rand_core::{Rng, SeedableRng};
use rand_xorshift::XorShiftRng;

use crate::data::{Measurement, Measurements};
use crate::error::FitError;
use crate::model::model_force_n;

/// A test plan.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticPlan {
    /// Gauge pressures \[Pa\], each above the muscle's threshold.
    pub pressures_pa: Vec<f64>,
    /// Strains per pressure, evenly from 0 to `strain_fraction` of the free strain.
    pub points_per_pressure: usize,
    /// Largest strain as a fraction of the frictionless free strain at that pressure [-].
    pub strain_fraction: f64,
    /// Contraction rates at which each point is measured \[m/s\]; empty for static data (no
    /// rate column).
    pub rates_m_per_s: Vec<f64>,
    /// Standard deviation of the force noise \[N\].
    pub force_noise_sd_n: f64,
    /// Seed of the noise.
    pub seed: u64,
}

/// Standard normal samples from a seeded, portable generator (Box–Muller).
pub struct Gaussian {
    rng: XorShiftRng,
}

impl Gaussian {
    /// The sequence of `seed`.
    pub fn new(seed: u64) -> Gaussian {
        Gaussian {
            rng: XorShiftRng::seed_from_u64(seed),
        }
    }

    /// A uniform number in `[0, 1)` from the top 53 bits.
    fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The next standard normal sample.
    pub fn sample(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Measurements of `fam` on `plan`, with noise.
///
/// # Errors
/// [`FitError::Model`] when a pressure gives no free strain (below the threshold) or a point
/// cannot be evaluated; [`FitError::Data`] when the table is refused (fewer than two rows).
pub fn synthetic(fam: &Fam, plan: &SyntheticPlan) -> Result<Measurements, FitError> {
    let model_error = |e: sim_core::EvalError| FitError::Model {
        message: e.to_string(),
    };
    let law: &dyn ForceLaw = fam.force_law();
    let actuator = QuasiStaticActuator::new(law, None);
    let mut noise = Gaussian::new(plan.seed);
    let rates: Vec<Option<f64>> = if plan.rates_m_per_s.is_empty() {
        vec![None]
    } else {
        plan.rates_m_per_s.iter().copied().map(Some).collect()
    };
    let steps = plan.points_per_pressure.max(2) - 1;
    let mut rows = Vec::new();
    for &p in &plan.pressures_pa {
        let free = actuator.free_strain(p).map_err(model_error)?;
        for k in 0..=steps {
            let strain = plan.strain_fraction * free * k as f64 / steps as f64;
            for &rate in &rates {
                let mut m = Measurement {
                    gauge_pressure_pa: p,
                    strain,
                    force_n: 0.0,
                    contraction_rate_m_per_s: rate,
                    volume_m3: None,
                };
                m.force_n = model_force_n(fam, &m).map_err(model_error)?
                    + plan.force_noise_sd_n * noise.sample();
                rows.push(m);
            }
        }
    }
    Ok(Measurements::from_rows(rows, fam.geometry())?)
}
