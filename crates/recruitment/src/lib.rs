//! Bundles of fluidic artificial muscles (dissertation Chapter III, reused by Chapter IV):
//! passive variable recruitment (PVR), active recruitment states, the single equivalent motor
//! unit (SEMU), operating-point efficiencies and quasi-static inverse dynamics, and the
//! Chapter III studies built on them: efficiency maps over force–stroke space, PVR against its
//! SEMU ([`Maps`], [`efficiency_map`]), and the case study's missions ([`CaseStudy`]).
//!
//! Sources: Chapman (2018), Chapter III (text missing; titles and captions only) and
//! `shared/docs/model-reconstruction.md` §§1.5, 1.9, 1.10, 2.5, 2.6, gaps 1, 10, 11. The muscle
//! model is fam-model's elastic bladder (model E1). SI units throughout; strain `ε = x/l0 ≥ 0`
//! is contraction, force positive when the bundle pulls.
//!
//! # Bundle
//!
//! Motor units `i` (each `n_i` identical muscles) in mechanical parallel with fixed ends, so one
//! strain; unit `i` at pressure `P_i` (PVR: every `P_i = P`, one throttle valve):
//!
//! ```text
//! F_b(ε, P) = Σ_i n_i F_i(ε, P_i),     V_b = Σ_i n_i [V_i(s_i) − V_i(0)],     U_b = Σ_i n_i [U_i(s_i) − U_i(0)]
//! ```
//!
//! with `V_i` the sleeve volume, `U_i = V_bladder W` the bladder's strain energy and `s_i` the
//! strain of the braid geometry the bladder fills (below). Derivatives in `ε` and `P` are summed
//! the same way ([`BundleEval`]).
//!
//! # Regimes of a unit: threshold, lag, engaged
//!
//! fam-model's contact force is `F_c(ε, P) = [P V'(ε) − U'(ε)]/l0`, with threshold
//! `P_th = U'(0)/V'(0)` and lag pressure `P_lag(ε) = U'(ε)/V'(ε)` (the inverse of the free-strain
//! curve). With the recommended [`LagModel::SlackBraid`]:
//!
//! | regime | condition | force | bladder strain `s` (fluid, energy) |
//! |---|---|---|---|
//! | below threshold | `P < P_th` | 0 | 0: no fluid consumed |
//! | lag | `P_th ≤ P < P_lag(ε)` | 0 | own free strain, `F_c(s, P) = 0`, `0 ≤ s < ε` |
//! | engaged | `P ≥ max(P_th, P_lag(ε))` | `F_c(ε, P) ≥ 0` | `ε` |
//!
//! **Decision: why the lag regime is a slack braid.** The dissertation's chapter text is missing;
//! the reconstruction note (`model-reconstruction.md` §§1.5, 1.9) reads the lag regime as a
//! muscle that *resists* (`F < 0` for `P_th ≤ P < P_lag(ε)`). This crate departs from that
//! reading, for the reason below, and keeps the note's rule as
//! [`LagModel::ContactAtThreshold`]. The choice decides claims T24–T26, so
//! `data/reproduction.json` reports T24–T27 under both readings: with the slack braid the
//! PVR's efficiency dip lies above `P_lag`, not between `P_th,HTPMU` and `P_lag`, and the
//! PVR − SEMU difference does not change sign across the HTPMU threshold; with contact at
//! threshold it jumps there from positive to negative. fam-model's rule
//! (`F = 0` below `P_th`, `F_c` at and above it) makes a unit held at `ε > 0` jump from 0 to
//! `F_c(ε, P_th) < 0` at its threshold, because `P_lag(ε) > P_th`: the bundle force would be
//! discontinuous in pressure, and a unit would push on its neighbours from the instant its
//! bladder touches the braid. E1 defines the threshold as the pressure at which the bladder just
//! fills the braid *at rest* with zero load. Applied at the strain the bundle imposes, the same
//! definition says the bladder bears on the (wider, shorter) braid only from `P_lag(ε)`. Below
//! that, a braid of inextensible fibres cannot pull the bladder outward, so the fibres go slack
//! and the unit carries no force. Its bladder is still pressurised and inflates to the state of
//! its own free contraction at that pressure, `F_c(s, P) = 0`, drawing fluid `V(s) − V(0)`
//! without doing work: pressurised above threshold, held past its free strain by the bundle,
//! using fluid without contributing. (Whether this is the lag Chapman measured cannot be
//! checked from the seed.) The free bladder's volume and energy are evaluated on the sleeve
//! geometry at its own strain `s`, a lumped assumption: the real end caps stay `l0 (1 − ε)`
//! apart, so the lag fluid volume is an estimate, and the end-cap force `P π r²` that a real
//! slack unit still transmits is neglected.
//!
//! What this buys:
//! - force, volume and stored energy are continuous in `P` and `ε` (at `P_lag(ε)`, `F_c = 0`
//!   and `s = ε`);
//! - the energy identity `∫P dV = ∫F dx + ΔU` holds on every quasi-static path (in the lag
//!   regime `P dV = P V'(s) ds = U'(s) ds = dU`);
//! - below the high threshold the HTPMU draws no fluid (the seed's statement);
//! - a one-unit bundle equals its muscle up to the muscle's free strain. Past it, the lone
//!   muscle is slack (0) where fam-model reports `F_c < 0`.
//!
//! This is a lumped (one degree of freedom) model. It does not resolve the free bladder's own
//! axial stiffness or end-cap force; the later post-buckling resistance is a separate option
//! (below). [`LagModel::ContactAtThreshold`] keeps fam-model's rule for comparison (force and
//! volume jump at `P_th` when `ε > 0`).
//!
//! # Options, SEMU, efficiency, inverse dynamics
//!
//! - **Resistive force** ([`ResistiveParams`], off by default so the Chapter III figures stay
//!   comparable): a slack or unpressurised muscle compressed past its own free strain `s`
//!   resists with `−min(k (ε − s), F_buckle)` per muscle, a piecewise-linear post-buckling form
//!   in the spirit of Kim, Mazzoleni & Bryant (Actuators 2021; only its abstract was
//!   available, so the form and numbers are assumptions). Its stored energy is not tracked.
//! - **Active recruitment** ([`RecruitmentState`], used by Chapter IV): recruited units at the
//!   valve pressure, the others vented (0 Pa). PVR is the all-recruited state.
//! - **SEMU** ([`size_semu`], [`Bundle::single_equivalent`]): one muscle with the bundle's
//!   blocked force and free strain at the source pressure, with the lowest-threshold unit's
//!   bladder, material and length, solving `(r0, α0)`; of the two solutions the equations
//!   usually have, the one with the larger braid angle (reasons at [`size_semu`]), sized to
//!   the bundle under its own lag model. It fails with
//!   [`RecruitmentError::NoEquivalentMuscle`] when no such muscle exists.
//! - **Efficiency** of an operating point (load `F` lifted through stroke `x`), both named
//!   ([`OperatingEfficiency`]): [`throttled_efficiency`] `η_thr = F x / (P_source ΔV)`, where
//!   `ΔV` counts only units above threshold, and [`integral_efficiency`]
//!   `η_int = ∫F dx / ∫P dV = F x / (F x + ΔU)`.
//! - **Inverse dynamics** ([`Bundle::inverse_dynamics`]): for a list of cycles `(F_k, x_k)`
//!   with a raised-cosine stroke, the required pressure and the fluid drawn per cycle (vented
//!   to tank on the way down), and the mission efficiencies.
//!
//! Domain: strains from 0 up to the units' common strain-domain end, and finite non-negative
//! gauge pressures. Units must be elastic-bladder muscles of one rest length.
//!
//! # Example
//!
//! A PVR bundle of a 0.5 mm and a 3 mm bladder muscle at 450 kPa:
//!
//! ```
//! use recruitment::{Bundle, UnitRegime};
//!
//! let muscle = |t: f64| format!(r#"{{
//!   "geometry": {{ "initial_length_m": 0.1, "initial_braid_radius_m": 0.006,
//!                  "initial_braid_angle_rad": 0.4363323129985824 }},
//!   "force_law": {{ "kind": "elastic_bladder", "thickness_m": {t}, "youngs_modulus_pa": 1.5e6,
//!                   "poisson_ratio": 0.5, "hoop_prestrain": 0.15, "strain_energy": "hookean" }}
//! }}"#);
//! let json = format!(r#"{{ "source": "example", "params": {{
//!   "lag_model": "slack_braid",
//!   "units": [ {{ "name": "ltpmu", "muscle_count": 1, "muscle": {} }},
//!              {{ "name": "htpmu", "muscle_count": 1, "muscle": {} }} ] }} }}"#,
//!   muscle(0.0005), muscle(0.003));
//! let bundle = Bundle::from_json(&json)?;
//! let [p_low, p_high] = bundle.threshold_pressures_pa()[..] else { unreachable!() };
//! assert!(p_low < 40e3 && p_high > 150e3);
//!
//! // Between the thresholds only the thin-bladder unit works; the other draws no fluid.
//! let state = bundle.evaluate_pvr(0.05, 0.5 * (p_low + p_high))?;
//! assert_eq!(state.units[1].regime, UnitRegime::BelowThreshold);
//! assert_eq!(state.units[1].volume_m3, 0.0);
//!
//! let semu = bundle.single_equivalent(450e3)?;
//! assert!((semu.blocked_force_n / semu.target_blocked_force_n - 1.0).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(rustdoc::broken_intra_doc_links)]

mod bundle;
mod case_study;
mod efficiency;
mod error;
mod inverse;
mod maps;
mod params;
mod semu;
mod solve;
mod unit;

pub use bundle::{Bundle, BundleEval, RecruitmentState};
pub use case_study::CaseStudy;
pub use efficiency::{
    OperatingEfficiency, OperatingPoint, integral_efficiency, throttled_efficiency,
};
pub use error::RecruitmentError;
pub use inverse::{Cycle, CycleResult, HistorySample, Mission, MissionSettings};
pub use maps::{BothReach, Maps, efficiency_map, high_threshold_unit};
pub use params::{BundleParams, LagModel, ResistiveParams, UnitParams};
pub use semu::{SemuSizing, size_semu};
pub use unit::{MotorUnit, UnitEval, UnitRegime};
