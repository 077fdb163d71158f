#include "utility_controller/milp/FeederNetwork.h"

#include <algorithm>

#include "common/core/Error.h"

namespace gei::milp {

Network networkFromLinDist(const lindist::LinDistModel& ld, const feeder::BlockPartition& blocks,
                           const FeederRoles& roles, double base_kva) {
  Network net;
  net.base_kva = base_kva;
  net.base_kv_ll = 4.16;
  for (std::size_t b = 0; b < blocks.blocks.size(); ++b) {
    const auto& label = blocks.blocks[b].label;
    net.blocks.push_back(Block{label.empty() ? "block" + std::to_string(b) : label, false, -1});
  }
  if (blocks.block_of_bus.size() != ld.bus_names.size())
    throw InputError("networkFromLinDist: the block partition and the LinDist model have different buses");
  auto busIndex = [&ld](const std::string& name, const char* what) {
    const int i = ld.busIndex(name);
    if (i < 0) throw InputError(std::string("feeder roles: no bus named \"") + name + "\" (" + what + ")");
    return i;
  };
  for (std::size_t i = 0; i < ld.bus_names.size(); ++i) {
    Bus b;
    b.name = ld.bus_names[i];
    for (int p : ld.bus_phases[i])
      if (p >= 1 && p <= 3) b.phases[static_cast<std::size_t>(p - 1)] = true;
    b.block = blocks.block_of_bus[i];
    net.buses.push_back(b);
  }
  for (const auto& g : roles.gfm_buses) net.buses[static_cast<std::size_t>(busIndex(g, "GFM bus"))].is_gfm_bus = true;
  if (!roles.tg_bus.empty()) net.buses[static_cast<std::size_t>(busIndex(roles.tg_bus, "TG bus"))].is_tg_bus = true;
  for (const auto& [line, kind] : roles.switches) {
    const int br = ld.branchIndex(line);
    if (br < 0) throw InputError("feeder roles: no branch named \"" + line + "\" (switch)");
    const auto& B = ld.branches[static_cast<std::size_t>(br)];
    Switch s;
    s.name = B.name;
    s.kind = kind;
    s.block_a = net.buses[static_cast<std::size_t>(B.from_bus)].block;
    s.block_b = net.buses[static_cast<std::size_t>(B.to_bus)].block;
    net.switches.push_back(s);
  }
  for (const auto& B : ld.branches) {
    if (!B.enabled) continue;
    Line l;
    l.name = B.name;
    l.from = B.from_bus;
    l.to = B.to_bus;
    for (int p : B.phases)
      if (p >= 1 && p <= 3) l.phases[static_cast<std::size_t>(p - 1)] = true;
    const double kv = ld.bus_kv_ll[static_cast<std::size_t>(B.from_bus)];
    l.z_base_ohm = kv > 0 ? kv * kv * 1000.0 / base_kva : 0.0;
    if (B.kind == lindist::BranchKind::Transformer) {
      for (int p = 0; p < 3; ++p) l.v_ratio[static_cast<std::size_t>(p)] = B.ratio[static_cast<std::size_t>(p)];
    } else {
      l.rbar_ohm = B.rbar_ohm;
      l.xbar_ohm = B.xbar_ohm;
    }
    l.rating_kva = B.rating_kva_per_phase > 0 ? B.rating_kva_per_phase : roles.default_rating_kva;
    for (std::size_t s = 0; s < roles.switches.size(); ++s)
      if (net.switches[s].name == B.name) l.switch_index = static_cast<int>(s);
    net.lines.push_back(l);
  }
  return net;
}

}  // namespace gei::milp
