#include "utility_controller/milp/BlackStartPlanner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <queue>
#include <thread>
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
  o.best_bound = bound;
  const double past = o.objective - bound;  // the model maximizes
  const double base = model.gapBase(o.x);
  if (past > kBoundSlack * base) {
    o.gap = kInf;
    o.message = "bound " + std::to_string(bound) + " below the plan's objective " + std::to_string(o.objective) +
                ": the bound is not valid, the plan's gap is unknown";
  } else {
    o.gap = std::max(0.0, -past) / base;
  }
  return o;
}

}  // namespace

SwitchingBound switchingBound(const BlackStartInput& in, const BlackStartModel& model, const SwitchingBoundOptions& opt) {
  SwitchingBound out;
  const auto& cols = model.milp.columns;
  const int n = in.horizon.n;
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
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
  const auto nopen = open.size();
  auto kindOf = [&](std::size_t s) { return in.network.switches[switch_of[s]].kind; };
  // Each open switch's closing intervals j (closes in j + 1; n: stays open) at which both
  // its blocks may be energized (a closed switch energizes both).
  std::vector<std::vector<int>> allowed(nopen);
  for (std::size_t s = 0; s < nopen; ++s) {
    const auto& w = in.network.switches[switch_of[s]];
    for (int j = 0; j <= n; ++j)
      if (j == n || (cols[model.index.block_on[w.block_a][j]].ub > 0.5 && cols[model.index.block_on[w.block_b][j]].ub > 0.5))
        allowed[s].push_back(j);
  }
  // A node is the model with some switches' closing confined to a range of intervals,
  // held as the open switch columns' bounds.
  using Values = std::vector<std::vector<double>>;  // the open switch columns' LP values
  using Bounds = std::vector<std::vector<std::pair<double, double>>>;
  struct Node {
    double v;
    Bounds b;
    Values x;
  };
  Bounds model_bounds(nopen);
  for (std::size_t s = 0; s < nopen; ++s)
    for (int k = 0; k < n; ++k) model_bounds[s].emplace_back(cols[open[s][k]].lb, cols[open[s][k]].ub);
  // One switch's bounds `row` with it closing in an interval in [from + 1, to + 1]
  // (n + 1: stays open); false if `row` forbids that.
  auto confine = [&](std::vector<std::pair<double, double>>& row, int from, int to) {
    for (int k = 0; k < n; ++k) {
      auto& [l, u] = row[k];
      if (k < from) u = 0.0;
      if (k >= to) l = 1.0;
      if (l > u) return false;
    }
    return true;
  };
  // One LP per thread (children are solved side by side), each with its bounds as last set.
  const int nlp = std::max(1, std::min(2, opt.threads));
  std::vector<std::unique_ptr<LpRelaxation>> lps;
  std::vector<Bounds> lp_bounds(nlp, model_bounds);
  for (int i = 0; i < nlp; ++i) lps.push_back(std::make_unique<LpRelaxation>(model.milp));
  struct Solved {
    LpRelaxation::Result res = LpRelaxation::Result::Failed;
    double v = 0.0;
    Values x;
  };
  auto solveOn = [&](int i, const Bounds& b) {
    Solved r;
    for (std::size_t s = 0; s < nopen; ++s)
      for (int k = 0; k < n; ++k)
        if (lp_bounds[i][s][k] != b[s][k]) lps[i]->setColumnBounds(open[s][k], b[s][k].first, b[s][k].second);
    lp_bounds[i] = b;
    r.res = lps[i]->solve(r.v);
    if (r.res == LpRelaxation::Result::Optimal) {
      r.x.assign(nopen, std::vector<double>(n));
      for (std::size_t s = 0; s < nopen; ++s)
        for (int k = 0; k < n; ++k) r.x[s][k] = lps[i]->value(open[s][k]);
    }
    return r;
  };
  auto fractionalSpread = [&](const Values& x, const Bounds& b) {
    std::vector<double> spread(nopen, 0.0);
    for (std::size_t s = 0; s < nopen; ++s)
      for (int k = 0; k < n; ++k) {
        const double frac = std::min(x[s][k] - b[s][k].first, b[s][k].second - x[s][k]);
        if (frac > 1e-6) spread[s] += frac;
      }
    return spread;
  };
  auto isLeaf = [&](const Values& x, const Bounds& b) {
    for (double s : fractionalSpread(x, b))
      if (s > 1e-6) return false;
    return true;
  };

  // Best first: the open node with the largest LP is expanded next, so that the largest
  // LP among the open nodes is a valid bound whenever the search stops (on its budget
  // too), and it ends when that node is a leaf (every switch whole: its LP bounds every
  // switching left) or at or below the floor.
  auto lower = [](const Node& a, const Node& b) { return a.v < b.v; };
  std::priority_queue<Node, std::vector<Node>, decltype(lower)> nodes(lower);
  std::vector<char> escapes(nopen, 0);  // ESWs seen fractional at some node, branched first
  double best_leaf = -kInf;                 // the final bound is at least this
  bool failed = false;
  {
    ++out.lps;
    Solved root = solveOn(0, model_bounds);
    if (root.res == LpRelaxation::Result::Failed) {
      out.stopped = "an LP failed";
      failed = true;
    } else if (root.res == LpRelaxation::Result::Optimal) {
      nodes.push({root.v, model_bounds, std::move(root.x)});
    }
  }
  out.bound = opt.floor;  // nothing above the floor: the floor (-inf: no switching is feasible)
  // What one expansion branches on, and the children it makes.
  struct Expansion {
    Node node;
    int sw = -1;
    std::vector<std::pair<int, int>> ranges;  // each child's closing range (confine's from, to)
    std::vector<Bounds> bounds;               // each child's column bounds
  };
  auto expand = [&](Node node) {
    Expansion e;
    const Bounds& b = node.b;
    // Branching: of the ESWs fractional here or seen fractional at an earlier node
    // (`escapes`) and not yet fixed, the most fractional here (summed over its intervals);
    // else the fractional SSW with the fewest closing intervals its blocks allow (the
    // TG's: only once the TG is back). The LP moves its escape from ESW to ESW as they are
    // fixed, while an SSW's closing interval moves it little: branched under an SSW's
    // near-equal children, the ESWs' subtrees repeated. At 09:15 on IEEE 123 (100 % GEI)
    // the most fractional ESW first proved 1 % in 16 LPs, where the first one seen (by
    // switch index, ranked by how few children its last branching left) took 86.
    const auto spread = fractionalSpread(node.x, b);
    auto isFixed = [&](std::size_t s) {
      for (int k = 0; k < n; ++k)
        if (b[s][k].first != b[s][k].second) return false;
      return true;
    };
    double most_fractional = -1.0;
    for (std::size_t s = 0; s < nopen; ++s) {
      if (kindOf(s) != SwitchKind::Esw || isFixed(s)) continue;
      if (spread[s] <= 1e-6 && !escapes[s]) continue;
      if (spread[s] > most_fractional) {
        most_fractional = spread[s];
        e.sw = static_cast<int>(s);
      }
    }
    if (e.sw >= 0) escapes[e.sw] = true;
    if (e.sw < 0) {
      std::size_t fewest = static_cast<std::size_t>(n) + 2;
      double most = 1e-6;
      for (std::size_t s = 0; s < nopen; ++s)
        if (spread[s] > 1e-6 && (allowed[s].size() < fewest || (allowed[s].size() == fewest && spread[s] > most))) {
          fewest = allowed[s].size();
          most = spread[s];
          e.sw = static_cast<int>(s);
        }
    }
    // The children: the closing intervals still open to the switch, in two ranges when
    // more than three are left (its LP is often flat over a range: at 09:30 S7 closing in
    // 2..9 gave the same LP, and a range below the floor is pruned with one LP), else one
    // child each.
    std::vector<int> left;
    for (int j : allowed[e.sw]) {
      auto row = b[e.sw];
      if (confine(row, j, j)) left.push_back(j);
    }
    if (left.size() > 3) {
      const std::size_t mid = left.size() / 2;
      e.ranges = {{left.front(), left[mid - 1]}, {left[mid], left.back()}};
    } else {
      for (int j : left) e.ranges.emplace_back(j, j);
    }
    for (const auto& [from, to] : e.ranges) {
      e.bounds.push_back(b);
      confine(e.bounds.back()[e.sw], from, to);
    }
    e.node = std::move(node);
    return e;
  };
  while (!failed && !nodes.empty()) {
    const Node& top = nodes.top();
    if (top.v <= opt.floor) break;
    if (isLeaf(top.x, top.b)) {  // its LP bounds every switching left
      ++out.leaves;
      out.bound = top.v;
      break;
    }
    if (out.lps >= opt.max_lps || seconds() > opt.time_limit_s) {
      out.stopped = out.lps >= opt.max_lps ? "LP budget spent" : "time limit";
      out.bound = top.v;  // the largest open LP
      break;
    }
    // The top node's children are solved side by side on the LPs, child c on LP c mod
    // nlp, so that each LP's warm start comes from a node next to the one it solves.
    // Expanding the second best node as well (both LPs busy more of the time) made the
    // LPs jump across the tree: at 09:00 on IEEE 123, 25 LPs in 30 s instead of 62.
    Expansion ex;
    {
      Node node = nodes.top();
      nodes.pop();
      ex = expand(std::move(node));
    }
    std::vector<Solved> solved(ex.ranges.size());
    auto work = [&](int i) {
      for (std::size_t c = static_cast<std::size_t>(i); c < solved.size(); c += static_cast<std::size_t>(nlp))
        solved[c] = solveOn(i, ex.bounds[c]);
    };
    std::vector<std::thread> side;
    for (int i = 1; i < nlp; ++i) side.emplace_back(work, i);
    work(0);
    for (auto& t : side) t.join();
    for (std::size_t c = 0; c < solved.size() && !failed; ++c) {
      ++out.lps;
      const auto [from, to] = ex.ranges[c];
      auto& r = solved[c];
      if (opt.trace)
        opt.trace("node " + std::to_string(ex.node.v) + ": " + in.network.switches[switch_of[ex.sw]].name +
                  " closes in " + std::to_string(from + 1) + (to > from ? "-" + std::to_string(to + 1) : "") + " -> " +
                  (r.res == LpRelaxation::Result::Optimal ? std::to_string(r.v) : "infeasible") + " (" +
                  std::to_string(seconds()) + " s)");
      if (r.res == LpRelaxation::Result::Failed) {
        out.stopped = "an LP failed";
        failed = true;
        break;
      }
      if (r.res != LpRelaxation::Result::Optimal || r.v <= opt.floor) continue;
      if (isLeaf(r.x, ex.bounds[c])) best_leaf = std::max(best_leaf, r.v);
      nodes.push({r.v, std::move(ex.bounds[c]), std::move(r.x)});
    }
    if (best_leaf > opt.give_up_above) {  // the bound can only be at least this
      out.stopped = "above the bound in hand";
      failed = true;
    }
  }
  if (failed) out.bound = kInf;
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
  // 123 at 100 % GEI it proves the plans within 0.05 % from 09:45 on in 0.1-3 s, where the
  // block level's bound is 2.6-4.8 % above them; at 09:00-09:30 it stops after
  // bound_time_s with the largest LP left open (0.3-0.8 % there after 30 s, offline).
  const bool relaxation_cheap = !pickups_open || (!in.tg.available.empty() && in.tg.available.front());
  // It gives up once it cannot beat the block level's bound by a tenth of rel_gap.
  auto pointBound = [&](const std::vector<double>& x) {
    if (!relaxation_cheap || in.options.bound_time_s <= 0.0) return block_bound;
    SwitchingBoundOptions o;
    const double obj = model.milp.objective(x);
    // A tenth of rel_gap above the plan: subtrees that cannot beat that are not explored.
    o.floor = obj + 0.1 * in.options.rel_gap * std::abs(obj);
    o.give_up_above = block_bound - 0.1 * in.options.rel_gap * std::abs(block_bound);
    o.time_limit_s = std::min(in.options.bound_time_s, std::max(0.0, budget - elapsed() - 1.0));
    o.threads = in.options.threads;
    const auto b = switchingBound(in, model, o);
    r.log.push_back("switching bound: " + std::to_string(b.bound) + (b.stopped.empty() ? "" : " (stopped: " + b.stopped + ")") +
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
    // A bound CBC got wrong (the gap is unknown then) bounds nothing.
    if (stage1.status != SolveStatus::Error) block_bound = std::isfinite(stage1.gap) ? stage1.best_bound : kInf;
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
        stage1.nodes = pass.nodes;  // the plan's decisions come from this pass now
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
      long plan_nodes = stage1.nodes;  // of the stage whose decisions the plan is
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
          plan_nodes = o.nodes;
          fixed = integersOf(model.milp, x);
          v = checked(x);
          obj = objectiveOf(x);
        }
      }
      const double network_cost = stage1.objective - obj;
      if (acceptable(v, obj)) {
        SolveOutcome o = outcomeOfPoint(model.milp, x, v, pointBound(x));
        o.status = stage1.status;
        o.nodes = plan_nodes;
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
    r.plan = fallbackPlan(in, toString(r.outcome.status), previous);
    r.log.push_back("milp: no usable solution (" + std::string(toString(r.outcome.status)) +
                    "); applying the safe fallback plan");
  }
  return r;
}

}  // namespace gei::milp
