//! A bundle: motor units in mechanical parallel with shared ends (one strain), each at its own
//! pressure or, for passive variable recruitment, all at one pressure.

use crate::params::{BundleParams, LagModel, ResistiveParams};
use crate::solve;
use crate::unit::{MotorUnit, UnitEval};
use sim_core::limits;
use sim_core::{Bound, EvalError, ParamError, ParamFile, Range, validate};

/// Subintervals scanned for the first sign change of the bundle force before bisection.
const FREE_STRAIN_SCAN: usize = 400;

/// Which units of a bundle are pressurised (active recruitment); the others are vented.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct RecruitmentState {
    recruited: Vec<bool>,
}

impl RecruitmentState {
    /// Every one of `n_units` units recruited: the passive-variable-recruitment state, in which
    /// all units share the one valve's pressure.
    pub fn all(n_units: usize) -> RecruitmentState {
        RecruitmentState {
            recruited: vec![true; n_units],
        }
    }

    /// The state with `recruited[i]` saying whether unit `i` is pressurised.
    pub fn new(recruited: Vec<bool>) -> RecruitmentState {
        RecruitmentState { recruited }
    }

    /// Whether unit `unit_idx` is pressurised (`false` for an index past the units the state
    /// describes: such a unit has no valve open to it).
    pub fn is_recruited(&self, unit_idx: usize) -> bool {
        self.recruited.get(unit_idx).copied().unwrap_or(false)
    }

    /// Number of units the state describes.
    pub fn n_units(&self) -> usize {
        self.recruited.len()
    }

    /// Number of recruited units.
    pub fn n_recruited(&self) -> usize {
        self.recruited.iter().filter(|&&r| r).count()
    }

    /// Unit pressures: `gauge_pressure_pa` for recruited units, 0 for vented ones \[Pa\].
    pub fn pressures(&self, gauge_pressure_pa: f64) -> Vec<f64> {
        self.recruited
            .iter()
            .map(|&r| if r { gauge_pressure_pa } else { 0.0 })
            .collect()
    }
}

/// State of a bundle at one strain: sums over units, and each unit's state.
#[derive(Debug, Clone, PartialEq)]
pub struct BundleEval {
    /// Bundle force $F_b = \sum_i F_i$ \[N\].
    pub force_n: f64,
    /// $\partial F_b/\partial\varepsilon$ \[N\].
    pub dforce_dstrain_n: f64,
    /// $\sum_i \partial F_i/\partial P_i$ \[m²\]: the derivative with respect to a pressure shared
    /// by all pressurised units (passive recruitment, or one valve feeding a state).
    pub dforce_dpressure_m2: f64,
    /// Fluid volume consumed since rest, $\sum_i V_i$ \[m³\].
    pub volume_m3: f64,
    /// $\partial V/\partial\varepsilon$ \[m³\].
    pub dvolume_dstrain_m3: f64,
    /// $\sum_i \partial V_i/\partial P_i$ [m³/Pa].
    pub dvolume_dpressure_m3_per_pa: f64,
    /// Elastic energy stored in the bladders since rest \[J\].
    pub elastic_energy_j: f64,
    /// Each unit, in bundle order.
    pub units: Vec<UnitEval>,
}

/// A validated bundle.
#[derive(Debug, Clone, PartialEq)]
pub struct Bundle {
    params: BundleParams,
    units: Vec<MotorUnit>,
}

impl Bundle {
    /// Validates a bundle.
    ///
    /// # Errors
    /// [`ParamError`] for no units, repeated unit names, an invalid unit (see
    /// [`MotorUnit::new`]), units of different rest lengths, or a resistive force with a stiffness or plateau not positive.
    pub fn new(params: BundleParams) -> Result<Bundle, ParamError> {
        if params.units.is_empty() {
            return Err(ParamError::Inconsistent {
                name: "units",
                value: 0.0,
                reason: "a bundle needs at least one motor unit".into(),
            });
        }
        let mut units = Vec::with_capacity(params.units.len());
        for (i, unit) in params.units.iter().enumerate() {
            if params.units[..i].iter().any(|u| u.name == unit.name) {
                return Err(ParamError::Inconsistent {
                    name: "name",
                    value: i as f64,
                    reason: format!("motor unit name `{}` appears twice", unit.name),
                });
            }
            let built = MotorUnit::new(unit)?;
            if let Some(first) = units
                .first()
                .map(|u: &MotorUnit| u.geometry().initial_length_m())
                && built.geometry().initial_length_m() != first
            {
                return Err(ParamError::Inconsistent {
                    name: "initial_length_m",
                    value: built.geometry().initial_length_m(),
                    reason: format!(
                        "units in parallel share their ends, so motor unit `{}` needs the rest \
                         length {first} m of the first unit",
                        unit.name
                    ),
                });
            }
            units.push(built);
        }
        if let Some(res) = &params.resistive_force {
            validate::within("stiffness_n", res.stiffness_n, limits::FORCE_N)?;
            validate::within("buckling_force_n", res.buckling_force_n, limits::FORCE_N)?;
        }
        Ok(Bundle { params, units })
    }

