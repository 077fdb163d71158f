#pragma once
// One house with Grid Edge Intelligence, as its agent process drives it each step k:
//   phase 2: estimateRange(t_k)  -> FlexRange (lower[N], upper[N] net kW, consumption > 0)
//   phase 4: operate(t_k, served, dispatch) -> MeterSample (net P, Q drawn in [t_k, t_k+dt))
// Private state (thermal nodes, battery) evolves with the same model as the plan but with
// the actual load and PV. Plain C++, no DDS.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/core/SimTime.h"
#include "common/io/Checkpoint.h"
#include "common/profiles/DayProfiles.h"
#include "gei_agent/house/HouseLog.h"
#include "gei_agent/house/HouseModel.h"
#include "gei_agent/house/HouseParams.h"
#include "gei_agent/house/NlpSolver.h"

namespace gei::house {

// The day's weather and load shape are shared with grid_sim and the utility (common/profiles).
using profiles::DayProfiles;
using profiles::loadDayProfiles;

struct GeiHouseConfig {
  int horizon = 12;          // N
  SimSeconds dt_s = 900;     // 15 min
  double feasibility_tol = 1e-5;  // max bound/row violation accepted from a solve
};

enum class RangeSource { kSolved, kPreviousShifted, kPassive };
const char* toString(RangeSource s);

struct FlexRange {
  SimSeconds t_k = 0;
  std::vector<double> lower_kw, upper_kw;  // N values, lower <= upper, never NaN
  RangeSource source = RangeSource::kPassive;
  bool fallback() const { return source != RangeSource::kSolved; }
  std::string message;                     // why a fallback was used
  HousePlan lower_plan, upper_plan;        // the two sum-optimal trajectories
  NlpStatus lower_status = NlpStatus::kFailed, upper_status = NlpStatus::kFailed;
  int iterations = 0;
  double solve_ms = 0.0;
};

// kRangeTrajectory: the tracking solve failed and the range's lower or upper trajectory
// (whichever starts nearer the dispatch) is applied instead.
enum class OpSource { kSolved, kRangeTrajectory, kPreviousShifted, kSafeController };
const char* toString(OpSource s);

struct DispatchCheck {
  enum class Verdict { kOk, kClipped, kRejected } verdict = Verdict::kRejected;
  std::vector<double> ref_kw;  // the dispatch to track (clipped into the range) when not rejected
  std::string reason;
};

struct MeterSample {
  SimSeconds t_k = 0;
  double p_kw = 0.0;    // net active power drawn during [t_k, t_k + dt)
  double q_kvar = 0.0;  // reactive, see reactiveKvar()
  HousePlan plan;       // the operation plan whose interval 1 was applied
  OpSource source = OpSource::kSafeController;
  NlpStatus status = NlpStatus::kFailed;
  HouseLogRow log;
};

inline constexpr double kClipToleranceKw = 1e-6;

class GeiHouse {
 public:
  // Throws gei::InputError if the parameters are outside physical ranges.
  GeiHouse(HouseParams params, DayProfiles profiles, std::uint64_t seed, GeiHouseConfig cfg = {});
  ~GeiHouse();
  GeiHouse(GeiHouse&&) noexcept;
  GeiHouse& operator=(GeiHouse&&) noexcept;

  FlexRange estimateRange(SimSeconds t_k);
  // served = energized and dispatched; dispatch_kw may be null (then: minimize consumption).
  MeterSample operate(SimSeconds t_k, bool served, const std::vector<double>* dispatch_kw);

  // Wrong length, non-finite, or further than tol outside [lower, upper] -> rejected;
  // slightly outside -> clipped into the range. tol = 0.5 kW + 10 % of the range width.
  // Only a clip of more than kClipToleranceKw counts (the MILP meets its rows to 1e-6);
  // the reason names the interval and the amount of the largest.
  static DispatchCheck validateDispatch(const std::vector<double>* dispatch_kw, const FlexRange& range);

  const HouseParams& params() const { return p_; }
  const HouseState& state() const { return state_; }
  void setState(const HouseState& s) { state_ = s; }
  const GeiHouseConfig& config() const { return cfg_; }
  const std::vector<HouseLogRow>& log() const { return log_; }
  // Everything a later step depends on: the state, the last range and operation plans,
  // the solvers' warm starts (GeiHouseCheckpoint.cpp). The log is the agent's to keep.
  void saveCheckpoint(io::CheckpointWriter& w) const;
  // Throws gei::InputError when the checkpoint is not one of this house's.
  void restoreCheckpoint(const io::CheckpointReader& r);
  // The paper's forecast inputs for the horizon starting at t_k.
  HorizonInputs forecast(SimSeconds t_k) const;

 private:
  struct Solved {
    bool ok = false;
    HousePlan plan;
    NlpStatus status = NlpStatus::kFailed;
    int iterations = 0;
    std::string message;
  };
  // Whether a plan (a previous one shifted) still meets every constraint from the current
  // state under this forecast: a fallback operation plan that does not is never applied.
  bool fitsNow(const HousePlan& plan, const HorizonInputs& in) const;
  // warm: the previous primal-dual point of this problem (updated on success).
  Solved solve(HouseObjective obj, const HorizonInputs& in, const std::vector<double>* ref, const HousePlan* guess,
               NlpPoint* warm);

  HouseParams p_;
  DayProfiles d_;
  std::uint64_t seed_;
  GeiHouseConfig cfg_;
  HouseState state_;
  std::unique_ptr<NlpSolver> solver_;
  FlexRange last_range_;
  bool have_range_ = false;
  HousePlan last_op_plan_;
  bool have_op_plan_ = false;
  std::vector<HouseLogRow> log_;
  NlpPoint warm_upper_, warm_op_;  // previous step's solutions, for warm starts
};

}  // namespace gei::house
