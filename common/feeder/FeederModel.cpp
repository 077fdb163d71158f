#include "common/feeder/FeederModel.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "common/core/Error.h"

namespace gei::feeder {

std::string toLower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

double metersPer(LengthUnit u) {
  switch (u) {
    case LengthUnit::None: return 0.0;
    case LengthUnit::Ft: return 0.3048;
    case LengthUnit::Kft: return 304.8;
    case LengthUnit::Mi: return 1609.344;
    case LengthUnit::Km: return 1000.0;
    case LengthUnit::M: return 1.0;
  }
  return 0.0;
}

const char* unitName(LengthUnit u) {
  switch (u) {
    case LengthUnit::None: return "none";
    case LengthUnit::Ft: return "ft";
    case LengthUnit::Kft: return "kft";
    case LengthUnit::Mi: return "mi";
    case LengthUnit::Km: return "km";
    case LengthUnit::M: return "m";
  }
  return "none";
}

bool Bus::hasPhase(int p) const { return std::find(phases.begin(), phases.end(), p) != phases.end(); }

double Bus::kvBaseLn() const { return kv_base_ll / std::sqrt(3.0); }

int FeederModel::busIndex(const std::string& n) const {
  auto it = bus_index_.find(toLower(n));
  return it == bus_index_.end() ? -1 : it->second;
}
int FeederModel::lineIndex(const std::string& n) const {
  auto it = line_index_.find(toLower(n));
  return it == line_index_.end() ? -1 : it->second;
}
int FeederModel::transformerIndex(const std::string& n) const {
  auto it = xf_index_.find(toLower(n));
  return it == xf_index_.end() ? -1 : it->second;
}

const Bus& FeederModel::bus(const std::string& n) const {
  int i = busIndex(n);
  if (i < 0) throw InputError("feeder " + name + ": no bus named '" + n + "'");
  return buses[static_cast<size_t>(i)];
}

void FeederModel::reindex() {
  bus_index_.clear();
  line_index_.clear();
  xf_index_.clear();
  for (size_t i = 0; i < buses.size(); ++i) bus_index_[toLower(buses[i].name)] = static_cast<int>(i);
  for (size_t i = 0; i < lines.size(); ++i) line_index_[toLower(lines[i].name)] = static_cast<int>(i);
  for (size_t i = 0; i < transformers.size(); ++i)
    xf_index_[toLower(transformers[i].name)] = static_cast<int>(i);
}

}  // namespace gei::feeder
