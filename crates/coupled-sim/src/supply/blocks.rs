//! The supply's blocks and wiring, shared by every scenario built on it, and its own terms of
//! a named ledger.

use dc_motor::DcMotor;
use hydraulics::{FlowJunction, MuscleDemand, PressureCompensator, Supply, VariablePump};
use sim_core::EnergyAccounting;

use super::SupplyLedger;
use crate::{Assembly, AssemblyBuilder, BlockId, ExternalId, LedgerEntry};

/// The block ids of the supply assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SupplyBlocks {
    /// DC motor (`"motor"`).
    pub motor: BlockId,
    /// Pump (`"pump"`).
    pub pump: BlockId,
    /// Accumulator (`"accumulator"`).
    pub accumulator: BlockId,
    /// Relief valve (`"relief"`).
    pub relief: BlockId,
    /// Flow junction at the accumulator node (`"junction"`).
    pub junction: BlockId,
    /// What draws from the accumulator node (`"demand"`, the muscle demand through the supply
    /// line, unless a scenario adds another consumer).
    pub demand: BlockId,
    /// The motor's voltage input (external: the scenario drives it).
    pub voltage: ExternalId,
    /// Whether `demand` draws through the supply line (then the hydraulic work delivered is its
    /// `hydraulic_work` meter channel; without a line, the consumer's input at the accumulator
    /// pressure).
    line: bool,
}

/// The pump of a supply assembly ([`SupplyBlocks::add_with`]).
#[derive(Debug, Clone)]
pub(crate) enum PumpKind {
    /// The supply's fixed-displacement pump (eq. 22).
    Fixed,
    /// A variable-displacement pump (`"pump"`) whose displacement fraction a pressure
    /// compensator (`"compensator"`, added right after it) sets from the accumulator pressure.
    Variable(VariablePump, PressureCompensator),
}

/// What draws from the accumulator node of a supply assembly, and how it is fed
/// ([`SupplyBlocks::add_with`]).
#[derive(Debug, Clone)]
pub(crate) struct Consumer<C> {
    name: &'static str,
    block: C,
    pressure_input: &'static str,
    draw_output: &'static str,
    line: bool,
}

impl Consumer<MuscleDemand> {
    /// The muscle demand through the supply line (eqs. 18–19), `"demand"`: fed the
    /// accumulator pressure and the pump flow, it meters the hydraulic work at the muscle inlet
    /// (its `hydraulic_work` channel). Its `demand_flow` input is left to the caller.
    pub(crate) fn line(supply: &Supply) -> Consumer<MuscleDemand> {
        Consumer {
            name: "demand",
            block: MuscleDemand::new(supply.line().clone()),
            pressure_input: "accumulator_gauge_pressure",
            draw_output: "flow",
            line: true,
        }
    }
}

impl<C> Consumer<C> {
    /// `block`, named `name`, fed straight from the accumulator with no supply line: its input
    /// `pressure_input` reads the accumulator pressure, its output `draw_output` is the flow it
    /// draws [m³/s], and the hydraulic work delivered is its input power (at the accumulator
    /// pressure).
    pub(crate) fn direct(
        name: &'static str,
        block: C,
        pressure_input: &'static str,
        draw_output: &'static str,
    ) -> Consumer<C> {
        Consumer {
            name,
            block,
            pressure_input,
            draw_output,
            line: false,
        }
    }
}

impl SupplyBlocks {
    /// Adds the supply's six blocks to `b` and wires them as in the module docs, except the
    /// demand's `demand_flow` input, which the caller drives (an external input here, the
    /// muscles of the climbing robot in [`crate::robot`]). The motor voltage is declared
    /// external ([`SupplyBlocks::voltage`]).
    pub(crate) fn add(b: &mut AssemblyBuilder, motor: &DcMotor, supply: &Supply) -> SupplyBlocks {
        Self::add_with(b, motor, supply, PumpKind::Fixed, Consumer::line(supply)).0
    }

