//! The Chapter III case study (Table 5 as assumed in `data/params/ch3_case_study.json`): three
//! loads and three strokes, and the five-cycle missions of Figs 30–31 built from them.

use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{ParamError, validate};

use crate::{Bundle, Cycle, RecruitmentError};

/// Table 5: the case study's load and strain levels and its missions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseStudy {
    /// Low, mid and high load as fractions of the PVR blocked force at the source [-].
    pub load_fractions_of_blocked_force: [f64; 3],
    /// Low, mid and high strain [-].
    pub strains: [f64; 3],
    /// Duration of one cycle \[s\].
    pub cycle_period_s: f64,
    /// History samples per cycle [-].
    pub samples_per_cycle: usize,
    /// Fig 30: strain level (0, 1, 2) of each cycle at the low load.
    pub varying_displacement_strain_levels: Vec<usize>,
    /// Fig 31: load level (0, 1, 2) of each cycle at the low strain.
    pub varying_load_load_levels: Vec<usize>,
}

/// Level `idx` of `levels`, or an error naming `name`.
fn level(name: &'static str, levels: &[f64; 3], idx: usize) -> Result<f64, ParamError> {
    validate::in_closed(name, idx as f64, 0.0, 2.0)?;
    Ok(levels[idx])
}

impl CaseStudy {
    /// The three loads \[N\]: the fractions times the blocked force of `bundle`, all units
    /// recruited, at `source_pressure_pa`.
    ///
    /// # Errors
    /// [`RecruitmentError::Param`] for a non-positive source pressure; an evaluation error of
    /// [`Bundle::blocked_force_n`].
    pub fn loads_n(
        &self,
        bundle: &Bundle,
        source_pressure_pa: f64,
    ) -> Result<[f64; 3], RecruitmentError> {
        validate::within(
            "source_pressure_pa",
            source_pressure_pa,
            limits::PRESSURE_PA,
        )?;
        let f_bl = bundle.blocked_force_n(&bundle.all_recruited(), source_pressure_pa)?;
        Ok(self.load_fractions_of_blocked_force.map(|f| f * f_bl))
    }

    /// The cycles of a mission on `bundle` at `source_pressure_pa`: with `varying_load`, the
    /// load levels of [`CaseStudy::varying_load_load_levels`] at the low strain (Fig. 31);
    /// otherwise the strain levels of [`CaseStudy::varying_displacement_strain_levels`] at the
    /// low load (Fig. 30). Strokes are strains times the bundle's initial length.
    ///
    /// # Errors
    /// [`RecruitmentError::Param`] naming the level list if a level is not 0, 1 or 2, or if
    /// the list is empty; as [`CaseStudy::loads_n`].
    pub fn mission(
        &self,
        bundle: &Bundle,
        source_pressure_pa: f64,
        varying_load: bool,
    ) -> Result<Vec<Cycle>, RecruitmentError> {
        let loads = self.loads_n(bundle, source_pressure_pa)?;
        let l0 = bundle.initial_length_m();
        let (name, levels) = if varying_load {
            ("varying_load_load_levels", &self.varying_load_load_levels)
        } else {
            (
                "varying_displacement_strain_levels",
                &self.varying_displacement_strain_levels,
            )
        };
        if levels.is_empty() {
            return Err(ParamError::Inconsistent {
                name,
                value: 0.0,
                reason: "a mission needs at least one cycle".to_owned(),
            }
            .into());
        }
        levels
            .iter()
            .map(|&idx| {
                let (load_n, strain) = if varying_load {
                    (level(name, &loads, idx)?, self.strains[0])
                } else {
                    (loads[0], level(name, &self.strains, idx)?)
                };
                Ok(Cycle {
                    load_n,
                    stroke_m: strain * l0,
                })
            })
            .collect()
    }
}
