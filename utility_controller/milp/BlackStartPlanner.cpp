#include "utility_controller/milp/BlackStartPlanner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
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

SwitchingBound switchingBound(const BlackStartInput& in, const BlackStartModel& model, const SwitchingBoundOptions& opt) {
  SwitchingBound out;
  const auto& cols = model.milp.columns;
  const int n = in.horizon.n;
  const auto t0 = std::chrono::steady_clock::now();
  // The columns branched on: every open switch's closed state per interval.
  std::vector<std::vector<int>> open;
  std::vector<std::size_t> switch_of;  // open[i] is switch switch_of[i]
  for (std::size_t s = 0; s < in.network.switches.size(); ++s) {
    const auto& y = model.index.sw_closed[s];
    bool any_free = false;
    for (int k = 0; k < n; ++k) any_free = any_free || cols[y[k]].lb < cols[y[k]].ub;
    if (any_free) {
      open.push_back(y);
      switch_of.push_back(s);
    }
  }
  // Each open switch's closing intervals j (closes in j + 1; n: stays open) at which both
  // its blocks may be energized (a closed switch energizes both).
  std::vector<std::vector<int>> allowed(open.size());
  for (std::size_t s = 0; s < open.size(); ++s) {
    const auto& w = in.network.switches[switch_of[s]];
    for (int j = 0; j <= n; ++j)
      if (j == n || (cols[model.index.block_on[w.block_a][j]].ub > 0.5 && cols[model.index.block_on[w.block_b][j]].ub > 0.5))
        allowed[s].push_back(j);
  }
  LpRelaxation lp(model.milp);
  std::vector<double> lb(cols.size()), ub(cols.size());
  for (std::size_t j = 0; j < cols.size(); ++j) {
    lb[j] = cols[j].lb;
    ub[j] = cols[j].ub;
  }
  bool failed = false;
  auto seconds = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto solve = [&](double& v) {
    if (++out.lps > opt.max_lps || seconds() > opt.time_limit_s) {
      out.stopped = out.lps > opt.max_lps ? "LP budget spent" : "time limit";
      failed = true;
      return LpRelaxation::Result::Failed;
    }
    const auto res = lp.solve(v);
    if (res == LpRelaxation::Result::Failed) {
      out.stopped = "an LP failed";
      failed = true;
    }
    return res;
  };
  // Tightens bounds, remembering the old ones on `undo`.
  using Undo = std::vector<std::tuple<int, double, double>>;
  auto setBounds = [&](int col, double l, double u, Undo& undo) {
    undo.emplace_back(col, lb[col], ub[col]);
    lb[col] = l;
    ub[col] = u;
    lp.setColumnBounds(col, l, u);
  };
  auto restore = [&](Undo& undo) {
    for (auto it = undo.rbegin(); it != undo.rend(); ++it) {
      const auto [col, l, u] = *it;
      lb[col] = l;
      ub[col] = u;
      lp.setColumnBounds(col, l, u);
    }
    undo.clear();
  };
  // The switch closes in an interval in [from + 1, to + 1] (n + 1: stays open): open
  // before `from`, closed from `to` on. False if its bounds forbid that; with `undo`, the
  // bounds are set.
  auto closesWithin = [&](const std::vector<int>& y, int from, int to, Undo* undo) {
    for (int k = 0; k < n; ++k) {
      if (k < from && lb[y[k]] > 0.0) return false;
      if (k >= to && ub[y[k]] < 1.0) return false;
    }
    if (undo != nullptr)
      for (int k = 0; k < n; ++k) {
        if (k < from && ub[y[k]] != 0.0) setBounds(y[k], 0.0, 0.0, *undo);
        if (k >= to && lb[y[k]] != 1.0) setBounds(y[k], 1.0, 1.0, *undo);
      }
    return true;
  };
  double best = opt.floor;  // the bound so far: nothing at or below it needs exploring
  std::vector<int> escapes;  // ESWs seen fractional (indices into `open`), branched first
  std::vector<int> survivors(open.size(), -1);  // children above the bound at the last branching
  // The open switch columns' values in the last LP (all the branching looks at).
  using Values = std::vector<std::vector<double>>;
  auto values = [&] {
    Values x(open.size(), std::vector<double>(n));
    for (std::size_t s = 0; s < open.size(); ++s)
      for (int k = 0; k < n; ++k) x[s][k] = lp.value(open[s][k]);
    return x;
  };
  // Depth first from a node with LP value v and switch values x, better child first; a
  // node at or below `best` is pruned, an infeasible one holds no plan, and one with every
  // switch whole is a leaf.
  std::function<void(double, const Values&)> explore = [&](double v, const Values& x) {
    if (failed || v <= best) return;
    // A node whose switches are all whole is a leaf. Otherwise it branches on: an ESW
    // seen fractional anywhere so far (`escapes`), fractional here or not, while one is
    // not fixed; else a fractional ESW, which joins the escapes; else a fractional SSW
    // (the fewest closing intervals first). An ESW the
    // LP leaves 0.2 % open decouples its two blocks' voltages (on IEEE 123 at 09:30 two
    // such were 2 % of the bound) and the LP moves that escape from switch to switch as they
    // are fixed, while an SSW's closing interval moves the LP little (0.001 % there):
    // branched under an SSW's many near-equal children, the ESWs' subtrees repeated.
    int branch_sw = -1;
    double most = 1e-6;
    bool any_fractional = false;
    std::vector<double> spread(open.size(), 0.0);
    for (std::size_t s = 0; s < open.size(); ++s)
      for (int k = 0; k < n; ++k) {
        const double frac = std::min(x[s][k] - lb[open[s][k]], ub[open[s][k]] - x[s][k]);
        if (frac > 1e-6) spread[s] += frac;
      }
    for (std::size_t s = 0; s < open.size(); ++s) any_fractional = any_fractional || spread[s] > 1e-6;
    if (!any_fractional) {
      ++out.leaves;
      best = v;
      if (best > opt.give_up_above) {  // the bound can only grow from here
        out.stopped = "above the bound in hand";
        failed = true;
      }
      return;
    }
    auto isFixed = [&](std::size_t s) {
      for (int k = 0; k < n; ++k)
        if (lb[open[s][k]] != ub[open[s][k]]) return false;
      return true;
    };
    // Of the escapes, the one whose last branching left the fewest children above the bound
    // (never branched: first, to learn it): at 09:30 S8's left none where S6's left 9 of 12.
    int fewest_survivors = std::numeric_limits<int>::max();
    for (int s : escapes)
      if (!isFixed(s) && survivors[s] < fewest_survivors) {
        fewest_survivors = survivors[s];
        branch_sw = s;
      }
    if (branch_sw < 0) {
      for (std::size_t s = 0; s < open.size() && branch_sw < 0; ++s)
        if (spread[s] > 1e-6 && in.network.switches[switch_of[s]].kind == SwitchKind::Esw) {
          escapes.push_back(static_cast<int>(s));
          branch_sw = static_cast<int>(s);
        }
    }
    if (branch_sw < 0) {
      // Of the fractional SSWs, the one with the fewest closing intervals its blocks allow
      // (the TG's: only once the TG is back), so that its level is cheap and prunes most.
      std::size_t fewest = static_cast<std::size_t>(n) + 2;
      for (std::size_t s = 0; s < open.size(); ++s)
        if (spread[s] > 1e-6 && (allowed[s].size() < fewest || (allowed[s].size() == fewest && spread[s] > most))) {
          fewest = allowed[s].size();
          most = spread[s];
          branch_sw = static_cast<int>(s);
        }
    }
    // The children: the switch's closing intervals still open to it, one child each for an
    // ESW or an SSW with few left; an SSW's otherwise split in two ranges (its LP is often
    // flat over them: at 09:30 S7 closing in 2..9 gave the same LP, and one child per
    // interval repeated the ESWs' subtrees under each).
    const auto& y = open[branch_sw];
    std::vector<int> left;
    for (int j : allowed[branch_sw])
      if (closesWithin(y, j, j, nullptr)) left.push_back(j);
    std::vector<std::pair<int, int>> ranges;
    const bool split = in.network.switches[switch_of[branch_sw]].kind == SwitchKind::Ssw && left.size() > 3;
    if (split) {
      const std::size_t mid = left.size() / 2;
      ranges = {{left.front(), left[mid - 1]}, {left[mid], left.back()}};
    } else {
      for (int j : left) ranges.emplace_back(j, j);
    }
    struct Child {
      double v;
      int from, to;  // closes in an interval in [from + 1, to + 1] (n + 1: stays open)
      Values x;
    };
    std::vector<Child> children;
    for (const auto& [from, to] : ranges) {
      Undo undo;
      double cv = 0.0;
      closesWithin(y, from, to, &undo);
      const auto res = solve(cv);
      if (opt.trace)
        opt.trace("node " + std::to_string(v) + ": " + in.network.switches[switch_of[branch_sw]].name + " closes in " +
                  std::to_string(from + 1) + (to > from ? "-" + std::to_string(to + 1) : "") + " -> " +
                  (res == LpRelaxation::Result::Optimal ? std::to_string(cv) : "infeasible") + " (best " +
                  std::to_string(best) + ", " + std::to_string(seconds()) + " s)");
      if (res == LpRelaxation::Result::Optimal && cv > best) children.push_back({cv, from, to, values()});
      restore(undo);
      if (failed) return;
    }
    survivors[branch_sw] = static_cast<int>(children.size());
    std::sort(children.begin(), children.end(), [](const Child& a, const Child& b) { return a.v > b.v; });
    for (const auto& c : children) {
      if (failed || c.v <= best) break;
      Undo undo;
      closesWithin(y, c.from, c.to, &undo);
      explore(c.v, c.x);
      restore(undo);
    }
  };
  double root = 0.0;
  auto res = solve(root);
  const Values root_x = res == LpRelaxation::Result::Optimal ? values() : Values{};
  if (res == LpRelaxation::Result::Optimal) explore(root, root_x);
  out.bound = failed ? kInf : res == LpRelaxation::Result::Infeasible ? opt.floor : best;
  out.seconds = seconds();
  return out;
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
  // block level's and switchingBound (the full model's LP relaxation, branching on the
  // switches' closing intervals), the latter only where it is cheap: once the TG is back,
  // or with no passive house left to pick up (0.2-1 s an LP; with hundreds of pickups
  // open one took 5-9 s at 15 % GEI and bounded no better than the block level). On IEEE
  // 123 at 100 % GEI it proves the plans within 0.05 % from 09:45 on in 0.2-8 s, where the
  // block level's bound is 2.6-4.8 % above them; at 09:00-09:30 it would need 80 s and more
  // (241 LPs at 09:30: the LP moves its escape from switch to switch) and gives up after
  // bound_time_s, so that the block level's bound stands there.
  const bool relaxation_cheap = !pickups_open || (!in.tg.available.empty() && in.tg.available.front());
  // It gives up once it cannot beat the block level's bound by a tenth of rel_gap.
  auto pointBound = [&](const std::vector<double>& x) {
    if (!relaxation_cheap) return block_bound;
    SwitchingBoundOptions o;
    const double obj = model.milp.objective(x);
    // A tenth of rel_gap above the plan: subtrees that cannot beat that are not explored.
    o.floor = obj + 0.1 * in.options.rel_gap * std::abs(obj);
    o.give_up_above = block_bound - 0.1 * in.options.rel_gap * std::abs(block_bound);
    o.time_limit_s = std::min(in.options.bound_time_s, std::max(0.0, budget - elapsed() - 1.0));
    const auto b = switchingBound(in, model, o);
    r.log.push_back("switching bound: " + (b.stopped.empty() ? std::to_string(b.bound) : "none (" + b.stopped + ")") +
                    " after " + std::to_string(b.lps) + " LPs, " + std::to_string(b.leaves) + " leaves, " +
                    std::to_string(b.seconds) + " s");
    return std::min(block_bound, b.bound);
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