    /// Reads and validates a bundle parameter file (`{"source": …, "params": BundleParams}`).
    ///
    /// # Errors
    /// [`ParamError::Parse`] for malformed JSON or an unknown field, otherwise as
    /// [`Bundle::new`].
    pub fn from_json(json: &str) -> Result<Bundle, ParamError> {
        Bundle::new(ParamFile::<BundleParams>::from_json(json)?.params)
    }

    /// The parameters the bundle was built from.
    pub fn params(&self) -> &BundleParams {
        &self.params
    }

    /// The motor units, in parameter-file order.
    pub fn units(&self) -> &[MotorUnit] {
        &self.units
    }

    /// The lag model.
    pub fn lag_model(&self) -> LagModel {
        self.params.lag_model
    }

    /// The resistive force option, if enabled.
    pub fn resistive_force(&self) -> Option<&ResistiveParams> {
        self.params.resistive_force.as_ref()
    }

    /// Rest length $l_0$ of the bundle \[m\], shared by all its units.
    pub fn initial_length_m(&self) -> f64 {
        self.units[0].geometry().initial_length_m()
    }

    /// The passive-recruitment state: every unit at the valve's pressure.
    pub fn all_recruited(&self) -> RecruitmentState {
        RecruitmentState::all(self.units.len())
    }

    /// Threshold pressure of each unit \[Pa\], in bundle order.
    pub fn threshold_pressures_pa(&self) -> Vec<f64> {
        self.units
            .iter()
            .map(MotorUnit::threshold_pressure_pa)
            .collect()
    }

    /// Index of the unit with the lowest threshold (the first recruited; the first of equals).
    pub fn lowest_threshold_unit(&self) -> usize {
        let mut best = 0;
        for (i, u) in self.units.iter().enumerate() {
            if u.threshold_pressure_pa() < self.units[best].threshold_pressure_pa() {
                best = i;
            }
        }
        best
    }

    /// Pressure at and above which each unit bears at `strain` \[Pa\] (see
    /// [`MotorUnit::engagement_pressure_pa`]).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative or out-of-domain strain.
    pub fn engagement_pressures_pa(&self, strain: f64) -> Result<Vec<f64>, EvalError> {
        self.units
            .iter()
            .map(|u| u.engagement_pressure_pa(strain, self.params.lag_model))
            .collect()
    }

    /// Lag pressure of the bundle at `strain` \[Pa\]: the pressure at and above which every unit
    /// bears, `max_i max(P_th,i, P_lag,i(ε))`. At `ε = 0` it is the highest threshold. Infinite
    /// when some unit cannot bear at this strain.
    ///
    /// # Errors
    /// As [`Bundle::engagement_pressures_pa`].
    pub fn lag_pressure_pa(&self, strain: f64) -> Result<f64, EvalError> {
        Ok(self
            .engagement_pressures_pa(strain)?
            .into_iter()
            .fold(0.0, f64::max))
    }

