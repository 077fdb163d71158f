#include "gei_agent/house/GeiHouse.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "gei_agent/house/HousePlant.h"

namespace gei::house {

const char* toString(RangeSource s) {
  switch (s) {
    case RangeSource::kSolved: return "solved";
    case RangeSource::kPreviousShifted: return "previous_shifted";
    case RangeSource::kPassive: return "passive";
  }
  return "passive";
}

const char* toString(OpSource s) {
  switch (s) {
    case OpSource::kSolved: return "solved";
    case OpSource::kRangeTrajectory: return "range_trajectory";
    case OpSource::kPreviousShifted: return "previous_shifted";
    case OpSource::kSafeController: return "safe_controller";
  }
  return "safe_controller";
}

namespace {
bool allFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

GeiHouse::GeiHouse(HouseParams params, DayProfiles profiles, std::uint64_t seed, GeiHouseConfig cfg)
    : p_(std::move(params)), d_(std::move(profiles)), seed_(seed), cfg_(cfg) {
  validateHouseParams(p_, "house " + std::to_string(p_.house_id));
  state_ = initialState(p_);
  solver_ = std::make_unique<NlpSolver>();
}

GeiHouse::~GeiHouse() = default;
GeiHouse::GeiHouse(GeiHouse&&) noexcept = default;
GeiHouse& GeiHouse::operator=(GeiHouse&&) noexcept = default;

HorizonInputs GeiHouse::forecast(SimSeconds t_k) const { return forecastInputs(p_, d_, t_k, cfg_.horizon, cfg_.dt_s); }

GeiHouse::Solved GeiHouse::solve(HouseObjective obj, const HorizonInputs& in, const std::vector<double>* ref,
                                 const HousePlan* guess, NlpPoint* warm) {
  Solved s;
  const HouseProblem hp = buildHouseProblem(p_, state_, in, obj, ref);
  NlpPoint start = warm != nullptr ? shiftPoint(hp, *warm) : NlpPoint{};
  const bool had_warm = !start.x.empty();
  if (!had_warm) start.x = startPoint(hp, p_, state_, in, guess);
  NlpResult r = solver_->solve(hp.model, start);
  if (!(r.status == NlpStatus::kOptimal || r.status == NlpStatus::kAcceptable) && (guess != nullptr || had_warm)) {
    // A poor warm start can mislead the interior point method; retry from the neutral point.
    start = NlpPoint{};
    start.x = startPoint(hp, p_, state_, in, nullptr);
    const int it = r.iterations;
    r = solver_->solve(hp.model, start);
    r.iterations += it;
  }
  s.status = r.status;
  s.iterations = r.iterations;
  const bool converged = r.status == NlpStatus::kOptimal || r.status == NlpStatus::kAcceptable;
  if (warm != nullptr) *warm = NlpPoint{};  // a failed step leaves no warm start behind
  if (!converged) {
    s.message = std::string(toString(r.status)) + " (" + r.message + ")";
    return s;
  }
  if (!allFinite(r.point.x) || !(r.max_violation <= cfg_.feasibility_tol)) {
    s.message = "solution violates the model by " + std::to_string(r.max_violation);
    return s;
  }
  s.plan = extractPlan(hp, r.point.x, in);
  s.ok = true;
  if (warm != nullptr) *warm = r.point;
  return s;
}

bool GeiHouse::fitsNow(const HousePlan& plan, const HorizonInputs& in) const {
  if (plan.net_kw.size() != static_cast<std::size_t>(in.size())) return false;
  const HouseProblem hp = buildHouseProblem(p_, state_, in, HouseObjective::kLowerBound, nullptr);
  const std::vector<double> x = startPoint(hp, p_, state_, in, &plan);
  return NlpEval(hp.model).maxViolation(x.data()) <= 1e-3;
}

FlexRange GeiHouse::estimateRange(SimSeconds t_k) {
  const auto t0 = std::chrono::steady_clock::now();
  const HorizonInputs in = forecast(t_k);
  FlexRange out;
  out.t_k = t_k;
  const bool warm = have_range_ && last_range_.source == RangeSource::kSolved;
  const HousePlan up_guess = warm ? shiftPlan(last_range_.upper_plan) : HousePlan{};
  Solved up = solve(HouseObjective::kUpperBound, in, nullptr, warm ? &up_guess : nullptr, &warm_upper_);
  // The lower bound is cold-started: its linear objective leaves the battery's timing
  // degenerate, and a shifted warm start took 37-77 iterations against ~25 cold (monotone
  // mu) and saved nothing with adaptive mu.
  Solved lo = solve(HouseObjective::kLowerBound, in, nullptr, nullptr, nullptr);
  out.upper_status = up.status;
  out.lower_status = lo.status;
  out.iterations = up.iterations + lo.iterations;
  std::string why;
  if (!up.ok) why += "upper bound: " + up.message + "; ";
  if (!lo.ok) why += "lower bound: " + lo.message + "; ";
  if (up.ok && lo.ok) {
    for (int j = 0; j < cfg_.horizon; ++j) {
      const auto s = static_cast<std::size_t>(j);
      const double gap = up.plan.net_kw[s] - lo.plan.net_kw[s];
      if (gap < -1e-4) {
        why += "inconsistent range at k=" + std::to_string(j + 1) + " (lower above upper by " + std::to_string(-gap) +
               " kW); ";
        break;
      }
    }
  }
  if (why.empty()) {
    out.source = RangeSource::kSolved;
    out.upper_plan = std::move(up.plan);
    out.lower_plan = std::move(lo.plan);
    out.upper_kw = out.upper_plan.net_kw;
    out.lower_kw = out.lower_plan.net_kw;
    // Solver tolerance can leave lower a hair above upper; never publish that.
    for (std::size_t s = 0; s < out.upper_kw.size(); ++s) out.lower_kw[s] = std::min(out.lower_kw[s], out.upper_kw[s]);
  } else if (have_range_ && last_range_.t_k + cfg_.dt_s == t_k && !last_range_.lower_plan.net_kw.empty() &&
             !last_range_.upper_plan.net_kw.empty()) {
    // The previous range's trajectories shifted and replayed through the plant from the
    // state now: what following them would really meter (a battery trimmed onto its floor
    // does not discharge as the shifted plan says).
    out.source = RangeSource::kPreviousShifted;
    out.message = why;
    out.lower_plan = replayPlan(p_, state_, in, shiftPlan(last_range_.lower_plan));
    out.upper_plan = replayPlan(p_, state_, in, shiftPlan(last_range_.upper_plan));
    out.lower_kw = out.lower_plan.net_kw;
    out.upper_kw = out.upper_plan.net_kw;  // ordered per interval below
  } else {
    out.source = RangeSource::kPassive;
    out.message = why;
    const HousePlan safe = safePlan(p_, state_, in);
    out.lower_plan = safe;
    out.upper_plan = safe;
    out.lower_kw = safe.net_kw;
    out.upper_kw = safe.net_kw;
  }
  if (!allFinite(out.lower_kw) || !allFinite(out.upper_kw) ||
      out.lower_kw.size() != static_cast<std::size_t>(cfg_.horizon) || out.upper_kw.size() != out.lower_kw.size()) {
    // Last line of defence: a degenerate range at the safe controller's trajectory.
    const HousePlan safe = safePlan(p_, state_, in);
    out.source = RangeSource::kPassive;
    out.message += "non-finite fallback replaced by the safe controller; ";
    out.lower_plan = out.upper_plan = safe;
    out.lower_kw = out.upper_kw = safe.net_kw;
  }
  // Every branch's bounds ordered per interval (replayed trajectories may cross).
  for (std::size_t s = 0; s < out.upper_kw.size(); ++s) {
    if (out.lower_kw[s] > out.upper_kw[s]) std::swap(out.lower_kw[s], out.upper_kw[s]);
  }
  out.solve_ms = msSince(t0);
  last_range_ = out;
  have_range_ = true;
  return out;
}

DispatchCheck GeiHouse::validateDispatch(const std::vector<double>* dispatch_kw, const FlexRange& range) {
  DispatchCheck c;
  if (dispatch_kw == nullptr) {
    c.reason = "no dispatch";
    return c;
  }
  const auto& d = *dispatch_kw;
  if (d.size() != range.lower_kw.size()) {
    c.reason = "wrong length " + std::to_string(d.size()) + ", expected " + std::to_string(range.lower_kw.size());
    return c;
  }
  c.ref_kw.resize(d.size());
  double worst = 0.0;  // the largest clip beyond the tolerance
  for (std::size_t s = 0; s < d.size(); ++s) {
    if (!std::isfinite(d[s])) {
      c.ref_kw.clear();
      c.reason = "non-finite value at k=" + std::to_string(s + 1);
      return c;
    }
    const double lo = range.lower_kw[s], up = range.upper_kw[s];
    const double tol = 0.5 + 0.1 * (up - lo);
    if (d[s] < lo - tol || d[s] > up + tol) {
      c.ref_kw.clear();
      c.reason = "value " + std::to_string(d[s]) + " kW at k=" + std::to_string(s + 1) + " far outside [" +
                 std::to_string(lo) + ", " + std::to_string(up) + "]";
      return c;
    }
    c.ref_kw[s] = std::clamp(d[s], lo, up);
    // Beyond the solver's feasibility tolerance: a real clip, not the MILP's rounding.
    const double by = std::abs(c.ref_kw[s] - d[s]);
    if (by > kClipToleranceKw && by > worst) {
      worst = by;
      c.reason = "k=" + std::to_string(s + 1) + " by " + std::to_string(by) + " kW";
    }
  }
  c.verdict = worst > 0.0 ? DispatchCheck::Verdict::kClipped : DispatchCheck::Verdict::kOk;
  return c;
}

MeterSample GeiHouse::operate(SimSeconds t_k, bool served, const std::vector<double>* dispatch_kw) {
  const auto t0 = std::chrono::steady_clock::now();
  const HorizonInputs in = forecast(t_k);
  MeterSample out;
  out.t_k = t_k;
  HouseLogRow row;
  row.house_id = p_.house_id;
  row.t_s = t_k;
  row.served = served;
  row.dispatch_kw = NAN;

  // The range this dispatch answers: this step's, or a fresh one if the caller skipped it.
  if (!have_range_ || last_range_.t_k != t_k) estimateRange(t_k);
  const FlexRange& range = last_range_;
  row.range_source = toString(range.source);
  row.range_lower_kw = range.lower_kw.front();
  row.range_upper_kw = range.upper_kw.front();

  bool track = false;
  DispatchCheck check;
  if (served) {
    check = validateDispatch(dispatch_kw, range);
    if (check.verdict == DispatchCheck::Verdict::kRejected) {
      row.dispatch_status = "rejected: " + check.reason;
    } else {
      track = true;
      row.dispatch_status = check.verdict == DispatchCheck::Verdict::kOk ? "ok" : "clipped " + check.reason;
      row.dispatch_kw = check.ref_kw.front();
    }
  } else {
    row.dispatch_status = "none";
  }
  row.mode = track ? "track" : "min_consumption";

  const HousePlan guess = have_op_plan_ ? shiftPlan(last_op_plan_) : HousePlan{};
  // A dispatch equal to one of the range's trajectories (the MPC often dispatches at a
  // bound): that trajectory tracks it exactly and is already solved.
  const bool range_solved = range.source == RangeSource::kSolved;
  auto follows = [&](const std::vector<double>& bound) {
    if (!track || bound.size() != check.ref_kw.size()) return false;
    for (size_t j = 0; j < bound.size(); ++j)
      if (std::abs(check.ref_kw[j] - bound[j]) > 1e-5) return false;
    return true;
  };
  Solved op;
  if (range_solved && (follows(range.lower_kw) || follows(range.upper_kw))) {
    const bool lower = follows(range.lower_kw);
    op.ok = true;
    op.status = lower ? range.lower_status : range.upper_status;
    op.plan = lower ? range.lower_plan : range.upper_plan;
    warm_op_ = NlpPoint{};
  } else if (!track && range_solved) {
    // GEI_model with beta_GEI = 0 IS the lower-bound problem (same state, same forecast):
    // its solution from this step's range estimate is reused, not solved again.
    op.ok = true;
    op.status = range.lower_status;
    op.plan = range.lower_plan;
    warm_op_ = NlpPoint{};
  } else {
    op = solve(track ? HouseObjective::kTrack : HouseObjective::kLowerBound, in, track ? &check.ref_kw : nullptr,
               have_op_plan_ ? &guess : nullptr, track ? &warm_op_ : nullptr);
  }
  out.status = op.status;
  if (op.ok) {
    out.plan = std::move(op.plan);
    out.source = OpSource::kSolved;
  } else if (track && (range_solved || range.source == RangeSource::kPreviousShifted) &&
             !range.lower_plan.net_kw.empty() && !range.upper_plan.net_kw.empty()) {
    // Tracking failed: of the range's two trajectories (solved, or replayed through the
    // plant), the one nearer the dispatch now.
    const double ref = check.ref_kw.front();
    const bool lower = std::abs(range.lower_plan.net_kw.front() - ref) <= std::abs(range.upper_plan.net_kw.front() - ref);
    out.plan = lower ? range.lower_plan : range.upper_plan;
    out.source = OpSource::kRangeTrajectory;
  } else {
    // Fallback: the previous plan shifted if it still fits the current state and
    // forecast, else the safe controller.
    const bool shifted_ok = have_op_plan_ && fitsNow(guess, in);
    out.plan = shifted_ok ? guess : safePlan(p_, state_, in);
    out.source = shifted_ok ? OpSource::kPreviousShifted : OpSource::kSafeController;
  }
  row.op_source = toString(out.source);

  const HorizonInputs actual = actualInputs(p_, d_, t_k, cfg_.dt_s, seed_);
  HouseCommand cmd = firstCommand(out.plan);
  if (track) cmd = trimBatteryToMeter(p_, state_, actual, cmd, check.ref_kw.front());
  const PlantStep st = plantStep(p_, state_, actual, 0, cmd);
  state_ = st.next;
  last_op_plan_ = out.plan;
  have_op_plan_ = out.source == OpSource::kSolved || out.source == OpSource::kRangeTrajectory;
  out.p_kw = st.net_kw;
  out.q_kvar = st.q_kvar;

  row.room_temp_c = st.next.room_temp_c;
  row.wall_temp_c = st.next.wall_temp_c;
  row.hvac_setpoint_c = out.plan.hvac_setpoint_c.front();
  row.hvac_heat_kw = out.plan.hvac_heat_kw.front();
  row.hvac_kw = st.hvac_kw;
  row.battery_charge_kw = st.battery_charge_kw;
  row.battery_discharge_kw = st.battery_discharge_kw;
  row.battery_energy_kwh = st.next.battery_energy_kwh;
  row.pv_kw = st.pv_kw;
  row.load_kw = st.load_kw;
  row.net_kw = st.net_kw;
  row.q_kvar = st.q_kvar;
  row.planned_net_kw = out.plan.net_kw.front();
  row.iterations = range.iterations + op.iterations;
  row.solve_ms = range.solve_ms + msSince(t0);
  out.log = row;
  log_.push_back(row);
  return out;
}

}  // namespace gei::house
