//! The Hoeken leg: parameters, validation over the stroke, and the pose at a crank angle.

use serde::{Deserialize, Serialize};
use sim_core::limits;
use sim_core::{EvalError, ParamError, validate};

/// Samples of the stroke checked at construction (every 0.5° of a 90° stroke).
const ASSEMBLY_SAMPLES: usize = 180;

/// How far past either stop \[rad\] (about 2.9°) [`HoekenLeg::body_rise_with_overtravel`]
/// evaluates the kinematics, and construction checks that the leg assembles.
///
/// A numerical allowance, not a physical one: an integrator that locates the crossing of a stop
/// must be able to evaluate a trial step that ends slightly past it.
pub const OVERTRAVEL_RAD: f64 = 0.05;

/// Which of the two intersections of the coupler and rocker circles is the rocker joint D.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AssemblyBranch {
    /// D lies clockwise of the line from the crank tip C to the rocker pin B
    /// (`(B − C) × (D − C) < 0`); the standard Hoeken leg at θ3 = 0 has D = (2.5L, 2L).
    Clockwise,
    /// The mirror branch, `(B − C) × (D − C) > 0`.
    CounterClockwise,
}

/// Leg geometry, as written in a parameter file (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoekenParams {
    /// Crank $r_3$, from body pin A to the crank tip C \[m\].
    pub crank_m: f64,
    /// Coupler $r_2$, from the crank tip C to the rocker joint D \[m\].
    pub coupler_m: f64,
    /// Rocker $r_1$, from body pin B to the rocker joint D \[m\].
    pub rocker_m: f64,
    /// Body (ground) link $r_4 = |AB|$ \[m\].
    pub ground_m: f64,
    /// Claw position on the coupler line, $\lambda$ in `W = C + λ (D − C)` [-].
    pub claw_ratio: f64,
    /// Muscle moment arm $r_5$ on the crank, `x = r5 sin θ3` \[m\].
    pub moment_arm_m: f64,
    /// Crank angle at the upper stop, $\theta_{3,max}$ \[rad\], in `(0, π/2]`.
    pub max_crank_angle_rad: f64,
    /// Assembly branch of the rocker joint.
    pub branch: AssemblyBranch,
}

impl HoekenParams {
    /// Standard Hoeken proportions on a crank of length `crank_m`: ground 2L, coupler and
    /// rocker 2.5L, claw ratio 2, clockwise branch.
    pub fn standard(crank_m: f64, moment_arm_m: f64, max_crank_angle_rad: f64) -> HoekenParams {
        HoekenParams {
            crank_m,
            coupler_m: 2.5 * crank_m,
            rocker_m: 2.5 * crank_m,
            ground_m: 2.0 * crank_m,
            claw_ratio: 2.0,
            moment_arm_m,
            max_crank_angle_rad,
            branch: AssemblyBranch::Clockwise,
        }
    }
}

/// Positions and derivatives of the leg at one crank angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPose {
    /// Crank angle θ3 \[rad\].
    pub crank_angle_rad: f64,
    /// Crank tip C \[m\].
    pub crank_tip_m: [f64; 2],
    /// Rocker joint D \[m\].
    pub rocker_joint_m: [f64; 2],
    /// Claw W \[m\].
    pub claw_m: [f64; 2],
    /// dW/dθ3 [m/rad].
    pub claw_rate_m_per_rad: [f64; 2],
    /// d²W/dθ3² [m/rad²].
    pub claw_curvature_m_per_rad2: [f64; 2],
    lengths: [f64; 4],
}

