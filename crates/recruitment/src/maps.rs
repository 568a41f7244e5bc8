//! Chapter III efficiency maps: the operating efficiencies of a bundle over a (force, stroke)
//! grid ([`efficiency_map`]), and the PVR bundle against its single equivalent motor unit on
//! the grid of Figs 26–27 ([`Maps`]), with the points both reach ([`Maps::both_reach`]).

use sim_core::limits;
use sim_core::{EvalError, ParamError, validate};

use crate::{
    Bundle, OperatingEfficiency, OperatingPoint, RecruitmentError, SemuSizing, UnitRegime,
};

/// `bundle` with every unit recruited at each (force, stroke) of the grid, force-major (the
/// stroke varies fastest): [`Bundle::operating_efficiency`] at `source_pressure_pa`, `None`
/// where the source cannot hold the force at that stroke.
///
/// # Errors
/// [`RecruitmentError::Param`] naming `forces` or `strokes` if one is empty, or
/// `source_pressure_pa` if it is not positive; any evaluation error other than
/// [`EvalError::NoSolution`].
pub fn efficiency_map(
    bundle: &Bundle,
    forces: &[f64],
    strokes: &[f64],
    source_pressure_pa: f64,
) -> Result<Vec<Option<OperatingEfficiency>>, RecruitmentError> {
    non_empty("forces", forces)?;
    non_empty("strokes", strokes)?;
    validate::within(
        "source_pressure_pa",
        source_pressure_pa,
        limits::PRESSURE_PA,
    )?;
    let all = bundle.all_recruited();
    let mut out = Vec::with_capacity(forces.len() * strokes.len());
    for &force_n in forces {
        for &stroke_m in strokes {
            let point = OperatingPoint { force_n, stroke_m };
            out.push(
                match bundle.operating_efficiency(&all, point, source_pressure_pa) {
                    Ok(e) => Some(e),
                    Err(EvalError::NoSolution { .. }) => None,
                    Err(e) => return Err(e.into()),
                },
            );
        }
    }
    Ok(out)
}

fn non_empty(name: &'static str, values: &[f64]) -> Result<(), ParamError> {
    if values.is_empty() {
        return Err(ParamError::Inconsistent {
            name,
            value: 0.0,
            reason: "an efficiency map needs at least one value on each axis".to_owned(),
        });
    }
    Ok(())
}

/// Index of the unit with the highest threshold pressure (the last to be recruited, the
/// HTPMU of a two-unit PVR bundle; the first of equals).
pub fn high_threshold_unit(bundle: &Bundle) -> usize {
    let th = bundle.threshold_pressures_pa();
    (0..th.len()).fold(0, |best, i| if th[i] > th[best] { i } else { best })
}

/// A PVR bundle and its SEMU (same blocked force and free strain at the source pressure), and
/// both actuators' efficiency maps over the grid of Figs 26–27: `n` forces and `n` strokes
/// evenly from 2.5 % to 97.5 % of the bundle's blocked force and free stroke at the source.
#[derive(Debug, Clone)]
pub struct Maps {
    /// The PVR bundle.
    pub bundle: Bundle,
    /// Its single equivalent motor unit ([`Bundle::single_equivalent`]).
    pub sizing: SemuSizing,
    /// The source pressure \[Pa\].
    pub source_pressure_pa: f64,
    /// Forces of the grid \[N\].
    pub forces: Vec<f64>,
    /// Strokes of the grid \[m\].
    pub strokes: Vec<f64>,
    /// The bundle's map ([`efficiency_map`]).
    pub pvr: Vec<Option<OperatingEfficiency>>,
    /// The SEMU's map.
    pub single: Vec<Option<OperatingEfficiency>>,
}

/// A grid point both actuators of [`Maps`] reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BothReach {
    /// Load \[N\].
    pub force_n: f64,
    /// Stroke \[m\].
    pub stroke_m: f64,
    /// The PVR bundle's efficiencies.
    pub pvr: OperatingEfficiency,
    /// The SEMU's efficiencies.
    pub semu: OperatingEfficiency,
    /// The high-threshold unit's regime at the PVR operating point.
    pub htpmu: UnitRegime,
}

impl Maps {
    /// Sizes the SEMU of `bundle` at `source_pressure_pa` and computes both maps on an
    /// `n × n` grid.
    ///
    /// # Errors
    /// [`RecruitmentError::Param`] naming `n` if it is below 2; as
    /// [`Bundle::single_equivalent`] and [`efficiency_map`].
    pub fn new(
        bundle: Bundle,
        source_pressure_pa: f64,
        n: usize,
    ) -> Result<Maps, RecruitmentError> {
        if n < 2 {
            return Err(ParamError::Inconsistent {
                name: "n",
                value: n as f64,
                reason: "an efficiency map grid needs at least 2 points per axis".to_owned(),
            }
            .into());
        }
        validate::within(
            "source_pressure_pa",
            source_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        let sizing = bundle.single_equivalent(source_pressure_pa)?;
        let all = bundle.all_recruited();
        let f_bl = bundle.blocked_force_n(&all, source_pressure_pa)?;
        let x_free = bundle.free_strain(&all, source_pressure_pa)? * bundle.initial_length_m();
        let axis = |end: f64| -> Vec<f64> {
            let (a, b) = (0.025 * end, 0.975 * end);
            (0..n)
                .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                .collect()
        };
        let forces = axis(f_bl);
        let strokes = axis(x_free);
        let pvr = efficiency_map(&bundle, &forces, &strokes, source_pressure_pa)?;
        let single = efficiency_map(&sizing.bundle, &forces, &strokes, source_pressure_pa)?;
        Ok(Maps {
            bundle,
            sizing,
            source_pressure_pa,
            forces,
            strokes,
            pvr,
            single,
        })
    }

    /// The grid points both actuators reach, in grid order, with the high-threshold unit's
    /// regime at the PVR's required pressure.
    ///
    /// # Errors
    /// An evaluation error of [`Bundle::evaluate_pvr`].
    pub fn both_reach(&self) -> Result<Vec<BothReach>, RecruitmentError> {
        let high = high_threshold_unit(&self.bundle);
        let l0 = self.bundle.initial_length_m();
        let n = self.strokes.len();
        let mut out = Vec::new();
        for (i, (a, b)) in self.pvr.iter().zip(&self.single).enumerate() {
            let (Some(a), Some(b)) = (a, b) else { continue };
            let (force_n, stroke_m) = (self.forces[i / n], self.strokes[i % n]);
            let htpmu = self
                .bundle
                .evaluate_pvr(stroke_m / l0, a.required_pressure_pa)?
                .units[high]
                .regime;
            out.push(BothReach {
                force_n,
                stroke_m,
                pvr: *a,
                semu: *b,
                htpmu,
            });
        }
        Ok(out)
    }
}