    /// Every unit at its own pressure `pressures_pa[i]` (active recruitment) at bundle `strain`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a negative or out-of-domain strain, a bad pressure, or
    /// a number of pressures other than one per motor unit (`pressure_count`).
    pub fn evaluate(&self, strain: f64, pressures_pa: &[f64]) -> Result<BundleEval, EvalError> {
        if pressures_pa.len() != self.units.len() {
            let units = self.units.len() as f64;
            return Err(EvalError::OutOfDomain {
                subsystem: "bundle",
                quantity: "pressure_count",
                value: pressures_pa.len() as f64,
                range: Range {
                    min: Bound::Inclusive(units),
                    max: Bound::Inclusive(units),
                },
            });
        }
        let mut out = BundleEval {
            force_n: 0.0,
            dforce_dstrain_n: 0.0,
            dforce_dpressure_m2: 0.0,
            volume_m3: 0.0,
            dvolume_dstrain_m3: 0.0,
            dvolume_dpressure_m3_per_pa: 0.0,
            elastic_energy_j: 0.0,
            units: Vec::with_capacity(self.units.len()),
        };
        for (unit, &p) in self.units.iter().zip(pressures_pa) {
            let e = unit.evaluate(
                strain,
                p,
                self.params.lag_model,
                self.params.resistive_force.as_ref(),
            )?;
            out.force_n += e.force_n;
            out.dforce_dstrain_n += e.dforce_dstrain_n;
            out.dforce_dpressure_m2 += e.dforce_dpressure_m2;
            out.volume_m3 += e.volume_m3;
            out.dvolume_dstrain_m3 += e.dvolume_dstrain_m3;
            out.dvolume_dpressure_m3_per_pa += e.dvolume_dpressure_m3_per_pa;
            out.elastic_energy_j += e.elastic_energy_j;
            out.units.push(e);
        }
        Ok(out)
    }

    /// Recruitment state `state` with one valve at `gauge_pressure_pa` feeding the recruited
    /// units (vented units at 0).
    ///
    /// # Errors
    /// As [`Bundle::evaluate`] (a state describing a different number of units is a
    /// `pressure_count` out of its domain).
    pub fn evaluate_state(
        &self,
        strain: f64,
        state: &RecruitmentState,
        gauge_pressure_pa: f64,
    ) -> Result<BundleEval, EvalError> {
        self.evaluate(strain, &state.pressures(gauge_pressure_pa))
    }

    /// Passive variable recruitment: every unit at the one valve's `gauge_pressure_pa`.
    ///
    /// # Errors
    /// As [`Bundle::evaluate`].
    pub fn evaluate_pvr(
        &self,
        strain: f64,
        gauge_pressure_pa: f64,
    ) -> Result<BundleEval, EvalError> {
        self.evaluate(strain, &vec![gauge_pressure_pa; self.units.len()])
    }

    /// Blocked force `F_b(0, P)` of a state at valve pressure `gauge_pressure_pa` \[N\].
    ///
    /// # Errors
    /// As [`Bundle::evaluate`].
    pub fn blocked_force_n(
        &self,
        state: &RecruitmentState,
        gauge_pressure_pa: f64,
    ) -> Result<f64, EvalError> {
        Ok(self.evaluate_state(0.0, state, gauge_pressure_pa)?.force_n)
    }

    /// Free strain of a state at valve pressure `gauge_pressure_pa` [-]: the smallest `ε > 0`
    /// with `F_b(ε, P) = 0`, the contraction of the unloaded bundle. Scans the common strain
    /// domain for the first sign change and bisects it to adjacent floating-point numbers.
    ///
    /// # Errors
    /// [`EvalError::NoSolution`] when the blocked force is not positive (every recruited unit
    /// below threshold) or the force never vanishes; [`EvalError::OutOfDomain`] for a bad
    /// pressure.
    pub fn free_strain(
        &self,
        state: &RecruitmentState,
        gauge_pressure_pa: f64,
    ) -> Result<f64, EvalError> {
        let upper = self.strain_upper();
        let force = |eps: f64| Ok(self.evaluate_state(eps, state, gauge_pressure_pa)?.force_n);
        let no_solution = |reason: String| EvalError::NoSolution {
            subsystem: "bundle",
            quantity: "free_strain",
            lower: 0.0,
            upper,
            reason,
        };
        let at_rest = force(0.0)?;
        if at_rest <= 0.0 {
            return Err(no_solution(format!(
                "blocked force is {at_rest} N at {gauge_pressure_pa} Pa, so the bundle does not contract"
            )));
        }
        let mut lo = 0.0;
        for i in 1..=FREE_STRAIN_SCAN {
            let hi = upper * i as f64 / FREE_STRAIN_SCAN as f64;
            if force(hi)? <= 0.0 {
                return solve::bisect_sign_change(force, lo, hi);
            }
            lo = hi;
        }
        Err(no_solution(
            "bundle force stays positive over the whole strain domain".into(),
        ))
    }

