#include "utility_controller/milp/BlackStartPlanner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <unordered_map>

#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/BlockReduction.h"
#include "utility_controller/milp/StartHeuristics.h"

namespace gei::milp {

SolveOptions solveOptionsFrom(const Options& o) {
  SolveOptions s;
  s.time_limit_s = o.time_limit_s;
  s.rel_gap = o.rel_gap;
  s.threads = o.threads;
  return s;
}

namespace {

using Candidates = std::vector<std::pair<std::string, MipStart>>;

// A MIP start with its fixed-integer LP solution (x empty when none was feasible).
struct CheckedStart {
  MipStart start;
  std::vector<double> x;
  double objective = -kInf;
};

// Candidate MIP starts, each checked by its fixed-integer LP; the best one goes to CBC,
// so that a time limit always leaves an incumbent.
CheckedStart bestStart(const MilpModel& model, Candidates candidates, std::vector<std::string>& log,
                       const std::string& what) {
  CheckedStart best;
  std::string chosen = "none feasible";
  for (auto& [name, cand] : candidates) {
    std::vector<double> x = fixedIntegerSolution(model, cand);
    if (x.empty()) continue;
    const double obj = model.objective(x);
    if (obj > best.objective + 1e-9) {
      best = {std::move(cand), std::move(x), obj};
      chosen = name;
    }
  }
  log.push_back(what + " start: " + chosen + (best.x.empty() ? "" : ", objective " + std::to_string(best.objective)));
  return best;
}

Candidates constructiveStarts(const BlackStartInput& in, const BlackStartModel& model,
                              const BlackStartPlan* previous) {
  Candidates c;
  if (previous != nullptr) c.emplace_back("shifted previous plan", shiftedStart(in, model, *previous));
  c.emplace_back("greedy energization", greedyStart(in, model));
  c.emplace_back("hold present state", holdStart(in, model));
  return c;
}

// The integer values of x (a point of `from`) for the integer columns of `to` with the
// same names: the two models name their decisions identically (switch, block, house,
// GFM names and the interval), whatever their networks.
MipStart integersByName(const MilpModel& from, const std::vector<double>& x, const MilpModel& to) {
  std::unordered_map<std::string, int> col_of;
  for (std::size_t j = 0; j < to.columns.size(); ++j)
    if (to.columns[j].type != ColumnType::Continuous) col_of.emplace(to.columns[j].name, static_cast<int>(j));
  MipStart out;
  for (std::size_t j = 0; j < from.columns.size() && j < x.size(); ++j) {
    if (from.columns[j].type == ColumnType::Continuous) continue;
    const auto it = col_of.find(from.columns[j].name);
    if (it != col_of.end()) out.emplace_back(it->second, std::round(x[j]));
  }
  return out;
}

// The integers of a point of `model` (all of them, rounded), as a MIP start.
MipStart integersOf(const MilpModel& model, const std::vector<double>& x) {
  MipStart out;
  for (std::size_t j = 0; j < model.columns.size() && j < x.size(); ++j)
    if (model.columns[j].type != ColumnType::Continuous) out.emplace_back(static_cast<int>(j), std::round(x[j]));
  return out;
}

// Passive-house pickup binaries the model may still choose (not fixed by the state).
int freePickups(const BlackStartModel& m) {
  int n = 0;
  for (const auto& h : m.index.house_on)
    for (int c : h)
      if (c >= 0 && m.milp.columns[c].lb < m.milp.columns[c].ub) ++n;
  return n;
}

// The model with every integer of `start` fixed except the passive houses' pickups: the
// switching and energization decided, only who is picked up (and the dispatch) left.
// Without the switching's big-M structure CBC solves this in seconds where the whole
// MILP stalls.
MilpModel withSwitchingFixed(const BlackStartModel& m, const MipStart& start) {
  std::vector<char> pickup(m.milp.columns.size(), 0);
  for (const auto& h : m.index.house_on)
    for (int c : h)
      if (c >= 0) pickup[c] = 1;
  MilpModel fixed = m.milp;
  for (const auto& [col, v] : start)
    if (!pickup[col]) fixed.columns[col].lb = fixed.columns[col].ub = std::clamp(v, m.milp.columns[col].lb, m.milp.columns[col].ub);
  return fixed;
}

// The outcome of a point found outside CBC (a network-checked start): its size, check,
// objective and gap against `bound` (a valid bound for the model).
SolveOutcome outcomeOfPoint(const MilpModel& model, std::vector<double> x, const Violation& v, double bound) {
  SolveOutcome o;
  o.objective = model.objective(x);
  o.x = std::move(x);
  o.max_violation = v.max_abs;
  o.worst_row = v.where;
  o.rows = static_cast<int>(model.rows.size());
  o.columns = static_cast<int>(model.columns.size());
  o.integers = model.numIntegers();
  o.best_bound = std::max(bound, o.objective);
  o.gap = std::abs(o.best_bound - o.objective) / std::max(1e-9, std::abs(o.objective));
  return o;
}

}  // namespace

double syncSwitchBound(const BlackStartInput& in, const BlackStartModel& model, double give_up_above,
                       const std::vector<double>& probe, int max_lps) {
  const auto& cols = model.milp.columns;
  const int n = in.horizon.n;
  // Each open SSW closes at one interval or never (switches never open): its candidate
  // closing intervals j (closes in interval j + 1; j = n: stays open) are those its column
  // bounds allow and at which both its blocks can be energized (a closed switch energizes
  // both).
  struct Branching {
    int sw;
    std::vector<int> closes_at;
  };
  std::vector<Branching> ssws;
  for (std::size_t s = 0; s < in.network.switches.size(); ++s) {
    const auto& w = in.network.switches[s];
    if (w.kind != SwitchKind::Ssw || cols[model.index.sw_closed[s][0]].lb > 0.5) continue;
    Branching b{static_cast<int>(s), {}};
    for (int j = 0; j <= n; ++j) {
      bool possible = j == n || (cols[model.index.block_on[w.block_a][j]].ub > 0.5 &&
                                 cols[model.index.block_on[w.block_b][j]].ub > 0.5);
      for (int k = 0; k < n && possible; ++k) {
        const auto& c = cols[model.index.sw_closed[s][k]];
        const double y = k >= j ? 1.0 : 0.0;
        possible = y >= c.lb && y <= c.ub;
      }
      if (possible) b.closes_at.push_back(j);
    }
    ssws.push_back(std::move(b));
  }
  // Fewest candidates first (the TG's switch: only once the TG is back), so that the
  // first level is cheap and prunes the most.
  std::sort(ssws.begin(), ssws.end(),
            [](const Branching& a, const Branching& b) { return a.closes_at.size() < b.closes_at.size(); });
  LpRelaxation lp(model.milp);
  auto fix = [&](const Branching& b, int j) {
    for (int k = 0; k < n; ++k) {
      const double y = k >= j ? 1.0 : 0.0;
      lp.setColumnBounds(model.index.sw_closed[b.sw][k], y, y);
    }
  };
  auto release = [&](const Branching& b) {
    for (int k = 0; k < n; ++k) {
      const auto& c = cols[model.index.sw_closed[b.sw][k]];
      lp.setColumnBounds(model.index.sw_closed[b.sw][k], c.lb, c.ub);
    }
  };
  int lps = 0;
  bool failed = false;
  double best = -kInf;  // the largest LP over complete assignments so far
  // Depth first: the LP of each child bounds its whole subtree, so a child at or below
  // `best` is pruned, and an infeasible one holds no plan.
  std::function<void(std::size_t)> branch = [&](std::size_t d) {
    std::vector<std::pair<double, int>> children;
    for (int j : ssws[d].closes_at) {
      if (failed) return;
      fix(ssws[d], j);
      double v = 0.0;
      const auto res = ++lps > max_lps ? LpRelaxation::Result::Failed : lp.solve(v);
      if (res == LpRelaxation::Result::Failed) failed = true;
      if (res == LpRelaxation::Result::Optimal) children.emplace_back(v, j);
    }
    std::sort(children.begin(), children.end(), std::greater<>());
    for (const auto& [v, j] : children) {
      if (failed || v <= best) break;
      if (d + 1 == ssws.size()) {
        best = v;
        if (best > give_up_above) failed = true;  // the bound can only grow from here
        break;  // sorted: the first leaf is this level's largest
      }
      fix(ssws[d], j);
      branch(d + 1);
    }
    release(ssws[d]);
  };
  if (ssws.empty()) return lpRelaxationBound(model.milp);
  if (probe.size() == cols.size()) {
    // One complete assignment's LP is a floor under the bound: the probe's closing
    // intervals above `give_up_above` end it after one LP.
    for (const auto& b : ssws) {
      int j = n;
      while (j > 0 && probe[model.index.sw_closed[b.sw][j - 1]] > 0.5) --j;
      fix(b, j);
    }
    double v = 0.0;
    ++lps;
    if (lp.solve(v) == LpRelaxation::Result::Optimal && v > give_up_above) return kInf;
    for (const auto& b : ssws) release(b);
  }
  branch(0);
  if (failed) return kInf;
  return best;  // -inf: no branch feasible, so no plan is
}

StepResult planStep(const BlackStartInput& in, const BlackStartPlan* previous) {
  StepResult r;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&t0]() { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const BlackStartModel model = buildBlackStartModel(in);
  const SolveOptions base_options = solveOptionsFrom(in.options);
  const double budget = in.options.time_limit_s;
  const bool pickups_open = freePickups(model) > 0;
  CheckedStart from_blocks;  // the block level's decisions on the full network, if feasible
  double block_bound = kInf;  // the block level's bound: valid for the full model
  // A plan found outside CBC gets its gap against the tighter of two valid bounds: the
  // block level's and syncSwitchBound (the full model's LP relaxation, the SSWs' closing
  // intervals enumerated), the latter only where it is cheap: once the TG is back, or
  // with no passive house left to pick up (0.2-0.5 s an LP; with hundreds of pickups open
  // one took 5-9 s at 15 % GEI and bounded no better than the block level). On IEEE 123
  // at 100 % GEI it is within 0.02-0.05 % of the plans from 09:45 on, where the block
  // level's bound is 2.6-4.8 % above them; at 09:00-09:30 it bounds no better than the
  // block level (the LP then closes ESWs at 0.998 and so escapes the voltage limits).
  const bool relaxation_cheap = !pickups_open || (!in.tg.available.empty() && in.tg.available.front());
  // The enumeration gives up once it cannot beat the block level's bound by a tenth of
  // rel_gap; the point's own switching is tried first (at 09:00-09:30 at 100 % GEI that
  // one LP ends it; the whole enumeration, 40-odd LPs, took 15-20 s there for 0.003 %).
  auto pointBound = [&](const std::vector<double>& x) {
    if (!relaxation_cheap) return block_bound;
    const double give_up = block_bound - 0.1 * in.options.rel_gap * std::abs(block_bound);
    return std::min(block_bound, syncSwitchBound(in, model, give_up, x));
  };

  if (in.options.block_first) {
    // Stage 1: the block-level model (same decisions, no voltage rows), 60 % of the step's
    // budget. With passive houses still to pick up, it gets 40 % and a second pass with its
    // switching fixed the rest of the 60 %: the whole block-level MILP is slow to find
    // pickups (IEEE 123 at 15 % GEI, step 1: none in 13 s; the second pass found 180 kWh
    // of them in 10 s).
    const BlackStartInput reduced_in = collapseToBlocks(in);
    const BlackStartModel reduced_model = buildBlackStartModel(reduced_in);
    const MipStart start = bestStart(reduced_model.milp, constructiveStarts(reduced_in, reduced_model, previous), r.log,
                                     "block-level milp").start;
    SolveOptions stage1_options = base_options;
    stage1_options.time_limit_s = (pickups_open ? 0.4 : 0.6) * budget;
    SolveOutcome stage1 = solveWithCbc(reduced_model.milp, stage1_options, start);
    r.log.push_back("block-level " + describe(stage1));
    if (stage1.status != SolveStatus::Error) block_bound = stage1.best_bound;
    if (stage1.hasSolution() && pickups_open && stage1.status != SolveStatus::Optimal) {
      SolveOptions pass_options = base_options;
      pass_options.time_limit_s = std::max(1.0, 0.6 * budget - elapsed());
      const MipStart decided = integersOf(reduced_model.milp, stage1.x);
      SolveOutcome pass = solveWithCbc(withSwitchingFixed(reduced_model, decided), pass_options, decided);
      r.log.push_back("block-level pickups (switching fixed) " + describe(pass));
      // Its bound holds for the fixed switching only: the block bound stays stage 1's.
      if (pass.hasSolution() && pass.objective > stage1.objective + 1e-9) {
        stage1.x = std::move(pass.x);
        stage1.objective = pass.objective;
      }
    }
    if (stage1.hasSolution()) {
      // Stage 2: the block level's decisions on the full network: an LP over the network;
      // when that costs too much and passive houses are to be picked up, a MILP over the
      // pickups with the switching fixed (the voltages may call for other houses than the
      // block level's: on IEEE 123 at 15 % GEI it wins back nearly all the full MILP does).
      MipStart fixed = integersByName(reduced_model.milp, stage1.x, model.milp);
      std::vector<double> x = fixedIntegerSolution(model.milp, fixed);
      std::string how = "network LP check";
      // What the network costs decides: the full MILP sees the same decisions and could
      // only win that back (the block level's own gap is about its bound, not the network).
      auto acceptable = [&](const Violation& v, double obj) {
        return v.max_abs <= base_options.feasibility_tol &&
               stage1.objective - obj <= in.options.accept_gap * std::max(1e-9, std::abs(obj));
      };
      auto checked = [&](const std::vector<double>& point) {
        return point.empty() ? Violation{kInf, how + " infeasible"} : model.milp.check(point);
      };
      auto objectiveOf = [&](const std::vector<double>& point) {
        return point.empty() ? -kInf : model.milp.objective(point);
      };
      Violation v = checked(x);
      double obj = objectiveOf(x);
      if (pickups_open && !acceptable(v, obj)) {
        r.log.push_back(how + ": the full network costs " + std::to_string(stage1.objective - obj) +
                        " kWh; choosing the pickups on the network");
        SolveOptions network_options = base_options;
        network_options.time_limit_s = std::max(1.0, budget - elapsed() - in.options.min_full_milp_s);
        SolveOutcome o = solveWithCbc(withSwitchingFixed(model, fixed), network_options, fixed);
        r.log.push_back("network pickups (switching fixed) " + describe(o));
        how = "network pickups";
        if (o.hasSolution() && o.objective > obj) {
          x = std::move(o.x);
          fixed = integersOf(model.milp, x);
          v = checked(x);
          obj = objectiveOf(x);
        }
      }
      const double network_cost = stage1.objective - obj;
      if (acceptable(v, obj)) {
        SolveOutcome o = outcomeOfPoint(model.milp, x, v, pointBound(x));
        o.status = stage1.status;
        o.nodes = stage1.nodes;
        o.used_start = stage1.used_start;
        if (o.gap <= in.options.rel_gap) o.status = SolveStatus::Optimal;
        else if (o.status == SolveStatus::Optimal) o.status = SolveStatus::Feasible;  // else TimeLimit stays
        o.time_s = elapsed();
        r.outcome = std::move(o);
        r.log.insert(r.log.begin(), describe(r.outcome) + " (block-level decisions, " + how + "; the full network costs " +
                                        std::to_string(network_cost) + " kWh)");
        r.plan = extractPlan(in, model, r.outcome);
        return r;
      }
      r.log.push_back(x.empty() ? how + ": infeasible with the block-level decisions; solving the full model"
                                : how + ": the full network costs " + std::to_string(network_cost) +
                                      " kWh, more than accept_gap of the objective; solving the full model");
      if (!x.empty()) from_blocks = {std::move(fixed), std::move(x), obj};
    }
  }

  // Starts for the full model. After the block level: its decisions (already checked on
  // the network) and the shifted plan (each check is an LP over the whole network,
  // seconds at 23k rows); the constructive ones only when neither is feasible.
  Candidates first;
  if (!in.options.block_first) {
    first = constructiveStarts(in, model, previous);
  } else if (previous != nullptr) {
    first.emplace_back("shifted previous plan", shiftedStart(in, model, *previous));
  }
  CheckedStart best = bestStart(model.milp, std::move(first), r.log, "milp");
  if (!from_blocks.x.empty() && from_blocks.objective > best.objective + 1e-9) {
    best = std::move(from_blocks);
    r.log.push_back("milp start: block-level decisions, objective " + std::to_string(best.objective));
  }
  if (best.x.empty() && in.options.block_first) {
    Candidates more;
    more.emplace_back("greedy energization", greedyStart(in, model));
    more.emplace_back("hold present state", holdStart(in, model));
    best = bestStart(model.milp, std::move(more), r.log, "milp");
  }
  const double left = budget - elapsed();
  const Violation best_v = best.x.empty() ? Violation{kInf, "none"} : model.milp.check(best.x);
  if (left < in.options.min_full_milp_s && best_v.max_abs <= base_options.feasibility_tol) {
    // Too little time for the full MILP's root: the best checked start is the plan.
    SolveOutcome o = outcomeOfPoint(model.milp, best.x, best_v, pointBound(best.x));
    o.status = SolveStatus::TimeLimit;
    o.used_start = true;
    o.time_s = elapsed();
    o.message = "full MILP not started: " + std::to_string(left) + " s left";
    r.outcome = std::move(o);
    r.log.insert(r.log.begin(), describe(r.outcome) + " (best checked start: " + std::to_string(left) +
                                    " s left of the step's limit, less than min_full_milp_s)");
    r.plan = extractPlan(in, model, r.outcome);
    return r;
  }
  const MipStart start = std::move(best.start);
  // The step's time limit covers all stages.
  SolveOptions full_options = base_options;
  full_options.time_limit_s = std::max(in.options.min_full_milp_s, left);
  r.outcome = solveWithCbc(model.milp, full_options, start);
  r.outcome.time_s = elapsed();
  r.log.insert(r.log.begin(), describe(r.outcome));
  if (r.outcome.hasSolution()) {
    r.plan = extractPlan(in, model, r.outcome);
  } else {
    r.plan = fallbackPlan(in, toString(r.outcome.status));
    r.log.push_back("milp: no usable solution (" + std::string(toString(r.outcome.status)) +
                    "); applying the safe fallback plan");
  }
  return r;
}

}  // namespace gei::milp