    /// [`SupplyBlocks::add`] with a choice of pump and consumer: adds motor, pump
    /// (and compensator), accumulator, relief, junction and the consumer (its id in `demand`)
    /// to `b` in this order, declares the motor voltage external ([`SupplyBlocks::voltage`])
    /// and wires them; returns the ids and the compensator's, if any.
    pub(crate) fn add_with<C: EnergyAccounting + 'static>(
        b: &mut AssemblyBuilder,
        motor: &DcMotor,
        supply: &Supply,
        pump: PumpKind,
        consumer: Consumer<C>,
    ) -> (SupplyBlocks, Option<BlockId>) {
        let m = b.add("motor", motor.clone());
        let voltage = b.external(m, "voltage");
        let (pump, compensator) = match pump {
            PumpKind::Fixed => (b.add("pump", supply.pump().clone()), None),
            PumpKind::Variable(pump, compensator) => {
                (b.add("pump", pump), Some(b.add("compensator", compensator)))
            }
        };
        let blocks = SupplyBlocks {
            motor: m,
            pump,
            accumulator: b.add("accumulator", supply.accumulator().clone()),
            relief: b.add("relief", supply.relief().clone()),
            junction: b.add("junction", FlowJunction),
            demand: b.add(consumer.name, consumer.block),
            voltage,
            line: consumer.line,
        };
        let SupplyBlocks {
            accumulator: a,
            relief,
            junction: j,
            demand: d,
            ..
        } = blocks;
        let draw = consumer.draw_output;
        b.connect(m, "shaft_speed", pump, "shaft_speed");
        b.connect(pump, "shaft_torque", m, "load_torque");
        b.connect(a, "gauge_pressure", pump, "pressure_rise");
        b.connect(a, "gauge_pressure", relief, "inlet_gauge_pressure");
        b.connect(a, "gauge_pressure", d, consumer.pressure_input);
        b.connect(pump, "flow", j, "inflow");
        if consumer.line {
            b.connect(pump, "flow", d, "pump_flow");
        }
        b.connect(relief, "relief_flow", j, "outflow");
        b.connect(d, draw, j, "outflow");
        b.connect(j, "net_inflow", a, "net_inflow");
        if let Some(c) = compensator {
            b.connect(a, "gauge_pressure", c, "gauge_pressure");
            b.connect(c, "displacement_fraction", pump, "displacement_fraction");
        }
        (blocks, compensator)
    }

    /// Global indices of the armature current and the shaft speed in `assembly`'s states.
    pub(crate) fn motor_indices(&self, assembly: &Assembly) -> (usize, usize) {
        (
            assembly.state_index(self.motor, 0),
            assembly.state_index(self.motor, 1),
        )
    }

    /// Absolute-tolerance scales of `assembly`'s states for relative tolerance `rtol`: `rtol`
    /// times 500 rad/s for the shaft speed and the charge gas volume of `supply` for the gas
    /// volume, `rtol` (1 A, ...) for every other state.
    pub(crate) fn state_scales(&self, assembly: &Assembly, supply: &Supply, rtol: f64) -> Vec<f64> {
        let mut model = vec![rtol; assembly.n_states()];
        let (_, w) = self.motor_indices(assembly);
        model[w] = rtol * 500.0;
        model[assembly.state_index(self.accumulator, 0)] =
            rtol * supply.accumulator().params().precharge_gas_volume_m3;
        model
    }

    /// The supply's own terms between two full coupled states, from the generic per-block
    /// ledger `entries` of the same run; `compensator` is the second id [`SupplyBlocks::add_with`]
    /// returned.
    pub(crate) fn terms(
        &self,
        compensator: Option<BlockId>,
        assembly: &Assembly,
        motor: &DcMotor,
        entries: &[LedgerEntry],
        x_start: &[f64],
        x_end: &[f64],
    ) -> SupplyTerms {
        let entry = |id: BlockId| &entries[id.0];
        let motor_loss = |name: &str| channel_j(entry(self.motor), name);
        let half_sq = |block: BlockId, k: usize, c: f64| {
            let idx = assembly.state_index(block, k);
            0.5 * c * (x_end[idx] * x_end[idx] - x_start[idx] * x_start[idx])
        };
        let p = motor.params();
        let ids = [self.motor, self.pump]
            .into_iter()
            .chain(compensator)
            .chain([self.accumulator, self.relief, self.junction, self.demand]);
        let consumer = entry(self.demand);
        SupplyTerms {
            electrical_input_j: entry(self.motor).input_j,
            copper_loss_j: motor_loss("copper_loss"),
            viscous_loss_j: motor_loss("viscous_loss"),
            coulomb_loss_j: motor_loss("coulomb_loss"),
            pump_loss_j: entry(self.pump).dissipated_j,
            relief_loss_j: entry(self.relief).dissipated_j,
            inductor_stored_change_j: half_sq(self.motor, 0, p.armature_inductance_h),
            rotor_stored_change_j: half_sq(self.motor, 1, p.rotor_inertia_kg_m2),
            gas_stored_change_j: entry(self.accumulator).stored_change_j,
            metered_work_j: if self.line {
                channel_j(consumer, "hydraulic_work")
            } else {
                consumer.input_j
            },
            event_loss_j: ids.map(|id| entry(id).event_loss_j).sum(),
        }
    }

    /// The named supply ledger between two full coupled states, from the generic per-block
    /// ledger `entries` of the same run.
    pub(crate) fn ledger(
        &self,
        assembly: &Assembly,
        motor: &DcMotor,
        entries: Vec<LedgerEntry>,
        x_start: &[f64],
        x_end: &[f64],
    ) -> SupplyLedger {
        let t = self.terms(None, assembly, motor, &entries, x_start, x_end);
        let demand = &entries[self.demand.0];
        let mut ledger = SupplyLedger {
            electrical_input_j: t.electrical_input_j,
            copper_loss_j: t.copper_loss_j,
            viscous_loss_j: t.viscous_loss_j,
            coulomb_loss_j: t.coulomb_loss_j,
            pump_loss_j: t.pump_loss_j,
            relief_loss_j: t.relief_loss_j,
            line_loss_j: demand.dissipated_j,
            line_kinetic_flux_j: demand.output_j - t.metered_work_j,
            inductor_stored_change_j: t.inductor_stored_change_j,
            rotor_stored_change_j: t.rotor_stored_change_j,
            gas_stored_change_j: t.gas_stored_change_j,
            hydraulic_work_delivered_j: t.metered_work_j,
            event_loss_j: t.event_loss_j,
            residual_j: 0.0,
            blocks: Vec::new(),
        };
        ledger.residual_j = residual_j(ledger.electrical_input_j, &ledger.terms());
        ledger.blocks = entries;
        ledger
    }
}

