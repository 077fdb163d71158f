#pragma once
// What a power flow returns: plain data. A result whose status is not
// Converged carries only the diagnostics (iterations, mismatch, message).
#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace gei::powerflow {

using Complex = std::complex<double>;

// An ideal balanced three-phase voltage source at `bus` (the substation/TG, or
// a grid-forming inverter at its voltage reference). Phase b lags a by 120 deg.
struct VoltageSource {
  std::string name;
  std::string bus;
  double v_pu = 1.0;
  double angle_deg = 0.0;
};

enum class PowerFlowStatus {
  Converged,
  NotConverged,    // iteration limit reached; see mismatch
  Diverged,        // voltages left any physical range (collapse)
  SingularMatrix,  // KLU could not factor the admittance matrix
};
const char* toString(PowerFlowStatus s);

struct PowerFlowOptions {
  int max_iterations = 100;
  double tol_mismatch_kva = 1e-4;  // largest |S mismatch| at any node, kVA (round-off floor ~1e-5)
  bool line_charging = true;
};

struct NodeVoltage {
  std::string bus;
  int phase = 0;      // 1, 2, 3
  Complex v_pu;       // on the bus's line-to-neutral base
  int island = -1;
};

struct SourceResult {
  std::string name;
  std::string bus;
  int island = -1;
  std::vector<int> phases;
  std::vector<Complex> s_kva;  // per phase, P + jQ delivered into the feeder
  Complex total_kva;
};

struct LineFlow {
  std::string name;
  std::vector<int> phases;          // bus1 phases
  std::vector<Complex> s_from_kva;  // into the line at bus1, per conductor
  std::vector<Complex> s_to_kva;    // into the line at bus2
  std::vector<double> i_from_a;     // current magnitude at bus1
};

struct Island {
  std::vector<int> sources;         // indices into PowerFlowResult::sources
  std::vector<std::string> buses;
  // Balance of this island alone (kW + j kvar), as the totals below.
  Complex source_kva, load_kva, injection_kva, loss_kva, shunt_kva;
};

struct PowerFlowResult {
  PowerFlowStatus status = PowerFlowStatus::NotConverged;
  int iterations = 0;
  double max_mismatch_kva = 0.0;
  std::string message;

  std::vector<NodeVoltage> nodes;                    // energized nodes only
  std::vector<std::pair<std::string, int>> deenergized;  // (bus, phase) with no source
  std::vector<SourceResult> sources;
  std::vector<Island> islands;
  std::vector<LineFlow> lines;                       // closed lines with energized ends

  // Totals (kW + j kvar): sum of sources = load + loss + shunt - injection.
  Complex load_kva;       // feeder loads actually drawn
  Complex injection_kva;  // constant-power injections (PV, metered houses as negative)
  Complex loss_kva;       // series losses in lines and transformers
  Complex shunt_kva;      // capacitors, line charging, transformer float shunts

  bool converged() const { return status == PowerFlowStatus::Converged; }
  std::optional<Complex> voltage(const std::string& bus, int phase) const;
  const LineFlow* line(const std::string& name) const;
  const SourceResult* source(const std::string& name) const;
};

}  // namespace gei::powerflow
