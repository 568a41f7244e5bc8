//! Scenario cases and backends shared by the backend benchmarks (`benches/backends.rs`) and
//! the work-precision harness (`benches/work_precision.rs`): each case is a coupled model, its
//! start, end time and tolerances, integrated through any [`Integrator`] on the same
//! [`Coupled`](coupled_sim::Coupled) system, so every backend sees the same right-hand side,
//! Jacobian and event layer.
#![allow(
    clippy::unwrap_used,
    clippy::large_enum_variant,
    clippy::result_large_err,
    dead_code
)]

use coupled_sim::robot::{RobotModel, RobotParams};
use coupled_sim::supply::{
    DemandProfile, DemandStep, PumpOperation, SupplyModel, SupplyScenarioParams, TABLE3_VOLTAGE_V,
};
use coupled_sim::tracking::{Actuator, TrackingCase, TrackingModel};
use dc_motor::DcMotorParams;
use hybrid_ode::{
    Diffsol, HybridSystem, InitialState, IntegrationError, Integrator, IntegratorConfig, Method,
    Stats, Trajectory,
};
use hydraulics::SupplyParams;
use recruitment::BundleParams;

macro_rules! param_file {
    ($name:literal) => {
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/params/",
            $name
        ))
    };
}

const MOTOR_JSON: &str = param_file!("table3_motor.json");
const SUPPLY_JSON: &str = param_file!("table3_supply.json");
const FAM_JSON: &str = param_file!("table3_fam.json");
const LEG_JSON: &str = param_file!("hoeken_leg.json");
const ROBOT_JSON: &str = param_file!("climbing_robot.json");
const CH4_SUPPLY_JSON: &str = param_file!("ch4_supply.json");
const CH4_BUNDLE_JSON: &str = param_file!("ch4_avr_bundle.json");
const CH4_CASE_JSON: &str = param_file!("ch4_tracking.json");

/// The supply start-up of fig05: continuous operation at 8 V from the charge point, to 0.5 s.
pub(crate) const STARTUP_END_S: f64 = 0.5;
/// The intermittent supply run: two on/off cycles of the pressure switch.
pub(crate) const INTERMITTENT_END_S: f64 = 10.0;
/// The relative tolerance the figures use for robot runs (xtask's `ROBOT_RTOL`).
pub(crate) const ROBOT_RTOL: f64 = 1e-7;
/// The relative tolerance of the supply figure (fig05) and tests.
pub(crate) const SUPPLY_RTOL: f64 = 1e-8;
/// The body mass of the sweep point \[kg\]: a point of the Ch. II mass sweep, about 1.6 times
/// the Table 3 robot.
pub(crate) const SWEEP_MASS_KG: f64 = 2.0;

/// A coupled model with its run settings.
pub(crate) enum Model {
    /// A supply scenario integrated to `t_end_s`.
    Supply { model: SupplyModel, t_end_s: f64 },
    /// A climbing-robot run: its gait ends it after the configured number of steps, or at
    /// `max_duration_s`.
    Robot {
        model: RobotModel,
        max_duration_s: f64,
    },
    /// A Ch. IV tracking run from `start` (a state at periodic steady state) to `t_end_s`.
    Tracking {
        model: TrackingModel,
        start: InitialState,
        t_end_s: f64,
    },
}

/// One benchmark case.
pub(crate) struct Case {
    /// Name in bench ids and tables.
    pub(crate) name: &'static str,
    /// The relative tolerance the figures use for it.
    pub(crate) rtol: f64,
    pub(crate) model: Model,
}

impl Case {
    /// The model's default configuration at `rtol` (atol = `rtol` × each state's scale).
    pub(crate) fn config(&self, rtol: f64) -> IntegratorConfig {
        match &self.model {
            Model::Supply { model, .. } => model.default_config(rtol),
            Model::Robot { model, .. } => model.default_config(rtol),
            Model::Tracking { model, .. } => model.default_config(rtol),
        }
    }

    /// Each state's scale (atol / rtol of the default configuration), for scaled errors.
    pub(crate) fn scales(&self) -> Vec<f64> {
        let rtol = 1e-6;
        self.config(rtol).atol.iter().map(|a| a / rtol).collect()
    }

