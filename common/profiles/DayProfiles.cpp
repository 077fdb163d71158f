#include "common/profiles/DayProfiles.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "common/core/Error.h"

namespace gei::profiles {
namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

double parseNumber(const std::string& s, const std::string& file, int line, const std::string& col) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw InputError(locate(file, line, "column '" + col + "': expected a number, got '" + s + "'"));
  }
}

// Reads a CSV with header "time_hhmm,<cols...>" and exactly 96 rows at 00:00, 00:15, ...
std::vector<std::vector<double>> readDayCsv(const std::string& file, const std::vector<std::string>& cols) {
  std::ifstream in(file);
  if (!in) throw InputError(locate(file, 0, "cannot open file"));
  std::string line;
  std::string expected_header = "time_hhmm";
  for (const auto& c : cols) expected_header += "," + c;
  if (!std::getline(in, line)) throw InputError(locate(file, 1, "empty file"));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != expected_header) {
    throw InputError(locate(file, 1, "expected header '" + expected_header + "', got '" + line + "'"));
  }
  std::vector<std::vector<double>> data(cols.size());
  int line_no = 1;
  int q = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto cells = splitCsv(line);
    if (cells.size() != cols.size() + 1) {
      throw InputError(locate(file, line_no, "expected " + std::to_string(cols.size() + 1) + " columns"));
    }
    const SimSeconds t = parseClock(cells[0], locate(file, line_no, "time_hhmm"));
    if (t != q * DayProfiles::kSampleDt_s) {
      throw InputError(locate(file, line_no, "expected time " + formatClock(q * DayProfiles::kSampleDt_s) +
                                                  " (15-minute rows from 00:00), got " + cells[0]));
    }
    for (std::size_t c = 0; c < cols.size(); ++c) {
      data[c].push_back(parseNumber(cells[c + 1], file, line_no, cols[c]));
    }
    ++q;
  }
  if (q != DayProfiles::kSamplesPerDay) {
    throw InputError(locate(file, line_no, "expected 96 rows (00:00..23:45), found " + std::to_string(q)));
  }
  return data;
}

double sampleAt(const std::vector<double>& v, SimSeconds t_s) {
  const SimSeconds day_s = DayProfiles::kSampleDt_s * DayProfiles::kSamplesPerDay;
  SimSeconds t = t_s % day_s;
  if (t < 0) t += day_s;
  return v[static_cast<std::size_t>(t / DayProfiles::kSampleDt_s)];
}

}  // namespace

double DayProfiles::tempOutC(SimSeconds t_s) const { return sampleAt(temp_out_c, t_s); }
double DayProfiles::ghiWm2(SimSeconds t_s) const { return sampleAt(ghi_w_m2, t_s); }
double DayProfiles::loadPu(SimSeconds t_s) const { return sampleAt(load_pu, t_s); }

DayProfiles loadDayProfiles(const std::string& weather_csv, const std::string& load_csv) {
  DayProfiles d;
  auto w = readDayCsv(weather_csv, {"temp_out_c", "ghi_w_m2"});
  auto l = readDayCsv(load_csv, {"load_pu"});
  d.temp_out_c = std::move(w[0]);
  d.ghi_w_m2 = std::move(w[1]);
  d.load_pu = std::move(l[0]);
  for (int q = 0; q < DayProfiles::kSamplesPerDay; ++q) {
    const auto i = static_cast<std::size_t>(q);
    if (d.temp_out_c[i] < -50.0 || d.temp_out_c[i] > 60.0) {
      throw InputError(locate(weather_csv, q + 2, "temp_out_c: expected -50..60 C"));
    }
    if (d.ghi_w_m2[i] < 0.0 || d.ghi_w_m2[i] > 1500.0) {
      throw InputError(locate(weather_csv, q + 2, "ghi_w_m2: expected 0..1500 W/m2"));
    }
    if (d.load_pu[i] < 0.0 || d.load_pu[i] > 1.0) {
      throw InputError(locate(load_csv, q + 2, "load_pu: expected 0..1 (normalized shape)"));
    }
  }
  d.weather_source = weather_csv;
  d.load_source = load_csv;
  return d;
}

DayProfiles loadDayProfiles(const std::string& data_dir) {
  return loadDayProfiles(data_dir + "/weather/bakersfield_07-27.csv",
                         data_dir + "/profiles/residential_load.csv");
}

}  // namespace gei::profiles
