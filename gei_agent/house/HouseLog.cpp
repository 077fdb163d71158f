#include "gei_agent/house/HouseLog.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/core/Error.h"

namespace gei::house {
namespace {
std::string f(double v, int digits = 4) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
std::string quoted(const std::string& s) {
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

std::string houseLogCsvHeader() {
  return "house_id,time,served,mode,op_source,range_source,dispatch_status,room_temp_c,wall1_temp_c,"
         "wall2_temp_c,wall3_temp_c,wall4_temp_c,hvac_setpoint_c,hvac_heat_kw,hvac_kw,battery_charge_kw,"
         "battery_discharge_kw,battery_energy_kwh,pv_kw,load_kw,net_kw,q_kvar,planned_net_kw,range_lower_kw,"
         "range_upper_kw,dispatch_kw,solve_ms,iterations";
}

std::string houseLogCsvLine(const HouseLogRow& r) {
  std::ostringstream os;
  os << r.house_id << ',' << formatClock(r.t_s) << ',' << (r.served ? 1 : 0) << ',' << quoted(r.mode) << ','
     << quoted(r.op_source) << ',' << quoted(r.range_source) << ',' << quoted(r.dispatch_status) << ','
     << f(r.room_temp_c);
  for (double w : r.wall_temp_c) os << ',' << f(w);
  for (double v : {r.hvac_setpoint_c, r.hvac_heat_kw, r.hvac_kw, r.battery_charge_kw, r.battery_discharge_kw,
                   r.battery_energy_kwh, r.pv_kw, r.load_kw, r.net_kw, r.q_kvar, r.planned_net_kw, r.range_lower_kw,
                   r.range_upper_kw, r.dispatch_kw}) {
    os << ',' << f(v);
  }
  os << ',' << f(r.solve_ms, 2) << ',' << r.iterations;
  return os.str();
}

void writeHouseLogCsv(const std::string& path, const std::vector<HouseLogRow>& rows) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write the house log");
  out << houseLogCsvHeader() << "\n";
  for (const auto& r : rows) out << houseLogCsvLine(r) << "\n";
  if (!out) throw InputError(path + ": write failed");
}

}  // namespace gei::house
