#include "utility_controller/milp/BlackStartModel.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <tuple>

#include "common/core/Error.h"
#include "common/dynamics/VsgResponse.h"

namespace gei::milp {

namespace {

const char* kPhaseName[3] = {"a", "b", "c"};
// How far (a fraction of the nadir bound) a step may move a frequency that is already
// outside the band further out (nad_response rows).
constexpr double kOutsideBandRoom = 0.05;

int countPhases(const PhaseSet& p) { return (p[0] ? 1 : 0) + (p[1] ? 1 : 0) + (p[2] ? 1 : 0); }

// A linear expression with a constant, so that terms at k-1 = 0 (given state)
// fold into the row bounds.
struct Expr {
  std::vector<Term> terms;
  double constant = 0.0;
  Expr& add(int col, double coef) {
    if (col >= 0 && coef != 0.0) {
      for (auto& t : terms)
        if (t.col == col) {
          t.coef += coef;
          return *this;
        }
      terms.push_back(Term{col, coef});
    }
    return *this;
  }
  Expr& add(double c) {
    constant += c;
    return *this;
  }
};

// A binary quantity that is a column for k >= 1 and data at k = 0.
struct StateRef {
  int col = -1;
  double value = 0.0;
  void addTo(Expr& e, double coef) const {
    if (col >= 0)
      e.add(col, coef);
    else
      e.add(coef * value);
  }
};

class Builder {
 public:
  explicit Builder(const BlackStartInput& in) : in_(in), net_(in.network), n_(in.horizon.n) {
    dt_h_ = static_cast<double>(in.horizon.dt_s) / 3600.0;
    src_ = sourceBlocks(in);
    tg_block_ = tgBlock(in);
    double total = 0.0;
    for (const auto& g : in.gfms) total += g.s_rated_kva;
    if (in.tg.bus >= 0) total += in.tg.s_rated_kva;
    for (const auto& p : in.pvs)
      total += *std::max_element(p.forecast_kw.begin(), p.forecast_kw.end());
    source_kva_ = std::max(total, 1.0);
    double w = 1.0;
    for (const auto& g : in.gfms)
      w = std::max(w, g.qss_max_dev_hz + std::max(std::abs(g.syn_min_hz), std::abs(g.syn_max_hz)) + 1.0);
    f_window_hz_ = w;
    f_nom_hz_ = in.gfms.empty() ? 60.0 : in.gfms.front().f_nom_hz;
  }

  BlackStartModel build() {
    m_.milp.maximize = true;
    addColumns();
    objectiveRestoredEnergy();
    busBlock3and4();
    esw1();
    esw2();
    ssw0();
    ssw1();
    sswPQ();
    sswF();
    eswSameIsland();
    syncBeforePickup();
    busBlock1();
    busBlock2();
    busBlock5();
    linePower12();
    linePowerFlow12();
    lineVoltage3();
    powerVoltage12();
    dropVoltage();
    voltageBoundary();
    dropFrequency();
    frequencyBoundary();
    synchronization();
    synFrequencyBound();
    batteryChDis();
    powerCapacityLimit();
    rocofFrequency();
    nadFrequency();
    pvGfl();
    geiDispatchRange();
    passiveHousePickup();
    tgPower();
    tgVoltage();
    tgFrequency();
    return std::move(m_);
  }

 private:
  const BlackStartInput& in_;
  const Network& net_;
  int n_;
  double dt_h_ = 0.25;
  std::vector<bool> src_;
  int tg_block_ = -1;
  double source_kva_ = 1.0;
  double f_window_hz_ = 5.0;
  double f_nom_hz_ = 60.0;
  BlackStartModel m_;
  // Bus_Block_3/4 by identification: the state column of each line / bus.
  std::vector<std::vector<int>> line_on_, bus_on_;

  MilpModel& milp() { return m_.milp; }
  ModelIndex& ix() { return m_.index; }

  static std::string tag(const std::string& family, const std::string& what, int k) {
    return family + "[" + what + ",k=" + std::to_string(k + 1) + "]";
  }
  void row(const std::string& name, double lb, double ub, const Expr& e) {
    milp().addRow(name, lb - e.constant, ub - e.constant, e.terms);
  }
  void rowEq(const std::string& name, double rhs, const Expr& e) { row(name, rhs, rhs, e); }
  void rowLe(const std::string& name, double rhs, const Expr& e) { row(name, -kInf, rhs, e); }
  void rowGe(const std::string& name, double rhs, const Expr& e) { row(name, rhs, kInf, e); }

  StateRef blockPrev(int b, int k) const {
    if (k > 0) return StateRef{m_.index.block_on[b][k - 1], 0.0};
    return StateRef{-1, net_.blocks[b].energized_now ? 1.0 : 0.0};
  }
  StateRef switchPrev(int s, int k) const {
    if (k > 0) return StateRef{m_.index.sw_closed[s][k - 1], 0.0};
    return StateRef{-1, net_.switches[s].closed_now ? 1.0 : 0.0};
  }
  bool tgAvailable(int k) const { return in_.tg.bus >= 0 && in_.tg.available[k]; }
  double lineBigM(const Line& l) const { return std::min(l.rating_kva, source_kva_); }
  const std::string& blockName(int b) const { return net_.blocks[b].name; }
  double zBaseOhm() const { return net_.base_kv_ll * net_.base_kv_ll * 1000.0 / net_.base_kva; }
  double sBasePhaseKva() const { return net_.base_kva / 3.0; }
  double vMaxPu2() const { return 1.1025; }
  double vMinPu2() const { return 0.9025; }
  // The band a bus's v column is kept in (scaled), energized or not: a dead bus's v is
  // seen by no row but its switch lines' relaxed Power_voltage rows, so holding it in the
  // band cuts off no plan, and those rows' big-M shrinks from the band's top (1.1025) to
  // its width (0.2): the LP relaxation's fractional switches gain 5.5x less. The TG
  // block's buses are the exception while the TG is out: TG_voltage fixes its bus at 0.
  bool inDeadTgBlock(int bus, int k) const { return net_.buses[bus].block == tg_block_ && !tgAvailable(k); }
  double vLow(int bus, int k) const { return inDeadTgBlock(bus, k) ? 0.0 : kV * vMinPu2(); }
  double vHigh(int bus, int k) const { return bus == in_.tg.bus && !tgAvailable(k) ? 0.0 : kV * vMaxPu2(); }
  // Voltage columns (v, dv) hold kVScale * pu^2: with pu^2 columns the drop
  // coefficients (~1e-5 per kW) made Clp's LP 15x slower.
  static constexpr double kV = ModelIndex::kVScale;

