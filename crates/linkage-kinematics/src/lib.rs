//! Kinematics of the climbing robot's Hoeken-linkage leg (dissertation eqs. 23–25, and
//! `shared/docs/model-reconstruction.md` §1.8).
//!
//! Each leg is a four-bar linkage on the robot body: the crank `r3` is pinned at body pin A and
//! driven by the muscle through the moment arm `r5`; the coupler `r2` joins the crank tip C to
//! the rocker joint D; the rocker `r1` is pinned at body pin B, with `r4 = |AB|` the body
//! (ground) link. The claw W is the coupler point `W = C + λ (D − C)`, pinned to the wall while
//! the leg is active, so the body moves relative to the claw.
//!
//! Frame (body-fixed): A = (0, 0), B = (0, r4); the crank angle θ3 is measured from the
//! horizontal and θ3 ≥ 0 turns the crank away from B:
//!
//! ```text
//! C(θ3) = r3 (cos θ3, −sin θ3)
//! D     = C + a u ∓ h n,   d = |B − C|,  a = (r2² − r1² + d²)/(2d),  h = sqrt(r2² − a²),
//!         u = (B − C)/d,   n = (−u_y, u_x)                    (closed-form circle intersection)
//! W     = C + λ (D − C)
//! x(θ3) = r5 sin θ3                                          (muscle contraction, eq. 23)
//! Δy(θ3) = W_y(0) − W_y(θ3)                                  (body rise relative to the claw)
//! ```
//!
//! The sign in front of `h` selects the assembly branch ([`AssemblyBranch`]). The derivatives of
//! D follow from differentiating the two circle constraints, `(D − C)·(D' − C') = 0` and
//! `(D − B)·D' = 0` (and once more for D''), a 2 × 2 linear solve, so `Δy'` and `Δy''` are exact.
//!
//! Chapman's loop-closure equation (eq. 25),
//! `r1² = r2² + r3² + r4² − 2 r2 r3 cos(θ2 + θ3) − 2 r3 r4 sin θ3 − 2 r2 r4 sin θ2`,
//! is written in a mirrored frame; with his angles `θ3,C = −θ3` and `θ2 = π − φ` (φ the
//! coupler's direction C → D in this frame) it holds identically
//! ([`LegPose::loop_closure_residual_m2`]).
//!
//! Standard Hoeken proportions ([`HoekenParams::standard`]): crank L, ground 2L, coupler and
//! rocker 2.5L, claw at twice the crank-tip-to-rocker distance (λ = 2); the claw then moves on a
//! nearly straight line (lateral drift below 1 % of L over 90° of crank).
//!
//! # Example
//!
//! ```
//! use linkage_kinematics::{HoekenLeg, HoekenParams};
//!
//! // Crank 20 mm, moment arm 30 mm, upper stop at 75°.
//! let leg = HoekenLeg::new(HoekenParams::standard(0.02, 0.03, 75f64.to_radians()))?;
//! let [rise_m, rise_per_rad_m, _] = leg.body_rise(75f64.to_radians())?;
//! assert!((rise_m - 0.033).abs() < 1e-4); // 1.651 L of body rise per step
//! let [x_m, _] = leg.contraction(75f64.to_radians())?;
//! assert!((x_m - 0.03 * 75f64.to_radians().sin()).abs() < 1e-15);
//! assert!(rise_per_rad_m > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod leg;

pub use leg::{AssemblyBranch, HoekenLeg, HoekenParams, LegPose, OVERTRAVEL_RAD};