impl LegPose {
    /// Residual of Chapman's loop-closure equation (eq. 25) at this pose \[m²\], with his angles
    /// `θ3,C = −θ3` and `θ2 = π − φ`; zero up to rounding for an assembled leg.
    pub fn loop_closure_residual_m2(&self) -> f64 {
        let [r1, r2, r3, r4] = self.lengths;
        let [cx, cy] = self.crank_tip_m;
        let [dx, dy] = self.rocker_joint_m;
        let phi = (dy - cy).atan2(dx - cx);
        let theta2 = std::f64::consts::PI - phi;
        let theta3 = -self.crank_angle_rad;
        r2 * r2 + r3 * r3 + r4 * r4
            - 2.0 * r2 * r3 * (theta2 + theta3).cos()
            - 2.0 * r3 * r4 * theta3.sin()
            - 2.0 * r2 * r4 * theta2.sin()
            - r1 * r1
    }
}

/// A validated leg that assembles over its whole stroke `[0, θ3,max]`, with the body rise
/// strictly increasing along it.
#[derive(Debug, Clone, PartialEq)]
pub struct HoekenLeg {
    params: HoekenParams,
    rest_claw_y_m: f64,
}

impl HoekenLeg {
    /// Validates the lengths and checks assembly over the stroke.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] for a non-positive length or ratio or a stop angle outside
    /// `(0, π/2]`; [`ParamError::Inconsistent`] naming `max_crank_angle_rad` and the first crank
    /// angle at which the linkage cannot assemble, or at which the body rise stops increasing.
    pub fn new(params: HoekenParams) -> Result<HoekenLeg, ParamError> {
        validate::within("crank_m", params.crank_m, limits::LENGTH_M)?;
        validate::within("coupler_m", params.coupler_m, limits::LENGTH_M)?;
        validate::within("rocker_m", params.rocker_m, limits::LENGTH_M)?;
        validate::within("ground_m", params.ground_m, limits::LENGTH_M)?;
        validate::within("claw_ratio", params.claw_ratio, limits::RATIO)?;
        validate::within("moment_arm_m", params.moment_arm_m, limits::LENGTH_M)?;
        validate::positive("max_crank_angle_rad", params.max_crank_angle_rad)?;
        validate::in_closed(
            "max_crank_angle_rad",
            params.max_crank_angle_rad,
            0.0,
            std::f64::consts::FRAC_PI_2,
        )?;
        let mut leg = HoekenLeg {
            params,
            rest_claw_y_m: 0.0,
        };
        let span = params.max_crank_angle_rad + 2.0 * OVERTRAVEL_RAD;
        for i in 0..=ASSEMBLY_SAMPLES {
            let angle = span * i as f64 / ASSEMBLY_SAMPLES as f64 - OVERTRAVEL_RAD;
            let inconsistent = |reason: String| ParamError::Inconsistent {
                name: "max_crank_angle_rad",
                value: params.max_crank_angle_rad,
                reason: format!("at crank angle {angle} rad {reason}"),
            };
            let pose = leg
                .solve(angle)
                .map_err(|e| inconsistent(format!("the leg does not assemble ({e})")))?;
            if pose.claw_rate_m_per_rad[1] >= 0.0 {
                return Err(inconsistent(format!(
                    "the body rise does not increase (dW_y/dθ3 = {} m/rad)",
                    pose.claw_rate_m_per_rad[1]
                )));
            }
        }
        leg.rest_claw_y_m = leg
            .solve(0.0)
            .map_err(|e| ParamError::Inconsistent {
                name: "max_crank_angle_rad",
                value: params.max_crank_angle_rad,
                reason: format!("the leg does not assemble at rest ({e})"),
            })?
            .claw_m[1];
        Ok(leg)
    }

    /// The parameters.
    pub fn params(&self) -> &HoekenParams {
        &self.params
    }

    /// Pose at crank angle `crank_angle_rad` in `[0, θ3,max]`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for an angle outside the stroke.
    pub fn pose(&self, crank_angle_rad: f64) -> Result<LegPose, EvalError> {
        let angle = self.check_angle(crank_angle_rad)?;
        self.solve(angle)
    }

