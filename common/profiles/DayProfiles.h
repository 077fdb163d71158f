#pragma once
// The scenario day's deterministic inputs at 15-minute resolution: outdoor temperature and
// irradiance (TMY3 extract, data/weather/) and a normalized residential load shape
// (data/profiles/). Sample q covers the interval [q * 900 s, (q + 1) * 900 s).
#include <string>
#include <vector>

#include "common/core/SimTime.h"

namespace gei::profiles {

struct DayProfiles {
  static constexpr SimSeconds kSampleDt_s = 900;
  static constexpr int kSamplesPerDay = 96;
  std::vector<double> temp_out_c;  // kSamplesPerDay values
  std::vector<double> ghi_w_m2;
  std::vector<double> load_pu;     // max 1.0
  std::string weather_source;      // file names, for logs and reports
  std::string load_source;

  // Value of the interval containing t (times past midnight wrap to the same day, so a
  // horizon reaching into the evening or the next morning stays defined).
  double tempOutC(SimSeconds t_s) const;
  double ghiWm2(SimSeconds t_s) const;
  double loadPu(SimSeconds t_s) const;
};

// Reads <data_dir>/weather/bakersfield_07-27.csv and <data_dir>/profiles/residential_load.csv.
// Throws gei::InputError naming file, line and what was expected.
DayProfiles loadDayProfiles(const std::string& data_dir);
// The same from explicit files.
DayProfiles loadDayProfiles(const std::string& weather_csv, const std::string& load_csv);

}  // namespace gei::profiles