  void addColumns() {
    auto& x = ix();
    x.n = n_;
    const auto nsw = net_.switches.size();
    x.sw_closed.assign(nsw, {});
    x.sw_closing.assign(nsw, {});
    x.ssw_sync.assign(nsw, std::vector<int>(n_, -1));
    for (std::size_t s = 0; s < nsw; ++s) {
      const auto& sw = net_.switches[s];
      for (int k = 0; k < n_; ++k) {
        // Fixing the past: a closed switch stays closed.
        const int y = milp().addBinary(tag("y_sw", "sw=" + sw.name, k));
        if (sw.closed_now) milp().columns[y].lb = 1.0;
        x.sw_closed[s].push_back(y);
        const int c = milp().addBinary(tag("c_sw", "sw=" + sw.name, k));
        if (sw.closed_now) milp().columns[c].ub = 0.0;
        x.sw_closing[s].push_back(c);
        if (sw.kind == SwitchKind::Ssw) {
          const int z = milp().addBinary(tag("z_ssw", "sw=" + sw.name, k));
          if (sw.closed_now) milp().columns[z].ub = 0.0;
          x.ssw_sync[s][k] = z;
        }
      }
    }
    x.block_on.assign(net_.blocks.size(), {});
    x.block_f_hz.assign(net_.blocks.size(), {});
    for (std::size_t b = 0; b < net_.blocks.size(); ++b)
      for (int k = 0; k < n_; ++k) {
        const int y = milp().addBinary(tag("y_bb", "blk=" + net_.blocks[b].name, k));
        // Fixing the past: an energized block stays energized.
        if (net_.blocks[b].energized_now) milp().columns[y].lb = 1.0;
        x.block_on[b].push_back(y);
        x.block_f_hz[b].push_back(milp().addColumn(tag("f_blk", "blk=" + net_.blocks[b].name, k),
                                                   f_nom_hz_ - f_window_hz_,
                                                   f_nom_hz_ + f_window_hz_));
      }
    x.gfm.assign(in_.gfms.size(), {});
    for (std::size_t g = 0; g < in_.gfms.size(); ++g) {
      const auto& G = in_.gfms[g];
      auto& c = x.gfm[g];
      const auto& ph = net_.buses[G.bus].phases;
      const double s3 = G.s_rated_kva / 3.0;
      for (int p = 0; p < 3; ++p) {
        c.p_kw[p].assign(n_, -1);
        c.q_kvar[p].assign(n_, -1);
      }
      for (int k = 0; k < n_; ++k) {
        const std::string who = "gfm=" + G.name;
        for (int p = 0; p < 3; ++p) {
          if (!ph[p]) continue;
          c.p_kw[p][k] = milp().addColumn(tag("p_gfm", who + ",ph=" + kPhaseName[p], k), -s3, s3);
          c.q_kvar[p][k] = milp().addColumn(tag("q_gfm", who + ",ph=" + kPhaseName[p], k), -s3, s3);
        }
        // The scenario's SOC floor (never above the energy left now: a battery already
        // below it may hold or charge, not discharge).
        c.e_kwh.push_back(milp().addColumn(tag("e_gfm", who, k), std::min(G.e_min_kwh, G.e_now_kwh), G.e_max_kwh));
        c.dv_pu2.push_back(milp().addColumn(tag("dv_gfm_scaled", who, k), -kInf, kInf));
        c.dfqss_hz.push_back(milp().addColumn(tag("dfqss_gfm", who, k), -kInf, kInf));
        c.f_hz.push_back(milp().addColumn(tag("f_gfm", who, k), 0.0, kInf));
        c.shift_hz.push_back(milp().addColumn(tag("shift_gfm", who, k), -kInf, kInf));
        c.shift_eff_hz.push_back(milp().addColumn(tag("shift_eff_gfm", who, k), -kInf, kInf));
        c.delta.push_back(milp().addBinary(tag("delta_gfm", who, k)));
        c.rocof.push_back(milp().addColumn(tag("rocof_gfm", who, k), -kInf, kInf));
        c.nadir.push_back(milp().addColumn(tag("nadir_gfm", who, k), -kInf, kInf));
      }
    }
    x.pv_kw.assign(in_.pvs.size(), {});
    for (std::size_t i = 0; i < in_.pvs.size(); ++i)
      for (int k = 0; k < n_; ++k)
        x.pv_kw[i].push_back(milp().addColumn(tag("p_pv", "pv=" + in_.pvs[i].name, k), 0.0,
                                              std::max(0.0, in_.pvs[i].forecast_kw[k])));
    x.house_kw.assign(in_.houses.size(), {});
    x.house_on.assign(in_.houses.size(), std::vector<int>(n_, -1));
    x.house_shed_kw.assign(in_.houses.size(), {});
    for (std::size_t h = 0; h < in_.houses.size(); ++h) {
      const auto& H = in_.houses[h];
      for (int k = 0; k < n_; ++k) {
        const std::string who = "house=" + H.id;
        double lo = 0.0, hi = 0.0, shed = 0.0;
        if (H.has_gei) {
          lo = std::min(0.0, H.lower_kw[k]);
          hi = std::max(0.0, H.upper_kw[k]);
          shed = std::max(0.0, H.lower_kw[k]);
          lo -= shed;
        } else {
          lo = std::min(0.0, H.forecast_kw[k]) - std::max(0.0, H.forecast_kw[k]);
          hi = std::max(0.0, H.forecast_kw[k]);
          shed = std::max(0.0, H.forecast_kw[k]);
          const int on = milp().addBinary(tag("x_house", who, k));
          if (H.picked_up_now) milp().columns[on].lb = 1.0;  // fixing the past
          x.house_on[h][k] = on;
        }
        x.house_kw[h].push_back(milp().addColumn(tag("p_house", who, k), lo, hi));
        x.house_shed_kw[h].push_back(milp().addColumn(tag("shed_house", who, k), 0.0, shed));
      }
    }
    for (int p = 0; p < 3; ++p) {
      x.tg_p_kw[p].assign(n_, -1);
      x.tg_q_kvar[p].assign(n_, -1);
    }
    if (in_.tg.bus >= 0) {
      const auto& ph = net_.buses[in_.tg.bus].phases;
      const double s3 = in_.tg.s_rated_kva / 3.0;
      for (int k = 0; k < n_; ++k)
        for (int p = 0; p < 3; ++p) {
          if (!ph[p]) continue;
          x.tg_p_kw[p][k] = milp().addColumn(tag("p_tg", std::string("ph=") + kPhaseName[p], k), -s3, s3);
          x.tg_q_kvar[p][k] = milp().addColumn(tag("q_tg", std::string("ph=") + kPhaseName[p], k), -s3, s3);
        }
    }
    x.line_p_kw.assign(net_.lines.size(), {});
    x.line_q_kvar.assign(net_.lines.size(), {});
    for (std::size_t l = 0; l < net_.lines.size(); ++l) {
      const auto& L = net_.lines[l];
      const double M = lineBigM(L);
      for (int p = 0; p < 3; ++p) {
        x.line_p_kw[l][p].assign(n_, -1);
        x.line_q_kvar[l][p].assign(n_, -1);
        if (!L.phases[p]) continue;
        for (int k = 0; k < n_; ++k) {
          const std::string who = "line=" + L.name + ",ph=" + kPhaseName[p];
          x.line_p_kw[l][p][k] = milp().addColumn(tag("P", who, k), -M, M);
          x.line_q_kvar[l][p][k] = milp().addColumn(tag("Q", who, k), -M, M);
        }
      }
    }
    x.bus_v_pu2.assign(net_.buses.size(), {});
    for (std::size_t b = 0; b < net_.buses.size(); ++b)
      for (int p = 0; p < 3; ++p) {
        x.bus_v_pu2[b][p].assign(n_, -1);
        if (!net_.buses[b].phases[p]) continue;
        for (int k = 0; k < n_; ++k)
          x.bus_v_pu2[b][p][k] = milp().addColumn(
              tag("v_scaled", "bus=" + net_.buses[b].name + ",ph=" + kPhaseName[p], k),
              vLow(static_cast<int>(b), k), vHigh(static_cast<int>(b), k));
      }
  }

