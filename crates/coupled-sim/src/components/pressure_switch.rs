//! Intermittent pumping as a component: a hysteresis pressure switch on the accumulator
//! pressure drives the motor voltage.

use hybrid_ode::{Crossing, EventAction};
use hydraulics::{Accumulator, MotorSwitch, PressureSwitch};
use sim_core::EvalError;

use crate::ExternalId;
use crate::scenario::{
    Component, Context, GuardId, InputId, LocalEvent, ModeSlot, ResetContext, ScenarioBuilder,
    ScenarioError,
};

/// The motor voltage through a [`PressureSwitch`]: `voltage_v` while on, 0 V while off (the
/// switch shorts the armature, so the back-EMF brakes the rotor).
///
/// Mode slot `motor` (a [`MotorSwitch`] code); guard `switch`
/// ([`PressureSwitch::guard_pa`] of the accumulator gauge pressure, falling crossings only, so
/// the hysteresis band cannot chatter). The reset toggles the switch rather than re-testing
/// the pressure, which the root finder locates only to its tolerance. The switch starts on if
/// the initial pressure is at or below $P_{low}$, else off.
#[derive(Debug, Clone)]
pub struct PressureSwitchControl {
    switch: PressureSwitch,
    accumulator: Accumulator,
    gas_index: usize,
    voltage_v: f64,
    slot: ModeSlot,
    guard: GuardId,
    input: InputId,
}

impl PressureSwitchControl {
    /// Adds the switch as component `name`: it drives the external input `voltage` from the
    /// pressure of `accumulator` (gas volume at state `gas_index`), starting in the state the
    /// switch takes at `initial_gauge_pressure_pa`. Returns its mode slot.
    ///
    /// # Errors
    /// A [`ScenarioError`] from the builder (a duplicate name, an input driven twice).
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        builder: &mut ScenarioBuilder,
        name: &str,
        switch: PressureSwitch,
        accumulator: Accumulator,
        gas_index: usize,
        voltage: ExternalId,
        voltage_v: f64,
        initial_gauge_pressure_pa: f64,
    ) -> Result<ModeSlot, ScenarioError> {
        let mut d = builder.component(name)?;
        let initial = switch.initial_state(initial_gauge_pressure_pa);
        let slot = d.mode_slot("motor", initial.code())?;
        let guard = d.guard("switch", Crossing::Falling)?;
        let input = d.input(voltage)?;
        d.finish(PressureSwitchControl {
            switch,
            accumulator,
            gas_index,
            voltage_v,
            slot,
            guard,
            input,
        });
        Ok(slot)
    }

    fn state(&self, mode: &[i32]) -> MotorSwitch {
        MotorSwitch::from_code(self.slot.get(mode)).unwrap_or(MotorSwitch::Off)
    }
}

impl Component for PressureSwitchControl {
    fn inputs(&self, _t_s: f64, mode: &[i32], inputs: &mut crate::scenario::Inputs<'_>) {
        let v = self
            .switch
            .motor_voltage_v(self.state(mode), self.voltage_v);
        inputs.set(self.input, v);
    }

    fn guards(&self, cx: &Context<'_>, g: &mut [f64]) -> Result<(), EvalError> {
        let p = self.accumulator.gauge_pressure_pa(cx.x[self.gas_index])?;
        g[self.guard.local()] = self.switch.guard_pa(self.state(cx.mode), p);
        Ok(())
    }

    fn reset(
        &self,
        event: LocalEvent,
        cx: &mut ResetContext<'_>,
    ) -> Result<EventAction, EvalError> {
        if event == LocalEvent::Guard(self.guard) {
            let next = match self.state(cx.mode) {
                MotorSwitch::On => MotorSwitch::Off,
                MotorSwitch::Off => MotorSwitch::On,
            };
            self.slot.set(cx.mode, next.code());
        }
        Ok(EventAction::Continue)
    }
}
