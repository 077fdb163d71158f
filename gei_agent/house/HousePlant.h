#pragma once
// The house's own physics for one interval, with the same equations as the planning model
// but driven by ACTUAL inputs; and a rule-based safe controller used when a solve fails.
#include "gei_agent/house/HouseModel.h"

namespace gei::house {

// What the house applies during one interval (interval 1 of a plan).
struct HouseCommand {
  double hvac_setpoint_c = 16.0;
  double hvac_heat_kw = 0.0;    // <= 0 (cooling)
  double battery_kw = 0.0;      // net, charge > 0
  double pv_factor = 1.0;
  double load_factor = 1.0;
};
HouseCommand firstCommand(const HousePlan& plan);

struct PlantStep {
  HouseState next;
  double hvac_kw = 0.0, battery_charge_kw = 0.0, battery_discharge_kw = 0.0;
  double pv_kw = 0.0, load_kw = 0.0, net_kw = 0.0, q_kvar = 0.0;
};

// Advances the plant by one interval (in.size() >= 1; its first interval is used). The
// battery power is clipped to the power, ramp and energy limits (exact, unsmoothed split);
// the HVAC heat flow to its rating.
PlantStep plantStep(const HouseParams& p, const HouseState& s0, const HorizonInputs& in, int j0,
                    const HouseCommand& cmd);

// The command with its battery power trimmed so that the meter shows target_net_kw under
// the interval's actual inputs: a GEI house's battery inverter holds the meter at the
// dispatch between plans, taking the load's and PV's departure from their forecast, as far
// as its power, ramp and energy limits allow (plantStep clips the rest).
HouseCommand trimBatteryToMeter(const HouseParams& p, const HouseState& s0, const HorizonInputs& actual,
                                const HouseCommand& cmd, double target_net_kw);

// Safe rule-based command: HVAC at the warmest supply setpoint, heat flow that holds the
// room inside the band (0.3 K margin), battery ramping to idle, no curtailment.
HouseCommand safeCommand(const HouseParams& p, const HouseState& s0, const HorizonInputs& in, int j0);
// The safe controller simulated over the horizon (forecast inputs).
HousePlan safePlan(const HouseParams& p, const HouseState& s0, const HorizonInputs& in);
// A plan's commands (plan.size() >= 1) applied by the plant from s0 under the forecast: what
// the house would really do following them (clipped to its battery's limits).
HousePlan replayPlan(const HouseParams& p, const HouseState& s0, const HorizonInputs& in, const HousePlan& plan);

// A plan's state at the end of interval 1 (what the plant reaches if it follows the plan
// under the forecast).
HousePlan shiftPlan(const HousePlan& plan);

}  // namespace gei::house