    /// Calls `body` with the case's coupled system (the `HybridSystem` every backend integrates).
    pub(crate) fn with_system<R>(&self, body: impl FnOnce(&dyn HybridSystem) -> R) -> R {
        match &self.model {
            Model::Supply { model, .. } => body(&model.coupled()),
            Model::Robot { model, .. } => body(&model.coupled()),
            Model::Tracking { model, .. } => body(&model.coupled()),
        }
    }

    /// A representative state for right-hand-side and Jacobian benchmarks: time, state and mode
    /// at `t_s` of a diffsol BDF run at the case's tolerance.
    pub(crate) fn state_at(&self, t_s: f64) -> (f64, Vec<f64>, Vec<i32>) {
        let config = self.config(self.rtol);
        let run = match &self.model {
            Model::Supply { model, t_end_s } => Diffsol.integrate(
                &model.coupled(),
                &model.initial_state(),
                *t_end_s,
                &[t_s],
                &config,
            ),
            Model::Robot {
                model,
                max_duration_s,
            } => Diffsol.integrate(
                &model.coupled(),
                &model.initial_state().unwrap(),
                *max_duration_s,
                &[t_s],
                &config,
            ),
            Model::Tracking {
                model,
                start,
                t_end_s,
            } => Diffsol.integrate(&model.coupled(), start, *t_end_s, &[t_s], &config),
        }
        .unwrap();
        let sample = run.samples.into_iter().next().unwrap();
        (sample.t_s, sample.x, sample.mode)
    }

    /// One whole run with `backend` (setup of the coupled system and start included).
    pub(crate) fn run(
        &self,
        backend: &dyn Integrator,
        config: &IntegratorConfig,
    ) -> Result<Trajectory, IntegrationError> {
        match &self.model {
            Model::Supply { model, t_end_s } => {
                let coupled = model.coupled();
                backend.integrate(&coupled, &model.initial_state(), *t_end_s, &[], config)
            }
            Model::Robot {
                model,
                max_duration_s,
            } => {
                let coupled = model.coupled();
                let start = model.initial_state().unwrap();
                backend.integrate(&coupled, &start, *max_duration_s, &[], config)
            }
            Model::Tracking {
                model,
                start,
                t_end_s,
            } => backend.integrate(&model.coupled(), start, *t_end_s, &[], config),
        }
    }
}

fn supply_params() -> SupplyScenarioParams {
    SupplyScenarioParams::from_json(MOTOR_JSON, SUPPLY_JSON, TABLE3_VOLTAGE_V).unwrap()
}

/// fig05's start-up: Table 3 at 8 V, continuous, no demand, 0.5 s.
pub(crate) fn supply_startup() -> Case {
    Case {
        name: "supply_startup",
        rtol: SUPPLY_RTOL,
        model: Model::Supply {
            model: SupplyModel::new(&supply_params()).unwrap(),
            t_end_s: STARTUP_END_S,
        },
    }
}

/// Intermittent operation from 0.915 P_op (motor off) with a constant draw of 0.83 cm³/s,
/// about half the pump flow: off, on, off, on, off within 10 s.
pub(crate) fn supply_intermittent() -> Case {
    let mut p = supply_params();
    p.operation = PumpOperation::Intermittent;
    p.initial_gauge_pressure_pa = Some(0.915 * p.supply.accumulator.precharge_gauge_pressure_pa);
    p.demand = DemandProfile {
        steps: vec![DemandStep {
            start_s: 0.0,
            end_s: 2.0 * INTERMITTENT_END_S,
            flow_m3_per_s: 0.83e-6,
        }],
    };
    Case {
        name: "supply_intermittent",
        rtol: SUPPLY_RTOL,
        model: Model::Supply {
            model: SupplyModel::new(&p).unwrap(),
            t_end_s: INTERMITTENT_END_S,
        },
    }
}

fn robot_params(steps: u32) -> RobotParams {
    let mut p =
        RobotParams::from_json(FAM_JSON, LEG_JSON, MOTOR_JSON, SUPPLY_JSON, ROBOT_JSON).unwrap();
    p.setup.gait.steps = steps;
    p
}

fn robot(params: &RobotParams) -> Model {
    Model::Robot {
        model: RobotModel::new(params).unwrap(),
        max_duration_s: params.setup.gait.max_duration_s,
    }
}