  /// Objective: max sum_k sum_i sum_p P^D_{i,p,k} dt  (restored energy, kWh),
  /// minus shed_penalty * shed energy (the load-shedding slack that keeps every
  /// step feasible) and a tiny cost on the synchronization binaries delta so that
  /// a shift is used only when it is needed. Plus block_weight_kwh for each interval a
  /// load block (no GFM, not the TG) is energized: restored energy alone is indifferent
  /// to which customers get it once the sources are the limit, so without it a block
  /// without PV of its own may wait for the TG.
  void objectiveRestoredEnergy() {
    auto& x = ix();
    for (std::size_t b = 0; b < net_.blocks.size(); ++b)
      if (!src_[b] && static_cast<int>(b) != tg_block_)
        for (int k = 0; k < n_; ++k) {
          milp().columns[x.block_on[b][k]].obj = in_.options.block_weight_kwh;
          milp().tie_break_columns.push_back(x.block_on[b][k]);
        }
    for (std::size_t h = 0; h < in_.houses.size(); ++h)
      for (int k = 0; k < n_; ++k) {
        milp().columns[x.house_kw[h][k]].obj = dt_h_;
        milp().columns[x.house_shed_kw[h][k]].obj = -in_.options.shed_penalty * dt_h_;
      }
    for (auto& g : x.gfm)
      for (int k = 0; k < n_; ++k) {
        milp().columns[g.delta[k]].obj = -1e-3;
        milp().tie_break_columns.push_back(g.delta[k]);
      }
  }

  /// Bus_Block_3: y^L_{ij,t+k} = y^BB_{b,t+k} for lines (i,j) inside block b;
  /// Bus_Block_4: y^B_{i,t+k} = y^BB_{b,t+k} for buses i in block b.
  /// Imposed exactly by identification: in-block lines and buses use their
  /// block's column; switch lines use the switch's column.
  void busBlock3and4() {
    line_on_.assign(net_.lines.size(), {});
    for (std::size_t l = 0; l < net_.lines.size(); ++l) {
      const auto& L = net_.lines[l];
      line_on_[l] = L.switch_index >= 0 ? ix().sw_closed[L.switch_index]
                                        : ix().block_on[net_.buses[L.from].block];
    }
    bus_on_.assign(net_.buses.size(), {});
    for (std::size_t b = 0; b < net_.buses.size(); ++b)
      bus_on_[b] = ix().block_on[net_.buses[b].block];
  }

  /// ESW_1: y^L_{ij,t+k} <= y^B_{i,t+k-1} + y^B_{j,t+k-1}
  /// (an ESW closes only if one side was energized in the previous interval).
  void esw1() {
    for (std::size_t s = 0; s < net_.switches.size(); ++s) {
      const auto& sw = net_.switches[s];
      if (sw.kind != SwitchKind::Esw) continue;
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().sw_closed[s][k], 1.0);
        blockPrev(sw.block_a, k).addTo(e, -1.0);
        blockPrev(sw.block_b, k).addTo(e, -1.0);
        rowLe(tag("ESW_1", "sw=" + sw.name, k), 0.0, e);
      }
    }
  }