    /// Body rise relative to the claw, Δy(θ3) \[m\], and its derivatives dΔy/dθ3 [m/rad] and
    /// d²Δy/dθ3² [m/rad²].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for an angle outside the stroke.
    pub fn body_rise(&self, crank_angle_rad: f64) -> Result<[f64; 3], EvalError> {
        self.rise_at(self.check_angle(crank_angle_rad)?)
    }

    fn rise_at(&self, angle: f64) -> Result<[f64; 3], EvalError> {
        let pose = self.solve(angle)?;
        Ok([
            self.rest_claw_y_m - pose.claw_m[1],
            -pose.claw_rate_m_per_rad[1],
            -pose.claw_curvature_m_per_rad2[1],
        ])
    }

    /// [`HoekenLeg::body_rise`] on the stroke extended by [`OVERTRAVEL_RAD`] past each stop,
    /// `[−OVERTRAVEL_RAD, θ3,max + OVERTRAVEL_RAD]`, where construction checked that the leg
    /// assembles and rises.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for an angle outside the extended stroke.
    pub fn body_rise_with_overtravel(&self, crank_angle_rad: f64) -> Result<[f64; 3], EvalError> {
        let angle = validate::domain(
            "hoeken_leg",
            "crank_angle_rad",
            crank_angle_rad,
            -OVERTRAVEL_RAD,
            self.params.max_crank_angle_rad + OVERTRAVEL_RAD,
        )?;
        self.rise_at(angle)
    }

    /// Muscle contraction `x = r5 sin θ3` \[m\] and `dx/dθ3 = r5 cos θ3` [m/rad] (eq. 23).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for an angle outside the stroke.
    pub fn contraction(&self, crank_angle_rad: f64) -> Result<[f64; 2], EvalError> {
        let angle = self.check_angle(crank_angle_rad)?;
        let r5 = self.params.moment_arm_m;
        Ok([r5 * angle.sin(), r5 * angle.cos()])
    }

    /// Inverse of [`HoekenLeg::contraction`]: `θ3 = asin(x / r5)` \[rad\].
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a contraction outside `[0, r5 sin θ3,max]`.
    pub fn crank_angle_from_contraction(&self, contraction_m: f64) -> Result<f64, EvalError> {
        let r5 = self.params.moment_arm_m;
        let x = validate::domain(
            "hoeken_leg",
            "contraction_m",
            contraction_m,
            0.0,
            r5 * self.params.max_crank_angle_rad.sin(),
        )?;
        Ok((x / r5).asin())
    }

