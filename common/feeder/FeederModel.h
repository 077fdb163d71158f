#pragma once
// The feeder as plain data: what an OpenDSS circuit says, in SI units (ohm,
// siemens, kV, kW), with no solver state. Names are lower case (OpenDSS names
// are case-insensitive). Every element remembers where it was defined so later
// checks can name the file and line.
#include <complex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace gei::feeder {

using Complex = std::complex<double>;

struct SourceLocation {
  std::string file;
  int line = 0;
};

// A dense n x n complex matrix, row-major; n is the number of conductors.
struct PhaseMatrix {
  int n = 0;
  std::vector<Complex> a;
  PhaseMatrix() = default;
  explicit PhaseMatrix(int size) : n(size), a(static_cast<size_t>(size * size)) {}
  Complex& operator()(int i, int j) { return a[static_cast<size_t>(i * n + j)]; }
  const Complex& operator()(int i, int j) const { return a[static_cast<size_t>(i * n + j)]; }
};

enum class Connection { Wye, Delta };

// Length units of OpenDSS; None means "same unit as the line code".
enum class LengthUnit { None, Ft, Kft, Mi, Km, M };
double metersPer(LengthUnit u);            // None -> 0 (no conversion)
const char* unitName(LengthUnit u);

struct Bus {
  std::string name;
  std::vector<int> phases;  // sorted, subset of {1,2,3}, from the wires (lines, transformers, source)
  double kv_base_ll = 0.0;  // line-to-line base kV (from Set VoltageBases); 0 if unknown
  bool has_coords = false;
  double x = 0.0, y = 0.0;
  bool hasPhase(int p) const;
  double kvBaseLn() const;
};

struct LineCode {
  std::string name;
  int nphases = 3;
  LengthUnit units = LengthUnit::None;
  PhaseMatrix r_ohm_per_unit, x_ohm_per_unit, c_nf_per_unit;
  double norm_amps = 0.0;
  SourceLocation where;
};

struct Line {
  std::string name;
  std::string bus1, bus2;
  std::vector<int> phases1, phases2;  // conductor k joins bus1.phases1[k] to bus2.phases2[k]
  std::string linecode;               // empty when given by r1/x1/.. or matrices
  double length = 1.0;
  LengthUnit units = LengthUnit::None;
  // Per unit length (unit = `units`, or the line code's) as given, kept for export.
  PhaseMatrix r_per_unit, x_per_unit, c_nf_per_unit;
  // Totals for the whole line.
  PhaseMatrix z_ohm;          // series impedance
  PhaseMatrix y_shunt_s;      // total shunt admittance (j w C), half at each end
  bool is_switch = false;
  bool enabled = true;
  double norm_amps = 0.0;     // 0 = no rating given
  SourceLocation where;
  int nphases() const { return static_cast<int>(phases1.size()); }
};

struct Load {
  std::string name;
  std::string bus;
  std::vector<int> nodes;   // wye: one node per phase (to ground); delta 1-phase: 2 nodes; delta 3-phase: 1,2,3
  int nphases = 1;
  Connection conn = Connection::Wye;
  int model = 1;            // 1 constant P+jQ, 2 constant Z, 5 constant |I|
  double kv = 0.0;          // rated kV as given (L-N for 1-phase wye, L-L otherwise)
  double kw = 0.0, kvar = 0.0;
  bool enabled = true;
  SourceLocation where;
};

struct Capacitor {
  std::string name;
  std::string bus;
  std::vector<int> nodes;
  int nphases = 3;
  Connection conn = Connection::Wye;
  double kvar = 0.0;        // total rated kvar at kv
  double kv = 0.0;          // rated kV (L-L for 3-phase, as given for 1-phase)
  bool enabled = true;
  SourceLocation where;
};

struct Winding {
  std::string bus;
  std::vector<int> nodes;
  Connection conn = Connection::Wye;
  double kv = 0.0;          // rated kV: L-L for 3-phase (and delta), as given for 1-phase
  double kva = 0.0;
  double tap_pu = 1.0;
  double r_percent = 0.0;
};

struct Transformer {
  std::string name;
  int phases = 3;
  std::vector<Winding> windings;  // exactly two
  double xhl_percent = 7.0;
  double ppm = 1.0;               // OpenDSS ppm_FloatFactor: tiny shunt that keeps delta windings grounded
  std::string bank;
  bool enabled = true;
  SourceLocation where;
};

// Kept for completeness; the power flow uses fixed taps only.
struct RegControl {
  std::string name;
  std::string transformer;
  int winding = 1;
  double vreg = 120.0, band = 3.0, ptratio = 60.0, ctprim = 300.0, r = 0.0, x = 0.0;
  double delay_s = 15.0;
  int max_tap_change = 16;
  SourceLocation where;
};

// The circuit's Vsource: an ideal source (its short-circuit impedance is kept
// as data; the power flow treats the source as ideal).
struct Source {
  std::string name = "source";
  std::string bus;
  double kv_base_ll = 115.0;
  double pu = 1.0;
  double angle_deg = 0.0;
  double r1 = 0.0, x1 = 0.0, r0 = 0.0, x0 = 0.0;
  SourceLocation where;
};

struct FeederModel {
  std::string name;
  double base_freq_hz = 60.0;
  std::vector<double> voltage_bases_kv;  // L-L
  Source source;
  std::vector<Bus> buses;
  std::vector<LineCode> linecodes;
  std::vector<Line> lines;
  std::vector<Load> loads;
  std::vector<Capacitor> capacitors;
  std::vector<Transformer> transformers;
  std::vector<RegControl> regcontrols;

  // -1 when absent. Names are matched case-insensitively.
  int busIndex(const std::string& name) const;
  int lineIndex(const std::string& name) const;
  int transformerIndex(const std::string& name) const;
  const Bus& bus(const std::string& name) const;  // throws InputError if absent
  // Rebuild the name indexes after editing the vectors by hand.
  void reindex();

 private:
  std::unordered_map<std::string, int> bus_index_, line_index_, xf_index_;
};

std::string toLower(std::string s);

}  // namespace gei::feeder