  /// ESW_2: 0 <= dy^L_{ij,t+k} <= 2 - y^B_{i,t+k-1} - y^B_{j,t+k-1}, with the
  /// closing binary c = dy = y[k] - y[k-1] (switches never open within the plan).
  /// An ESW never closes between two energized blocks.
  void esw2() {
    for (std::size_t s = 0; s < net_.switches.size(); ++s) {
      const auto& sw = net_.switches[s];
      closingDefinition(static_cast<int>(s));
      if (sw.kind != SwitchKind::Esw) continue;
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().sw_closing[s][k], 1.0);
        blockPrev(sw.block_a, k).addTo(e, 1.0);
        blockPrev(sw.block_b, k).addTo(e, 1.0);
        rowLe(tag("ESW_2", "sw=" + sw.name, k), 2.0, e);
      }
    }
  }

  // Options::sync_before_pickup_first: in interval 1, a synchronizing SSW close and an ESW
  // close exclude each other. Options::no_sync_first: no synchronizing close in interval 1
  // (z = 0 makes SSW_1's c + y_a + y_b <= 2).
  void syncBeforePickup() {
    if (n_ < 1) return;
    if (in_.options.no_sync_first)
      for (std::size_t s = 0; s < net_.switches.size(); ++s)
        if (net_.switches[s].kind == SwitchKind::Ssw && ix().ssw_sync[s][0] >= 0) milp().columns[ix().ssw_sync[s][0]].ub = 0.0;
    if (!in_.options.sync_before_pickup_first) return;
    for (std::size_t s = 0; s < net_.switches.size(); ++s) {
      if (net_.switches[s].kind != SwitchKind::Ssw || ix().ssw_sync[s][0] < 0) continue;
      for (std::size_t e = 0; e < net_.switches.size(); ++e) {
        if (net_.switches[e].kind != SwitchKind::Esw) continue;
        Expr x;
        x.add(ix().ssw_sync[s][0], 1.0).add(ix().sw_closing[e][0], 1.0);
        rowLe(tag("sync_before_pickup", "sw=" + net_.switches[s].name + "," + net_.switches[e].name, 0), 1.0, x);
      }
    }
  }

  // c[k] = y[k] - y[k-1] >= 0 for every switch (the dy of ESW_2 and SSW_1).
  void closingDefinition(int s) {
    const auto& sw = net_.switches[s];
    for (int k = 0; k < n_; ++k) {
      Expr e;
      e.add(ix().sw_closing[s][k], 1.0).add(ix().sw_closed[s][k], -1.0);
      switchPrev(s, k).addTo(e, 1.0);
      rowEq(tag("switch_step", "sw=" + sw.name, k), 0.0, e);
    }
  }

  /// SSW_0: y^L_{ij,t+k} <= y^B_{i,t+k-1} + y^B_{j,t+k-1}
  /// (an SSW may also close when both sides are energized).
  void ssw0() {
    for (std::size_t s = 0; s < net_.switches.size(); ++s) {
      const auto& sw = net_.switches[s];
      if (sw.kind != SwitchKind::Ssw) continue;
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().sw_closed[s][k], 1.0);
        blockPrev(sw.block_a, k).addTo(e, -1.0);
        blockPrev(sw.block_b, k).addTo(e, -1.0);
        rowLe(tag("SSW_0", "sw=" + sw.name, k), 0.0, e);
      }
    }
  }

  /// SSW_1: z^L_{ij,t+k} = dy^L_{ij,t+k} (y^B_{i,t+k-1} + y^B_{j,t+k-1} - y^L_{ij,t+k}).
  /// With c = dy binary and y^L = 1 whenever c = 1, the product equals
  /// c AND y^B_i[k-1] AND y^B_j[k-1] (closing between two live islands); it is
  /// linearized exactly: z <= c, z <= y_i[k-1], z <= y_j[k-1],
  /// z >= c + y_i[k-1] + y_j[k-1] - 2. The explicit closing binary avoids the
  /// compact form that CBC's preprocessing mishandles (notes/milp.md).
  void ssw1() {
    for (std::size_t s = 0; s < net_.switches.size(); ++s) {
      const auto& sw = net_.switches[s];
      if (sw.kind != SwitchKind::Ssw) continue;
      for (int k = 0; k < n_; ++k) {
        const int z = ix().ssw_sync[s][k];
        const std::string who = "sw=" + sw.name;
        rowLe(tag("SSW_1_c", who, k), 0.0, Expr{}.add(z, 1.0).add(ix().sw_closing[s][k], -1.0));
        Expr ea;
        ea.add(z, 1.0);
        blockPrev(sw.block_a, k).addTo(ea, -1.0);
        rowLe(tag("SSW_1_a", who, k), 0.0, ea);
        Expr eb;
        eb.add(z, 1.0);
        blockPrev(sw.block_b, k).addTo(eb, -1.0);
        rowLe(tag("SSW_1_b", who, k), 0.0, eb);
        Expr e;
        e.add(z, 1.0).add(ix().sw_closing[s][k], -1.0);
        blockPrev(sw.block_a, k).addTo(e, -1.0);
        blockPrev(sw.block_b, k).addTo(e, -1.0);
        rowGe(tag("SSW_1_and", who, k), -2.0, e);
      }
    }
  }

  /// SSW_P: -(1 - z) M - eps <= P_ij <= eps + (1 - z) M;  SSW_Q likewise for Q.
  /// Per phase of the switch line, M = the line's flow bound.
  void sswPQ() {
    const double eps = in_.options.eps_flow_kw;
    for (std::size_t l = 0; l < net_.lines.size(); ++l) {
      const auto& L = net_.lines[l];
      if (L.switch_index < 0 || net_.switches[L.switch_index].kind != SwitchKind::Ssw) continue;
      const double M = lineBigM(L);
      for (int k = 0; k < n_; ++k) {
        const int z = ix().ssw_sync[L.switch_index][k];
        for (int p = 0; p < 3; ++p) {
          if (!L.phases[p]) continue;
          const std::string who = "sw=" + net_.switches[L.switch_index].name + ",ph=" + kPhaseName[p];
          for (int pq = 0; pq < 2; ++pq) {
            const int f = pq == 0 ? ix().line_p_kw[l][p][k] : ix().line_q_kvar[l][p][k];
            const std::string fam = pq == 0 ? "SSW_P" : "SSW_Q";
            rowLe(tag(fam + "_up", who, k), eps + M, Expr{}.add(f, 1.0).add(z, M));
            rowGe(tag(fam + "_lo", who, k), -eps - M, Expr{}.add(f, 1.0).add(z, -M));
          }
        }
      }
    }
  }

  /// SSW_F: -(1 - y^L) M - eps <= f_i - f_j <= eps + (1 - y^L) M, with f the
  /// island frequency of each side's block and M twice the frequency window.
  void sswF() {
    const double eps = in_.options.eps_f_hz;
    const double M = 2.0 * f_window_hz_;
    for (std::size_t s = 0; s < net_.switches.size(); ++s) {
      const auto& sw = net_.switches[s];
      if (sw.kind != SwitchKind::Ssw) continue;
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().block_f_hz[sw.block_a][k], 1.0)
            .add(ix().block_f_hz[sw.block_b][k], -1.0)
            .add(ix().sw_closed[s][k], M);
        rowLe(tag("SSW_F_up", "sw=" + sw.name, k), eps + M, e);
        Expr e2;
        e2.add(ix().block_f_hz[sw.block_a][k], 1.0)
            .add(ix().block_f_hz[sw.block_b][k], -1.0)
            .add(ix().sw_closed[s][k], -M);
        rowGe(tag("SSW_F_lo", "sw=" + sw.name, k), -eps - M, e2);
      }
    }
  }

  /// One island, one frequency: SSW_F with eps = 0 applied to closed ESWs,
  /// |f_i - f_j| <= (1 - y^L) M, so that GFMs merged through any chain of
  /// closed switches share the island frequency.
  void eswSameIsland() {
    const double M = 2.0 * f_window_hz_;
    for (std::size_t s = 0; s < net_.switches.size(); ++s) {
      const auto& sw = net_.switches[s];
      if (sw.kind != SwitchKind::Esw) continue;
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().block_f_hz[sw.block_a][k], 1.0)
            .add(ix().block_f_hz[sw.block_b][k], -1.0)
            .add(ix().sw_closed[s][k], M);
        rowLe(tag("island_f_up", "sw=" + sw.name, k), M, e);
        Expr e2;
        e2.add(ix().block_f_hz[sw.block_a][k], 1.0)
            .add(ix().block_f_hz[sw.block_b][k], -1.0)
            .add(ix().sw_closed[s][k], -M);
        rowGe(tag("island_f_lo", "sw=" + sw.name, k), -M, e2);
      }
    }
  }

  /// Bus_Block_1: y^BB_{b,t+k} >= y^L_{ij,t+k} for (i,j) in W_b, and, as the
  /// paper's text states ("a bus block becomes active only if at least one switch
  /// connected to it has been activated"), a block without a source turns on only
  /// in an interval where one of its switches closes:
  /// y^BB_b[k] - y^BB_b[k-1] <= sum_{W_b} c[k]. With ESW_1/SSW_0 this makes every
  /// energized block reach a source (GFM block or available TG).
  void busBlock1() {
    std::vector<std::vector<int>> w(net_.blocks.size());
    for (std::size_t s = 0; s < net_.switches.size(); ++s) {
      const auto& sw = net_.switches[s];
      w[sw.block_a].push_back(static_cast<int>(s));
      w[sw.block_b].push_back(static_cast<int>(s));
      for (int k = 0; k < n_; ++k)
        for (int b : {sw.block_a, sw.block_b})
          rowGe(tag("Bus_Block_1", "blk=" + blockName(b) + ",sw=" + sw.name, k), 0.0,
                Expr{}.add(ix().block_on[b][k], 1.0).add(ix().sw_closed[s][k], -1.0));
    }
    for (std::size_t b = 0; b < net_.blocks.size(); ++b) {
      if (src_[b] || static_cast<int>(b) == tg_block_) continue;
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().block_on[b][k], 1.0);
        blockPrev(static_cast<int>(b), k).addTo(e, -1.0);
        for (int s : w[b]) e.add(ix().sw_closing[s][k], -1.0);
        rowLe(tag("Bus_Block_1_src", "blk=" + blockName(static_cast<int>(b)), k), 0.0, e);
      }
    }
    w_ = std::move(w);
  }
  std::vector<std::vector<int>> w_;

  /// Bus_Block_2: y^BB_{b,t+k} >= y^BB_{b,t+k-1} (energized blocks stay energized).
  void busBlock2() {
    for (std::size_t b = 0; b < net_.blocks.size(); ++b) {
      if (static_cast<int>(b) == tg_block_) continue;  // the TG follows its schedule
      for (int k = 1; k < n_; ++k)
        rowGe(tag("Bus_Block_2", "blk=" + blockName(static_cast<int>(b)), k), 0.0,
              Expr{}.add(ix().block_on[b][k], 1.0).add(ix().block_on[b][k - 1], -1.0));
    }
  }

  /// Bus_Block_5: sum_{W_b} y^L[k] - sum_{W_b} y^L[k-1] <= M y^BB_b + 1.
  /// Taken with y^BB_b at k-1 (with y^BB_b[k] the row is implied by
  /// Bus_Block_1): a block that was dead closes at most one of its switches in
  /// the interval it is energized, so two islands never merge through a dead
  /// block without synchronization. M = |W_b|.
  void busBlock5() {
    for (std::size_t b = 0; b < net_.blocks.size(); ++b) {
      if (w_[b].size() < 2) continue;
      const double M = static_cast<double>(w_[b].size());
      for (int k = 0; k < n_; ++k) {
        Expr e;
        for (int s : w_[b]) e.add(ix().sw_closing[s][k], 1.0);
        blockPrev(static_cast<int>(b), k).addTo(e, -M);
        rowLe(tag("Bus_Block_5", "blk=" + blockName(static_cast<int>(b)), k), 1.0, e);
      }
    }
  }

  /// line_power_1: -M y^L_ij <= P_ij <= M y^L_ij;  line_power_2: same for Q.
  /// M = min(line rating, total source capacity), from the data. The big-M rows
  /// are written for switch lines only: the lines inside a block form a tree
  /// (validate() checks it) whose bus injections are all zero while the block is
  /// dead (houses, PVs and GFMs are tied to y^BB, its switch lines carry nothing),
  /// so its flows are zero then anyway; for them M is just the column bound.
  void linePower12() {
    for (std::size_t l = 0; l < net_.lines.size(); ++l) {
      const auto& L = net_.lines[l];
      if (L.switch_index < 0) continue;
      const double M = lineBigM(L);
      for (int k = 0; k < n_; ++k)
        for (int p = 0; p < 3; ++p) {
          if (!L.phases[p]) continue;
          const std::string who = "line=" + L.name + ",ph=" + kPhaseName[p];
          for (int pq = 0; pq < 2; ++pq) {
            const int f = pq == 0 ? ix().line_p_kw[l][p][k] : ix().line_q_kvar[l][p][k];
            const std::string fam = pq == 0 ? "line_power_1" : "line_power_2";
            rowLe(tag(fam + "_up", who, k), 0.0, Expr{}.add(f, 1.0).add(line_on_[l][k], -M));
            rowGe(tag(fam + "_lo", who, k), 0.0, Expr{}.add(f, 1.0).add(line_on_[l][k], M));
          }
        }
    }
  }

  /// line_power_flow_1: P_ij = sum_{l in N_j} P_jl + p_j  (per phase, lossless);
  /// line_power_flow_2: Q likewise. p_j = houses - PV - GFM - TG at bus j; a PV's
  /// and a house's power are split equally over its phases, houses draw
  /// q = kvar_per_kw * p, PVs run at unity power factor.
  void linePowerFlow12() {
    const auto nbus = net_.buses.size();
    for (int k = 0; k < n_; ++k) {
      std::vector<std::array<Expr, 3>> pb(nbus), qb(nbus);
      for (std::size_t l = 0; l < net_.lines.size(); ++l) {
        const auto& L = net_.lines[l];
        for (int p = 0; p < 3; ++p) {
          if (!L.phases[p]) continue;
          pb[L.to][p].add(ix().line_p_kw[l][p][k], 1.0);
          pb[L.from][p].add(ix().line_p_kw[l][p][k], -1.0);
          qb[L.to][p].add(ix().line_q_kvar[l][p][k], 1.0);
          qb[L.from][p].add(ix().line_q_kvar[l][p][k], -1.0);
        }
      }
      for (std::size_t g = 0; g < in_.gfms.size(); ++g)
        for (int p = 0; p < 3; ++p) {
          pb[in_.gfms[g].bus][p].add(ix().gfm[g].p_kw[p][k], 1.0);
          qb[in_.gfms[g].bus][p].add(ix().gfm[g].q_kvar[p][k], 1.0);
        }
      for (std::size_t i = 0; i < in_.pvs.size(); ++i) {
        const auto& P = in_.pvs[i];
        const double share = 1.0 / countPhases(P.phases);
        for (int p = 0; p < 3; ++p)
          if (P.phases[p]) pb[P.bus][p].add(ix().pv_kw[i][k], share);
      }
      for (std::size_t h = 0; h < in_.houses.size(); ++h) {
        const auto& H = in_.houses[h];
        const double share = 1.0 / countPhases(H.phases);
        for (int p = 0; p < 3; ++p)
          if (H.phases[p]) {
            pb[H.bus][p].add(ix().house_kw[h][k], -share);
            qb[H.bus][p].add(ix().house_kw[h][k], -share * H.kvar_per_kw);
          }
      }
      if (in_.tg.bus >= 0)
        for (int p = 0; p < 3; ++p) {
          pb[in_.tg.bus][p].add(ix().tg_p_kw[p][k], 1.0);
          qb[in_.tg.bus][p].add(ix().tg_q_kvar[p][k], 1.0);
        }
      for (std::size_t b = 0; b < nbus; ++b)
        for (int p = 0; p < 3; ++p) {
          if (!net_.buses[b].phases[p]) continue;
          const std::string who = "bus=" + net_.buses[b].name + ",ph=" + kPhaseName[p];
          if (!pb[b][p].terms.empty()) rowEq(tag("line_power_flow_1", who, k), 0.0, pb[b][p]);
          if (!qb[b][p].terms.empty()) rowEq(tag("line_power_flow_2", who, k), 0.0, qb[b][p]);
        }
    }
  }

  /// line_voltage_3: 0.9025 y^B_j <= v_j <= 1.1025 y^B_j (per phase; v = |V|^2).
  /// Both sides are the column bounds (vLow, vHigh): a dead bus's v is then held in
  /// the band instead of zero, which no other row can observe (its switch lines are
  /// relaxed, its flows are zero). A row is written only where the lower bound is 0
  /// (the TG block while the TG is out).
  void lineVoltage3() {
    for (std::size_t b = 0; b < net_.buses.size(); ++b)
      for (int p = 0; p < 3; ++p) {
        if (!net_.buses[b].phases[p]) continue;
        for (int k = 0; k < n_; ++k) {
          if (vLow(static_cast<int>(b), k) > 0.0) continue;
          const std::string who = "bus=" + net_.buses[b].name + ",ph=" + kPhaseName[p];
          const int v = ix().bus_v_pu2[b][p][k];
          rowGe(tag("line_voltage_3_lo", who, k), 0.0, Expr{}.add(v, 1.0).add(bus_on_[b][k], -vMinPu2() * kV));
        }
      }
  }

  /// Power_voltage_1/2: v_j <=/>= v_i - 2 (Rbar_ij P_ij + Xbar_ij Q_ij) +/- M (1 - y^L_ij)
  /// (v_i times ratio^2 for regulators and transformers).
  /// Only switch lines need the big-M: inside a block both ends and the flows are
  /// zero when the block is dead, so the equality holds exactly either way.
  /// A switch line keeps its impedance: six of IEEE 123's fourteen switches are real line
  /// segments (the paper treats every switch as negligible impedance).
  /// M = the largest |v_j - ratio^2 v_i| the voltage columns' bounds allow (vLow, vHigh):
  /// 0.2 pu^2 but next to the TG's bus while the TG is out.
  void powerVoltage12() {
    const double sb = sBasePhaseKva();
    for (std::size_t l = 0; l < net_.lines.size(); ++l) {
      const auto& L = net_.lines[l];
      const double zb = L.z_base_ohm > 0 ? L.z_base_ohm : zBaseOhm();
      for (int k = 0; k < n_; ++k)
        for (int p = 0; p < 3; ++p) {
          if (!L.phases[p]) continue;
          Expr e;
          e.add(ix().bus_v_pu2[L.to][p][k], 1.0)
              .add(ix().bus_v_pu2[L.from][p][k], -L.v_ratio[p] * L.v_ratio[p]);
          for (int q = 0; q < 3; ++q) {
            if (!L.phases[q]) continue;
            const double cr = kV * 2.0 * (L.rbar_ohm[p][q] / zb) / sb;
            const double cx = kV * 2.0 * (L.xbar_ohm[p][q] / zb) / sb;
            e.add(ix().line_p_kw[l][q][k], cr).add(ix().line_q_kvar[l][q][k], cx);
          }
          const std::string who = "line=" + L.name + ",ph=" + kPhaseName[p];
          if (L.switch_index < 0) {
            rowEq(tag("Power_voltage", who, k), 0.0, e);
            continue;
          }
          const double r2 = L.v_ratio[p] * L.v_ratio[p];
          const double M = std::max(vHigh(L.to, k) - r2 * vLow(L.from, k), r2 * vHigh(L.from, k) - vLow(L.to, k));
          Expr up = e, lo = e;
          up.add(line_on_[l][k], M);
          lo.add(line_on_[l][k], -M);
          rowLe(tag("Power_voltage_1", who, k), M, up);
          rowGe(tag("Power_voltage_2", who, k), -M, lo);
        }
    }
  }

  /// Drop_voltage: v_{i,p,t+k} = (V*)^2 + dv^cc_{i,t+k} at the GFM bus, all
  /// phases, while its block is energized (big-M 2.3 pu^2 otherwise).
  void dropVoltage() {
    const double M = 2.3 * kV;
    for (std::size_t g = 0; g < in_.gfms.size(); ++g) {
      const auto& G = in_.gfms[g];
      const double v2 = kV * G.v_ref_pu * G.v_ref_pu;
      for (int k = 0; k < n_; ++k)
        for (int p = 0; p < 3; ++p) {
          const int v = ix().bus_v_pu2[G.bus][p][k];
          if (v < 0) continue;
          const int on = bus_on_[G.bus][k];
          const std::string who = "gfm=" + G.name + ",ph=" + kPhaseName[p];
          Expr e;
          e.add(v, 1.0).add(ix().gfm[g].dv_pu2[k], -1.0);
          Expr up = e, lo = e;
          up.add(on, M);
          lo.add(on, -M);
          rowLe(tag("Drop_voltage_up", who, k), v2 + M, up);
          rowGe(tag("Drop_voltage_lo", who, k), v2 - M, lo);
        }
    }
  }

  /// Voltage_boundary: -0.1025 (V*)^2 <= dv <= 0.1025 (V*)^2 (bounds of dv).
  void voltageBoundary() {
    for (std::size_t g = 0; g < in_.gfms.size(); ++g) {
      const double v2 = kV * in_.gfms[g].v_ref_pu * in_.gfms[g].v_ref_pu;
      for (int k = 0; k < n_; ++k) {
        auto& c = milp().columns[ix().gfm[g].dv_pu2[k]];
        c.lb = -0.1025 * v2;
        c.ub = 0.1025 * v2;
      }
    }
  }

  double sumP(std::size_t g, int k, Expr& e, double coef) {
    for (int p = 0; p < 3; ++p) e.add(ix().gfm[g].p_kw[p][k], coef);
    return 0.0;
  }

  /// Drop_frequency: df^QSS_{i,t+k} = f* sum_p P^ES_{i,p,t+k} / (S^rat_i (D_i + k^f_i)).
  void dropFrequency() {
    for (std::size_t g = 0; g < in_.gfms.size(); ++g) {
      const auto& G = in_.gfms[g];
      const double a = G.f_nom_hz / (G.s_rated_kva * (G.damping_pu + G.droop_pu));
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().gfm[g].dfqss_hz[k], 1.0);
        sumP(g, k, e, -a);
        rowEq(tag("Drop_frequency", "gfm=" + G.name, k), 0.0, e);
      }
    }
  }

  /// Frequency_boundary: -qss_max <= df^QSS <= qss_max (bounds of df^QSS).
  void frequencyBoundary() {
    for (std::size_t g = 0; g < in_.gfms.size(); ++g)
      for (int k = 0; k < n_; ++k) {
        // Held for every output within the stated mismatch of the planned one; never below
        // half the limit (the output now may already sit nearer the limit than that).
        const auto& G = in_.gfms[g];
        const double room = G.f_nom_hz * G.step_mismatch_kw / (G.s_rated_kva * (G.damping_pu + G.droop_pu));
        const double qss = std::max(G.qss_max_dev_hz - room, 0.5 * G.qss_max_dev_hz);
        auto& c = milp().columns[ix().gfm[g].dfqss_hz[k]];
        c.lb = -qss;
        c.ub = qss;
      }
  }

  /// synchronization: f_{i,t+k} = f* (1 - sum_p P^ES / (S (D + k^f))) + df*_{i,t+k} delta_{i,t+k}
  /// = f* - df^QSS + shift_eff. The product shift * delta (continuous times
  /// binary) is linearized exactly with the shift bounds L, U:
  /// L delta <= shift_eff <= U delta, shift - U (1-delta) <= shift_eff <= shift - L (1-delta).
  /// The GFM's frequency is its block's island frequency.
  void synchronization() {
    for (std::size_t g = 0; g < in_.gfms.size(); ++g) {
      const auto& G = in_.gfms[g];
      const auto& c = ix().gfm[g];
      const double L = G.syn_min_hz, U = G.syn_max_hz;
      const std::string who = "gfm=" + G.name;
      for (int k = 0; k < n_; ++k) {
        rowEq(tag("synchronization", who, k), G.f_nom_hz,
              Expr{}.add(c.f_hz[k], 1.0).add(c.dfqss_hz[k], 1.0).add(c.shift_eff_hz[k], -1.0));
        rowGe(tag("syn_product_lo", who, k), 0.0, Expr{}.add(c.shift_eff_hz[k], 1.0).add(c.delta[k], -L));
        rowLe(tag("syn_product_up", who, k), 0.0, Expr{}.add(c.shift_eff_hz[k], 1.0).add(c.delta[k], -U));
        rowGe(tag("syn_product_lo2", who, k), -U,
              Expr{}.add(c.shift_eff_hz[k], 1.0).add(c.shift_hz[k], -1.0).add(c.delta[k], -U));
        rowLe(tag("syn_product_up2", who, k), -L,
              Expr{}.add(c.shift_eff_hz[k], 1.0).add(c.shift_hz[k], -1.0).add(c.delta[k], -L));
        rowEq(tag("gfm_block_frequency", who, k), 0.0,
              Expr{}.add(ix().block_f_hz[net_.buses[G.bus].block][k], 1.0).add(c.f_hz[k], -1.0));
      }
    }
  }

  /// syn_frequency_bound: df_syn_min <= df*_{i,t+k} <= df_syn_max (bounds of shift).
  void synFrequencyBound() {
    for (std::size_t g = 0; g < in_.gfms.size(); ++g)
      for (int k = 0; k < n_; ++k) {
        auto& c = milp().columns[ix().gfm[g].shift_hz[k]];
        c.lb = in_.gfms[g].syn_min_hz;
        c.ub = in_.gfms[g].syn_max_hz;
      }
  }

  /// battery ch_dis: E_{t+k} = E_{t+k-1} - dt sum_p P^ES_{p,t+k} (discharge
  /// positive, no conversion losses), 0 <= E <= E_max.
  void batteryChDis() {
    for (std::size_t g = 0; g < in_.gfms.size(); ++g) {
      const auto& G = in_.gfms[g];
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().gfm[g].e_kwh[k], 1.0);
        if (k > 0)
          e.add(ix().gfm[g].e_kwh[k - 1], -1.0);
        else
          e.add(-G.e_now_kwh);
        sumP(g, k, e, dt_h_);
        const double tol = k == 0 ? in_.options.state_tolerance : 0.0;
        row(tag("battery_ch_dis", "gfm=" + G.name, k), -tol, tol, e);
      }
    }
  }

  // Inscribed regular polygon of `sides` sides for P^2 + Q^2 <= r^2 (scaled by
  // `on`, a column, or by the constant `on_value` when on < 0).
  void polygon(const std::string& fam, const std::string& who, int k, int pc, int qc, double r,
               int on, double on_value) {
    const int n = in_.options.polygon_sides;
    const double rin = r * std::cos(std::numbers::pi / n);
    for (int m = 0; m < n; ++m) {
      const double th = 2.0 * std::numbers::pi * m / n;
      // Snap cos/sin of multiples of pi/2 to exact 0 / +-1 (no 1e-16 coefficients).
      auto snap = [](double v) { return std::abs(v) < 1e-12 ? 0.0 : v; };
      Expr e;
      e.add(pc, snap(std::cos(th))).add(qc, snap(std::sin(th)));
      if (on >= 0) {
        e.add(on, -rin);
        rowLe(tag(fam, who + ",side=" + std::to_string(m), k), 0.0, e);
      } else {
        rowLe(tag(fam, who + ",side=" + std::to_string(m), k), rin * on_value, e);
      }
    }
  }

  /// Power_capacity_limit: max_p (P^ES_p)^2 + (Q^ES_p)^2 <= (S^rat / 3)^2, per
  /// phase, as the inscribed regular polygon with polygon_sides (>= 12) sides:
  /// P cos(th_m) + Q sin(th_m) <= (S/3) cos(pi/n) y^BB. The polygon never allows
  /// more than the rating; it cuts at most 1 - cos(pi/n) of it (1.92 % at 16
  /// sides, 3.41 % at 12), checked by the test milp_polygon. y^BB makes a dead
  /// GFM block inject nothing. S^rat is scaled by options.capacity_fraction (1 = the
  /// rating; the controller plans with a margin).
  void powerCapacityLimit() {
    for (std::size_t g = 0; g < in_.gfms.size(); ++g) {
      const auto& G = in_.gfms[g];
      for (int k = 0; k < n_; ++k)
        for (int p = 0; p < 3; ++p) {
          if (ix().gfm[g].p_kw[p][k] < 0) continue;
          polygon("Power_capacity_limit", "gfm=" + G.name + ",ph=" + kPhaseName[p], k,
                  ix().gfm[g].p_kw[p][k], ix().gfm[g].q_kvar[p][k],
                  in_.options.capacity_fraction * G.s_rated_kva / 3.0,
                  bus_on_[G.bus][k], 1.0);
        }
    }
  }

  // sum_p P[k] - sum_p P[k-1] into e times coef (P at k = 0 is the given output).
  void stepP(std::size_t g, int k, Expr& e, double coef) {
    sumP(g, k, e, coef);
    if (k > 0)
      sumP(g, k - 1, e, -coef);
    else
      e.add(-coef * in_.gfms[g].p_now_kw);
  }

  /// RoCoF_frequency: f^RoCoF = f* sum_p dP^ES / (2 S^rat H) in Hz/s (the paper
  /// omits f*; this is the Hz/s form), dP the step between consecutive intervals;
  /// rocof_frequency_bound: -rocof_max <= f^RoCoF <= rocof_max.
  void rocofFrequency() {
    for (std::size_t g = 0; g < in_.gfms.size(); ++g) {
      const auto& G = in_.gfms[g];
      const double a = G.f_nom_hz / (2.0 * G.h_s * G.s_rated_kva);
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().gfm[g].rocof[k], 1.0);
        stepP(g, k, e, -a);
        const double tol = k == 0 ? in_.options.state_tolerance : 0.0;
        row(tag("RoCoF_frequency", "gfm=" + G.name, k), -tol, tol, e);
        const auto [rlo, rhi] = robust(-G.rocof_max_hz_per_s, G.rocof_max_hz_per_s, a, G);
        rowLe(tag("rocof_bound_up", "gfm=" + G.name, k), rhi, Expr{}.add(ix().gfm[g].rocof[k], 1.0));
        rowGe(tag("rocof_bound_lo", "gfm=" + G.name, k), rlo, Expr{}.add(ix().gfm[g].rocof[k], 1.0));
        // The rate of a load step and a shift together, at every t (VsgResponse.h): the
        // paper's row above is its t = 0+ value without the shift.
        const double scale = k == 0 ? G.first_step_scale : 1.0;
        const auto& pts = responsePoints(g, dynamics::ResponseQuantity::kRate, k);
        for (std::size_t j = 0; j < pts.size(); ++j) {
          Expr rate;
          stepP(g, k, rate, pts[j].per_kw);
          stepShift(g, k, rate, pts[j].per_hz);
          const auto [lo, hi] = robust(-scale * G.rocof_max_hz_per_s, scale * G.rocof_max_hz_per_s, pts[j].per_kw, G);
          row(tag("rocof_response", "gfm=" + G.name + ",point=" + std::to_string(j), k), lo, hi, rate);
        }
      }
    }
  }

  // A response row's range [lo, hi] on u dP + v d_shift made to hold for every load step
  // within the GFM's stated mismatch of the planned one: narrowed by |u| E on both sides,
  // never past the point of the range nearest 0 (no step at all keeps a feasible row: the
  // mismatch of the loads already served is there whatever the plan does).
  static std::pair<double, double> robust(double lo, double hi, double per_kw, const Gfm& G) {
    const double room = std::abs(per_kw) * G.step_mismatch_kw;
    const double mid = std::clamp(0.0, lo, hi);
    return {std::min(lo + room, mid), std::max(hi - room, mid)};
  }

  // shift_eff[k] - shift_eff[k-1] into e times coef (at k = 0 the shift applied now).
  void stepShift(std::size_t g, int k, Expr& e, double coef) {
    e.add(ix().gfm[g].shift_eff_hz[k], coef);
    if (k > 0)
      e.add(ix().gfm[g].shift_eff_hz[k - 1], -coef);
    else
      e.add(-coef * in_.gfms[g].shift_now_hz);
  }

  // The points of VsgResponse.h's rows for GFM g: 32 sides for the interval applied now, 16
  // for the later ones (re-planned before they are applied; 16 sides is a little more
  // conservative and halves their rows).
  const std::vector<dynamics::ResponsePoint>& responsePoints(std::size_t g, dynamics::ResponseQuantity what, int k) {
    const int sides = k == 0 ? 32 : 16;
    auto key = std::make_tuple(g, what, sides);
    auto it = response_points_.find(key);
    if (it != response_points_.end()) return it->second;
    const auto& G = in_.gfms[g];
    const dynamics::VsgParams p{G.s_rated_kva, G.h_s, G.damping_pu, G.droop_pu, G.governor_tau_s};
    return response_points_[key] = dynamics::responseHull(p, what, sides, G.f_nom_hz);
  }
  std::map<std::tuple<std::size_t, dynamics::ResponseQuantity, int>, std::vector<dynamics::ResponsePoint>>
      response_points_;

  /// nad_frequency: df^nad = f* sum_p dP^ES / (S^rat (D + k^f)) (1 + gamma);
  /// nad_frequency_bound: -nadir_max <= df^nad <= nadir_max (the paper's rows, for a load
  /// step alone; df^nad is the plan's reported nadir).
  /// Not in the paper: the deviation of the load step and the reference shift together,
  /// from VsgResponse.h's closed form (the shift's response is not the load step's: it
  /// has its own overshoot and a RoCoF at t = 0+), bounded at every t.
  void nadFrequency() {
    for (std::size_t g = 0; g < in_.gfms.size(); ++g) {
      const auto& G = in_.gfms[g];
      const double a = G.f_nom_hz * (1.0 + G.gamma) / (G.s_rated_kva * (G.damping_pu + G.droop_pu));
      for (int k = 0; k < n_; ++k) {
        Expr e;
        e.add(ix().gfm[g].nadir[k], 1.0);
        stepP(g, k, e, -a);
        const double tol = k == 0 ? in_.options.state_tolerance : 0.0;
        row(tag("nad_frequency", "gfm=" + G.name, k), -tol, tol, e);
        const auto [nlo, nhi] = robust(-G.nadir_max_dev_hz, G.nadir_max_dev_hz, a, G);
        rowLe(tag("nad_bound_up", "gfm=" + G.name, k), nhi, Expr{}.add(ix().gfm[g].nadir[k], 1.0));
        rowGe(tag("nad_bound_lo", "gfm=" + G.name, k), nlo, Expr{}.add(ix().gfm[g].nadir[k], 1.0));
        // The deviation of a load step and a shift together, at every t (VsgResponse.h):
        // within the nadir bound, and, from the previous interval's frequency, inside the
        // absolute band [f_min, f_max] (the relative bound alone lets a step that starts
        // from a low QSS dip below the band grid_sim checks). Now already outside the band
        // (after a disturbance): no step further out.
        const double scale = k == 0 ? G.first_step_scale : 1.0;
        const bool band = G.f_min_hz > 0.0 || G.f_max_hz < 1e5;
        const auto& pts = responsePoints(g, dynamics::ResponseQuantity::kDeviation, k);
        for (std::size_t j = 0; j < pts.size(); ++j) {
          Expr dev;
          stepP(g, k, dev, pts[j].per_kw);
          stepShift(g, k, dev, pts[j].per_hz);
          const std::string who = "gfm=" + G.name + ",point=" + std::to_string(j);
          double lo = -scale * G.nadir_max_dev_hz, hi = scale * G.nadir_max_dev_hz;
          if (band && k == 0) {  // one row: the previous frequency is the given one
            // Outside the band already: at most a twentieth of the nadir bound further
            // out. Not zero: the rows' points lie a little outside the response curve, so
            // a zero room would forbid the steps back towards the band as well.
            const double out = kOutsideBandRoom * G.nadir_max_dev_hz;
            lo = std::max(lo, scale * (G.f_now_hz >= G.f_min_hz ? G.f_min_hz - G.f_now_hz : -out));
            hi = std::min(hi, scale * (G.f_now_hz <= G.f_max_hz ? G.f_max_hz - G.f_now_hz : out));
          }
          auto [rlo, rhi] = robust(lo, hi, pts[j].per_kw, G);
          if (band && k == 0 && G.first_band_full_mismatch) {
            const double room = std::abs(pts[j].per_kw) * G.step_mismatch_kw;
            if (G.f_now_hz >= G.f_min_hz) rlo = std::max(rlo, scale * (G.f_min_hz - G.f_now_hz) + room);
            if (G.f_now_hz <= G.f_max_hz) rhi = std::min(rhi, scale * (G.f_max_hz - G.f_now_hz) - room);
          }
          row(tag("nad_response", who, k), rlo, rhi, dev);
          if (band && k > 0) {
            dev.add(ix().gfm[g].f_hz[k - 1], 1.0);
            const double room = std::abs(pts[j].per_kw) * G.step_mismatch_kw;
            row(tag("nad_band", who, k), G.f_min_hz + room, std::max(G.f_min_hz + room, G.f_max_hz - room), dev);
          }
        }
      }
    }
  }

  /// GFL PVs: 0 <= p_pv <= forecast * y^BB (inject only when energized).
  void pvGfl() {
    for (std::size_t i = 0; i < in_.pvs.size(); ++i) {
      const auto& P = in_.pvs[i];
      for (int k = 0; k < n_; ++k)
        rowLe(tag("pv_gfl", "pv=" + P.name, k), 0.0,
              Expr{}.add(ix().pv_kw[i][k], 1.0)
                  .add(bus_on_[P.bus][k], -std::max(0.0, P.forecast_kw[k])));
    }
  }

  /// GEI: lower_{h,t+k} <= p^dis_{h,t+k} <= upper_{h,t+k} (the paper's inequality
  /// has the bounds swapped), times y^BB of the house's block (zero when dead);
  /// the shed slack may go below lower only at shed_penalty per kWh.
  void geiDispatchRange() {
    for (std::size_t h = 0; h < in_.houses.size(); ++h) {
      const auto& H = in_.houses[h];
      if (!H.has_gei) continue;
      for (int k = 0; k < n_; ++k) {
        const int p = ix().house_kw[h][k], on = bus_on_[H.bus][k];
        rowLe(tag("gei_range_up", "house=" + H.id, k), 0.0, Expr{}.add(p, 1.0).add(on, -H.upper_kw[k]));
        rowGe(tag("gei_range_lo", "house=" + H.id, k), 0.0,
              Expr{}.add(p, 1.0).add(on, -H.lower_kw[k]).add(ix().house_shed_kw[h][k], 1.0));
      }
    }
  }

  /// Houses without GEI: a fixed forecast load picked up by a connect binary x
  /// (smart-meter remote connect) only inside an energized block, once picked up
  /// it stays up: x <= y^BB, x[k] >= x[k-1], p = forecast * x - shed.
  void passiveHousePickup() {
    for (std::size_t h = 0; h < in_.houses.size(); ++h) {
      const auto& H = in_.houses[h];
      if (H.has_gei) continue;
      for (int k = 0; k < n_; ++k) {
        const int x = ix().house_on[h][k];
        rowLe(tag("pickup_block", "house=" + H.id, k), 0.0, Expr{}.add(x, 1.0).add(bus_on_[H.bus][k], -1.0));
        if (k > 0)
          rowGe(tag("pickup_stays", "house=" + H.id, k), 0.0,
                Expr{}.add(x, 1.0).add(ix().house_on[h][k - 1], -1.0));
        rowEq(tag("pickup_load", "house=" + H.id, k), 0.0,
              Expr{}.add(ix().house_kw[h][k], 1.0).add(x, -H.forecast_kw[k]).add(ix().house_shed_kw[h][k], 1.0));
      }
    }
  }

  /// TG_power: (P^TG)^2 + (Q^TG)^2 <= (SS^rat)^2, per phase with SS^rat/3, as the
  /// inscribed polygon (see Power_capacity_limit), times the availability.
  void tgPower() {
    if (in_.tg.bus < 0) return;
    for (int k = 0; k < n_; ++k)
      for (int p = 0; p < 3; ++p) {
        if (ix().tg_p_kw[p][k] < 0) continue;
        polygon("TG_power", std::string("ph=") + kPhaseName[p], k, ix().tg_p_kw[p][k],
                ix().tg_q_kvar[p][k], in_.tg.s_rated_kva / 3.0, -1, tgAvailable(k) ? 1.0 : 0.0);
      }
  }

  /// TG_voltage: 1.0 y^TG >= v_g >= 1.0 y^TG (bounds of the TG bus voltages), and
  /// availability: the TG block is energized exactly when the TG is available,
  /// so the feeder can join it (only through its SSW) only then.
  void tgVoltage() {
    if (tg_block_ < 0) return;
    for (int k = 0; k < n_; ++k) {
      const double y = tgAvailable(k) ? 1.0 : 0.0;
      auto& b = milp().columns[ix().block_on[tg_block_][k]];
      b.lb = b.ub = y;
      for (int p = 0; p < 3; ++p) {
        const int v = ix().bus_v_pu2[in_.tg.bus][p][k];
        if (v < 0) continue;
        milp().columns[v].lb = milp().columns[v].ub = kV * y;
      }
    }
  }

  /// TG_frequency: 60 y^TG >= f_g >= 60 y^TG: the TG block's frequency is f_nom
  /// while available (unconstrained otherwise, as no switch can close to it).
  void tgFrequency() {
    if (tg_block_ < 0) return;
    for (int k = 0; k < n_; ++k)
      if (tgAvailable(k)) {
        auto& f = milp().columns[ix().block_f_hz[tg_block_][k]];
        f.lb = f.ub = f_nom_hz_;
      }
  }
};

}  // namespace

double polygonRadialError(int sides) { return 1.0 - std::cos(std::numbers::pi / sides); }

BlackStartModel buildBlackStartModel(const BlackStartInput& in) {
  const auto problems = validate(in);
  if (!problems.empty()) {
    std::string msg = "black-start input invalid:";
    for (const auto& p : problems) msg += "\n  " + p;
    throw InputError(msg);
  }
  return Builder(in).build();
}

}  // namespace gei::milp