    /// Valve pressure a state needs to hold `force_n` at `strain` \[Pa\]: the smallest
    /// `P ∈ [0, max_pressure_pa]` with `F_b(ε, P) ≥ F`. Between consecutive engagement
    /// pressures the bundle force is continuous and increasing in `P`, so each segment is
    /// solved by safeguarded Newton.
    ///
    /// # Errors
    /// [`EvalError::NoSolution`] when even `max_pressure_pa` does not give the force, or the
    /// force is not positive; [`EvalError::OutOfDomain`] for a bad strain.
    pub fn required_pressure_pa(
        &self,
        strain: f64,
        force_n: f64,
        state: &RecruitmentState,
        max_pressure_pa: f64,
    ) -> Result<f64, EvalError> {
        let no_solution = |reason: String| EvalError::NoSolution {
            subsystem: "bundle",
            quantity: "gauge_pressure_pa",
            lower: 0.0,
            upper: max_pressure_pa,
            reason,
        };
        if !force_n.is_finite() || force_n <= 0.0 {
            return Err(no_solution(format!("force {force_n} N is not positive")));
        }
        let mut breaks: Vec<f64> = vec![0.0, max_pressure_pa];
        for (i, u) in self.units.iter().enumerate() {
            if state.is_recruited(i) {
                for p in [
                    u.threshold_pressure_pa(),
                    u.engagement_pressure_pa(strain, self.params.lag_model)?,
                ] {
                    if p > 0.0 && p < max_pressure_pa {
                        breaks.push(p);
                    }
                }
            }
        }
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let eval = |p: f64| -> Result<(f64, f64), EvalError> {
            let e = self.evaluate_state(strain, state, p)?;
            Ok((e.force_n - force_n, e.dforce_dpressure_m2))
        };
        for w in breaks.windows(2) {
            let (a, b) = (w[0], w[1]);
            let at_a = eval(a)?.0;
            if at_a >= 0.0 {
                return Ok(a);
            }
            // Left limit at b: the last floating-point number below it (b itself for the
            // source pressure, which closes the interval).
            let b_left = if b == max_pressure_pa {
                b
            } else {
                b.next_down()
            };
            if eval(b_left)?.0 >= 0.0 {
                return solve::increasing_root(eval, a, b_left);
            }
        }
        if eval(max_pressure_pa)?.0 >= 0.0 {
            return Ok(max_pressure_pa);
        }
        Err(no_solution(format!(
            "the bundle force at {strain} strain stays below {force_n} N up to {max_pressure_pa} Pa"
        )))
    }

    /// Largest strain at which the state can hold `force_n` at `max_pressure_pa`, i.e. the
    /// maximum stroke under that load [-].
    ///
    /// # Errors
    /// [`EvalError::NoSolution`] when the blocked force at `max_pressure_pa` is below the load.
    pub fn max_strain_under_load(
        &self,
        force_n: f64,
        state: &RecruitmentState,
        max_pressure_pa: f64,
    ) -> Result<f64, EvalError> {
        let upper = self.strain_upper();
        let excess =
            |eps: f64| Ok(self.evaluate_state(eps, state, max_pressure_pa)?.force_n - force_n);
        let at_rest = excess(0.0)?;
        if at_rest < 0.0 {
            return Err(EvalError::NoSolution {
                subsystem: "bundle",
                quantity: "strain",
                lower: 0.0,
                upper,
                reason: format!(
                    "blocked force {} N at {max_pressure_pa} Pa is below the load {force_n} N",
                    at_rest + force_n
                ),
            });
        }
        let mut lo = 0.0;
        for i in 1..=FREE_STRAIN_SCAN {
            let hi = upper * i as f64 / FREE_STRAIN_SCAN as f64;
            if excess(hi)? < 0.0 {
                let sign = |e: f64| Ok(if excess(e)? >= 0.0 { 1.0 } else { -1.0 });
                return solve::bisect_sign_change(sign, lo, hi);
            }
            lo = hi;
        }
        Ok(upper)
    }

    /// Upper end of the common strain domain, a little inside it [-].
    pub(crate) fn strain_upper(&self) -> f64 {
        self.units
            .iter()
            .map(|u| u.geometry().strain_domain().1)
            .fold(f64::INFINITY, f64::min)
            - 1e-9
    }
}
