#pragma once
// Three-phase unbalanced AC power flow on the complex nodal admittance matrix,
// solved with SuiteSparse KLU (fixed-point "Z-bus" iteration: Y_uu V_u =
// I(V) - Y_us V_s). The symbolic factorization is kept until the topology
// changes (switch, sources); changed values (taps, capacitors, constant-Z
// loads) only refactor numerically.
//
// Several islands at once: every connected part that holds a source is solved;
// parts without a source are reported de-energized and get no voltage.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/feeder/FeederModel.h"
#include "grid_sim/powerflow/PowerFlowResult.h"

namespace gei::powerflow {

class PowerFlowNetwork {
 public:
  explicit PowerFlowNetwork(feeder::FeederModel feeder);
  ~PowerFlowNetwork();
  PowerFlowNetwork(PowerFlowNetwork&&) noexcept;
  PowerFlowNetwork& operator=(PowerFlowNetwork&&) noexcept;

  const feeder::FeederModel& feeder() const { return feeder_; }

  // Topology. Any line may be opened/closed (switches and ordinary lines);
  // throws InputError for an unknown name.
  void setSwitch(const std::string& line, bool closed);
  bool isClosed(const std::string& line) const;
  // Replaces the sources; the default is the feeder's circuit source.
  void setSources(std::vector<VoltageSource> sources);
  const std::vector<VoltageSource>& sources() const { return sources_; }

  // Values.
  void setTap(const std::string& transformer, double tap_pu);
  void setCapacitor(const std::string& name, bool in_service);
  // (1) switch the feeder's own loads at a bus on or off (e.g. replaced by a house).
  void setFeederLoadsAtBus(const std::string& bus, bool enabled);
  void setAllFeederLoads(bool enabled);
  // Scales every feeder load (P and Q).
  void setLoadScale(double scale);
  // (2) constant-power injection at (bus, phase), generation positive (a PV);
  // a load drawn by a house is a negative injection. Each `id` (e.g. "PV1",
  // "house 35") holds one injection and replaces its own earlier value;
  // injections of different ids at one node add up.
  void setPowerInjection(const std::string& id, const std::string& bus, int phase, double p_kw, double q_kvar);
  // Same with id "<bus>.<phase>".
  void setPowerInjection(const std::string& bus, int phase, double p_kw, double q_kvar);
  void removePowerInjection(const std::string& id);
  void clearPowerInjections();

  PowerFlowResult solve(const PowerFlowOptions& options = {});

  // Counters for tests and the benchmark.
  int symbolicAnalyses() const { return symbolic_count_; }
  int numericFactorizations() const { return numeric_count_; }

 private:
  struct Solver;
  feeder::FeederModel feeder_;
  std::vector<bool> line_closed_;
  std::vector<bool> cap_on_;
  std::vector<bool> bus_loads_on_;
  double load_scale_ = 1.0;
  struct Injection {
    int node;
    Complex s_kva;
  };
  std::map<std::string, Injection> injections_;  // by id
  std::vector<VoltageSource> sources_;
  bool topology_dirty_ = true;
  bool values_dirty_ = true;
  bool charging_in_y_ = true;
  int symbolic_count_ = 0;
  int numeric_count_ = 0;
  std::unique_ptr<Solver> s_;

  int nodeOf(const std::string& bus, int phase) const;  // -1 if the bus lacks the phase
  void buildTopology();
  void buildValues(bool line_charging);
};

}  // namespace gei::powerflow