/// The Table 3 robot climbing `steps` steps (1: one climbing step; 10: the ten-step climb).
pub(crate) fn robot_climb(steps: u32) -> Case {
    Case {
        name: if steps == 1 {
            "robot_step"
        } else {
            "robot_climb10"
        },
        rtol: ROBOT_RTOL,
        model: robot(&robot_params(steps)),
    }
}

/// A sweep point: the ten-step climb of a heavier robot ([`SWEEP_MASS_KG`]), one point of the
/// Ch. II mass sweep, at the figures' tolerance.
pub(crate) fn robot_sweep_point() -> Case {
    let mut p = robot_params(10);
    p.setup.body.mass_kg = SWEEP_MASS_KG;
    Case {
        name: "sweep_point_robot_mass",
        rtol: ROBOT_RTOL,
        model: robot(&p),
    }
}

/// One Ch. IV cycle at periodic steady state: the 1+2+4 AVR bundle at the nominal load and
/// frequency with the continuously running pump, started from its state after the case file's
/// settling cycles (integrated once, with diffsol BDF at the case's tolerance) and run for one
/// period, at the tolerance of the Ch. IV figures.
pub(crate) fn tracking_cycle() -> Case {
    let case = TrackingCase::from_json(CH4_CASE_JSON).unwrap();
    let motor = DcMotorParams::from_json(MOTOR_JSON).unwrap();
    let supply = SupplyParams::from_json(CH4_SUPPLY_JSON).unwrap();
    let bundle = sim_core::ParamFile::<BundleParams>::from_json(CH4_BUNDLE_JSON)
        .unwrap()
        .params;
    let params = case
        .params(
            &motor,
            &supply,
            &bundle,
            Actuator::Avr,
            PumpOperation::Continuous,
            case.nominal_load_ratio,
        )
        .unwrap();
    let model = TrackingModel::new(&params).unwrap();
    let rtol = case.cycles.rtol;
    let period_s = params.load.path.period_s();
    let settled_s = period_s * case.cycles.settle_cycles as f64;
    let settle = Diffsol
        .integrate(
            &model.coupled(),
            model.initial_state(),
            settled_s,
            &[],
            &model.default_config(rtol),
        )
        .unwrap();
    let start = InitialState {
        t_s: settle.final_t_s,
        x: settle.final_x,
        mode: settle.final_mode,
    };
    Case {
        name: "ch4_cycle_avr",
        rtol,
        model: Model::Tracking {
            model,
            start,
            t_end_s: settled_s + period_s,
        },
    }
}

/// Every case, cheapest first.
pub(crate) fn all_cases() -> Vec<Case> {
    vec![
        supply_startup(),
        supply_intermittent(),
        robot_climb(1),
        robot_climb(10),
        robot_sweep_point(),
        tracking_cycle(),
    ]
}

/// A backend under comparison: label, integrator, method (ignored by CVODE).
pub(crate) struct Backend {
    pub(crate) label: &'static str,
    pub(crate) integrator: &'static dyn Integrator,
    pub(crate) method: Method,
}

/// diffsol BDF and ESDIRK34, and CVODE with the `cvode` feature.
pub(crate) fn backends() -> Vec<Backend> {
    vec![
        Backend {
            label: "diffsol_bdf",
            integrator: &Diffsol,
            method: Method::Bdf,
        },
        Backend {
            label: "diffsol_esdirk34",
            integrator: &Diffsol,
            method: Method::Esdirk34,
        },
        #[cfg(feature = "cvode")]
        Backend {
            label: "cvode_bdf",
            integrator: &hybrid_ode::Cvode,
            method: Method::Bdf,
        },
    ]
}

/// One line of solver statistics.
pub(crate) fn stats_line(s: &Stats) -> String {
    format!(
        "steps {}, rejected {}, newton iters {}, newton failures {}, rhs evals {}, jacobian \
         evals {}, LU factorisations {}, events {} (time {}, filtered crossings {})",
        s.n_steps,
        s.n_rejected_steps,
        s.n_newton_iters,
        s.n_newton_failures,
        s.n_rhs_evals,
        s.n_jacobian_evals,
        s.n_lu_factorizations,
        s.n_events,
        s.n_time_events,
        s.n_crossings_filtered,
    )
}
