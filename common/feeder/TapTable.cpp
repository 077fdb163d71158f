#include "common/feeder/TapTable.h"

#include <fstream>
#include <sstream>

#include "common/core/Error.h"

namespace gei::feeder {
namespace {
std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r");
  size_t b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}
}  // namespace

std::vector<TapSetting> readTapsCsv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(locate(file.string(), 0, "cannot open tap file"));
  std::vector<TapSetting> out;
  std::string raw;
  int n = 0;
  bool header = false;
  while (std::getline(in, raw)) {
    ++n;
    std::string s = trim(raw);
    if (s.empty() || s[0] == '#') continue;
    size_t comma = s.find(',');
    if (comma == std::string::npos || s.find(',', comma + 1) != std::string::npos)
      throw InputError(locate(file.string(), n, "expected 'transformer,tap_pu', got '" + s + "'"));
    std::string a = toLower(trim(s.substr(0, comma))), b = trim(s.substr(comma + 1));
    if (!header) {
      if (a != "transformer" || toLower(b) != "tap_pu")
        throw InputError(locate(file.string(), n, "expected the header 'transformer,tap_pu'"));
      header = true;
      continue;
    }
    TapSetting t{a, 0.0, n};
    try {
      size_t used = 0;
      t.tap_pu = std::stod(b, &used);
      if (used != b.size()) throw std::invalid_argument(b);
    } catch (const std::exception&) {
      throw InputError(locate(file.string(), n, "tap_pu must be a number, got '" + b + "'"));
    }
    if (t.tap_pu < 0.5 || t.tap_pu > 1.5)
      throw InputError(locate(file.string(), n, "tap_pu " + b + " is outside 0.5..1.5"));
    out.push_back(t);
  }
  if (!header) throw InputError(locate(file.string(), 0, "empty tap file (expected 'transformer,tap_pu')"));
  return out;
}

void applyTaps(FeederModel& m, const std::vector<TapSetting>& taps, const std::string& file_for_errors) {
  for (const auto& t : taps) {
    int i = m.transformerIndex(t.transformer);
    if (i < 0)
      throw InputError(locate(file_for_errors, t.line, "no transformer '" + t.transformer + "' in feeder " + m.name));
    m.transformers[static_cast<size_t>(i)].windings[1].tap_pu = t.tap_pu;
  }
}

}  // namespace gei::feeder
