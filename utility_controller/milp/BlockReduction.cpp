#include "utility_controller/milp/BlockReduction.h"

namespace gei::milp {

BlackStartInput collapseToBlocks(const BlackStartInput& in) {
  BlackStartInput out = in;
  const auto& net = in.network;
  auto& red = out.network;
  // One bus per block, with every phase any of its buses has.
  red.buses.clear();
  for (const auto& block : net.blocks) {
    Bus bus;
    bus.name = "block:" + block.name;
    bus.block = static_cast<int>(red.buses.size());
    red.buses.push_back(bus);
  }
  for (const auto& bus : net.buses) {
    if (bus.block < 0 || bus.block >= static_cast<int>(red.buses.size())) return in;  // validate() reports it
    auto& to = red.buses[static_cast<std::size_t>(bus.block)];
    for (int p = 0; p < 3; ++p) to.phases[p] = to.phases[p] || bus.phases[p];
    to.is_gfm_bus = to.is_gfm_bus || bus.is_gfm_bus;
    to.is_tg_bus = to.is_tg_bus || bus.is_tg_bus;
  }
  const int nbus = static_cast<int>(net.buses.size());
  auto blockBus = [&net, nbus](int bus) { return bus >= 0 && bus < nbus ? net.buses[bus].block : bus; };
  // Switch lines only; they have no drop term in the model (negligible impedance).
  red.lines.clear();
  for (const auto& line : net.lines) {
    if (line.switch_index < 0) continue;
    Line l = line;
    l.from = blockBus(line.from);
    l.to = blockBus(line.to);
    l.rbar_ohm = {};
    l.xbar_ohm = {};
    l.v_ratio = {1.0, 1.0, 1.0};
    red.lines.push_back(l);
  }
  for (auto& g : out.gfms) g.bus = blockBus(g.bus);
  for (auto& pv : out.pvs) pv.bus = blockBus(pv.bus);
  for (auto& h : out.houses) h.bus = blockBus(h.bus);
  if (out.tg.bus >= 0) out.tg.bus = blockBus(out.tg.bus);
  return out;
}

}  // namespace gei::milp