    /// Inverse of the body rise: the crank angle at which the body has risen `rise_m` \[rad\],
    /// by bisection on the strictly increasing Δy (to 1e-14 rad).
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] for a rise outside `[0, Δy(θ3,max)]`.
    pub fn crank_angle_from_rise(&self, rise_m: f64) -> Result<f64, EvalError> {
        let max = self.params.max_crank_angle_rad;
        let top = self.body_rise(max)?[0];
        let rise = validate::domain("hoeken_leg", "rise_m", rise_m, 0.0, top)?;
        let (mut lo, mut hi) = (0.0, max);
        while hi - lo > 1e-14 {
            let mid = 0.5 * (lo + hi);
            if self.body_rise(mid)?[0] < rise {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(0.5 * (lo + hi))
    }

    /// Largest lateral drift of the claw from its rest position over the stroke \[m\], the
    /// straight-line deviation of the claw path, sampled every `stroke / n_samples`.
    ///
    /// # Errors
    /// [`EvalError::OutOfDomain`] never for a validated leg; kept for a uniform API.
    pub fn straight_line_deviation_m(&self, n_samples: usize) -> Result<f64, EvalError> {
        let n = n_samples.max(1);
        let rest_x = self.pose(0.0)?.claw_m[0];
        let mut worst = 0.0_f64;
        for i in 0..=n {
            let angle = self.params.max_crank_angle_rad * i as f64 / n as f64;
            worst = worst.max((self.pose(angle)?.claw_m[0] - rest_x).abs());
        }
        Ok(worst)
    }

    fn check_angle(&self, crank_angle_rad: f64) -> Result<f64, EvalError> {
        validate::domain(
            "hoeken_leg",
            "crank_angle_rad",
            crank_angle_rad,
            0.0,
            self.params.max_crank_angle_rad,
        )
    }

    /// Closed-form position analysis and its first two derivatives at any angle.
    fn solve(&self, theta: f64) -> Result<LegPose, EvalError> {
        let p = &self.params;
        let (r1, r2, r3, r4) = (p.rocker_m, p.coupler_m, p.crank_m, p.ground_m);
        let (s, c) = theta.sin_cos();
        let tip = [r3 * c, -r3 * s];
        let tip_rate = [-r3 * s, -r3 * c];
        let tip_curv = [-r3 * c, r3 * s];
        let to_b = [-tip[0], r4 - tip[1]];
        let d = (to_b[0] * to_b[0] + to_b[1] * to_b[1]).sqrt();
        let a = (r2 * r2 - r1 * r1 + d * d) / (2.0 * d);
        let h2 = r2 * r2 - a * a;
        // h = 0 is the dead-centre pose where the two branches meet: not an assembled leg.
        if h2.is_nan() || h2 <= 0.0 || d == 0.0 {
            return Err(EvalError::OutOfDomain {
                subsystem: "hoeken_leg",
                quantity: "crank_to_rocker_pin_distance_m",
                value: d,
                range: sim_core::Range {
                    min: sim_core::Bound::Exclusive((r1 - r2).abs()),
                    max: sim_core::Bound::Exclusive(r1 + r2),
                },
            });
        }
        let h = h2.sqrt();
        let u = [to_b[0] / d, to_b[1] / d];
        let n = [-u[1], u[0]];
        let sign = match p.branch {
            AssemblyBranch::Clockwise => -1.0,
            AssemblyBranch::CounterClockwise => 1.0,
        };
        let joint = [
            tip[0] + a * u[0] + sign * h * n[0],
            tip[1] + a * u[1] + sign * h * n[1],
        ];
        // Constraint rows: (D − C)·D' = (D − C)·C' and (D − B)·D' = 0.
        let dc = [joint[0] - tip[0], joint[1] - tip[1]];
        let db = [joint[0], joint[1] - r4];
        let det = dc[0] * db[1] - dc[1] * db[0];
        let solve2 = |rhs0: f64, rhs1: f64| {
            [
                (rhs0 * db[1] - dc[1] * rhs1) / det,
                (dc[0] * rhs1 - rhs0 * db[0]) / det,
            ]
        };
        let joint_rate = solve2(dc[0] * tip_rate[0] + dc[1] * tip_rate[1], 0.0);
        let rel_rate = [joint_rate[0] - tip_rate[0], joint_rate[1] - tip_rate[1]];
        let joint_curv = solve2(
            dc[0] * tip_curv[0] + dc[1] * tip_curv[1]
                - (rel_rate[0] * rel_rate[0] + rel_rate[1] * rel_rate[1]),
            -(joint_rate[0] * joint_rate[0] + joint_rate[1] * joint_rate[1]),
        );
        let lambda = p.claw_ratio;
        let mix = |c: [f64; 2], d: [f64; 2]| {
            [
                (1.0 - lambda) * c[0] + lambda * d[0],
                (1.0 - lambda) * c[1] + lambda * d[1],
            ]
        };
        Ok(LegPose {
            crank_angle_rad: theta,
            crank_tip_m: tip,
            rocker_joint_m: joint,
            claw_m: mix(tip, joint),
            claw_rate_m_per_rad: mix(tip_rate, joint_rate),
            claw_curvature_m_per_rad2: mix(tip_curv, joint_curv),
            lengths: [r1, r2, r3, r4],
        })
    }
}