/// The supply's own terms of a ledger \[J\] ([`SupplyBlocks::terms`]), shared by the supply,
/// robot and tracking ledgers; see [`SupplyLedger`] for each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SupplyTerms {
    pub(crate) electrical_input_j: f64,
    pub(crate) copper_loss_j: f64,
    pub(crate) viscous_loss_j: f64,
    pub(crate) coulomb_loss_j: f64,
    pub(crate) pump_loss_j: f64,
    pub(crate) relief_loss_j: f64,
    pub(crate) inductor_stored_change_j: f64,
    pub(crate) rotor_stored_change_j: f64,
    pub(crate) gas_stored_change_j: f64,
    /// The hydraulic work delivered $\int P Q_m\,dt$, `P` the muscle-inlet pressure behind a
    /// supply line (the demand's `hydraulic_work` channel), the accumulator's without one (the
    /// consumer's input).
    pub(crate) metered_work_j: f64,
    /// The event losses of the supply's blocks (and the compensator's).
    pub(crate) event_loss_j: f64,
}

/// Channel `name` of a ledger entry \[J\]; NaN, visible in every ledger sum, if the block lacks
/// it (the supply's blocks always declare the channels read here).
pub(crate) fn channel_j(entry: &LedgerEntry, name: &str) -> f64 {
    entry.channel_j(name).unwrap_or(f64::NAN)
}

/// What `input_j` leaves unexplained by the named right-hand-side `terms` of a ledger \[J\].
pub(crate) fn residual_j(input_j: f64, terms: &[(&'static str, f64)]) -> f64 {
    let explained: f64 = terms.iter().map(|(_, v)| v).sum();
    input_j - explained
}
