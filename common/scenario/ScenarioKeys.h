#pragma once
// Every key of the scenario file, in one table: the loader takes from it which keys a
// section accepts, each number's range and each optional key's default; Scenario.h's
// defaults come from it; docs/scenario.md is printed from it (`grid_sim scenario-keys`).
// A key the loader reads must be here (the loader refuses to read one that is not).
#include <limits>
#include <span>
#include <string>
#include <string_view>

namespace gei::scenario {

enum class KeyType { kText, kInteger, kNumber, kClock, kTextList, kIntegerList, kSection, kSectionList };

struct ScenarioKey {
  std::string_view section;  // "scenario" (the top level), "limits", "gfms[]" (each item), ...
  std::string_view key;
  KeyType type;
  std::string_view unit;
  bool required;
  double min;  // a number's allowed range (NaN: none)
  double max;
  double default_value;           // an optional number's default (NaN: none or not a number)
  std::string_view default_text;  // an optional non-number's default
  std::string_view choices;       // a text key's allowed values, for the reference
  std::string_view meaning;
};

inline constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

// A number key: range [min, max]; default NaN when it is required.
constexpr ScenarioKey numberKey(std::string_view section, std::string_view key, std::string_view unit, double min,
                                double max, double default_value, std::string_view meaning,
                                KeyType type = KeyType::kNumber) {
  const bool required = default_value != default_value;  // NaN (std::isnan is not constexpr)
  return {section, key, type, unit, required, min, max, default_value, "", "", meaning};
}
// Any other key: required when default_text is empty.
constexpr ScenarioKey otherKey(std::string_view section, std::string_view key, KeyType type,
                               std::string_view default_text, std::string_view meaning, std::string_view choices = "") {
  return {section, key, type, "", default_text.empty(), kNone, kNone, kNone, default_text, choices, meaning};
}

// The table, in the order the loader lists a section's keys in its error messages.
inline constexpr ScenarioKey kScenarioKeys[] = {
    otherKey("scenario", "name", KeyType::kText, "", "the scenario's name, in logs and summary.json"),
    otherKey("scenario", "seed", KeyType::kInteger, "",
             "seed of every draw: which houses have GEI, each house's parameters (an unsigned 64-bit integer)"),
    otherKey("scenario", "start", KeyType::kClock, "", "clock time of the first step on the scenario day"),
    otherKey("scenario", "end", KeyType::kClock, "",
             "clock time the run ends: after start, a whole number of steps after it"),
    numberKey("scenario", "dt_s", "s", 60, 3600, kNone, "step length (whole seconds: a fraction is dropped)"),
    numberKey("scenario", "horizon", "steps", 1, 48, kNone,
              "the MPC's prediction horizon (whole steps: a fraction is dropped)"),
    numberKey("scenario", "gei_penetration_pct", "%", 0, 100, kNone,
              "share of houses with GEI; which ones is drawn with the seed, and a higher share keeps every GEI "
              "house of a lower one"),
    otherKey("scenario", "controller", KeyType::kText, "greedy",
             "the utility's controller: the black-start MPC, or the greedy baseline", "greedy, mpc"),
    otherKey("scenario", "feeder", KeyType::kText, "", "the feeder's OpenDSS file, relative to the scenario file"),
    otherKey("scenario", "profiles_dir", KeyType::kText, "..",
             "the folder with weather/ and profiles/ (the scenario day's inputs), relative to the scenario file"),
    otherKey("scenario", "transmission_grid", KeyType::kSection, "", "the transmission grid (TG)"),
    otherKey("scenario", "limits", KeyType::kSection, "(its keys' defaults)", "frequency and voltage limits"),
    otherKey("scenario", "synchronism", KeyType::kSection, "(its keys' defaults)",
             "conditions for closing a switch between two energized islands"),
    otherKey("scenario", "gfms", KeyType::kSectionList, "", "grid-forming sources (at least one)"),
    otherKey("scenario", "pvs", KeyType::kSectionList, "", "grid-following PVs (the list may be empty)"),
    otherKey("scenario", "switches", KeyType::kSectionList, "", "switches between blocks"),
    otherKey("scenario", "blocks", KeyType::kSectionList, "", "blocks: the buses energized together (at least one)"),
    otherKey("scenario", "houses", KeyType::kSectionList, "", "houses (1 to 512)"),
    otherKey("scenario", "runtime", KeyType::kSection, "(its keys' defaults)", "deadlines and pacing of the run"),
    otherKey("scenario", "mpc", KeyType::kSection, "(its keys' defaults)", "the black-start MPC's solver settings"),

    otherKey("transmission_grid", "bus", KeyType::kText, "", "the bus where the TG connects; its block is the TG's"),
    numberKey("transmission_grid", "s_rated_kva", "kVA", 1, 1e6, kNone, "the TG's rating"),
    otherKey("transmission_grid", "returns_at", KeyType::kClock, "", "clock time the TG is back, at or after start"),

    numberKey("limits", "frequency_min_hz", "Hz", 50, 60, 59.5, "lowest frequency; below frequency_max_hz"),
    numberKey("limits", "frequency_max_hz", "Hz", 60, 70, 60.5, "highest frequency"),
    numberKey("limits", "qss_max_deviation_hz", "Hz", 0.01, 5, 0.5,
              "largest quasi-steady-state deviation from nominal after a load step"),
    numberKey("limits", "nadir_max_deviation_hz", "Hz", 0.01, 5, 0.5,
              "largest transient deviation from nominal (the nadir) after a load step"),
    numberKey("limits", "rocof_hz_per_s", "Hz/s", 0.01, 20, 2.0, "largest rate of change of frequency"),
    numberKey("limits", "voltage_min_pu", "pu", 0.5, 1, 0.95, "lowest bus voltage"),
    numberKey("limits", "voltage_max_pu", "pu", 1, 1.5, 1.05, "highest bus voltage"),

    numberKey("synchronism", "frequency_hz", "Hz", 0.001, 5, 0.3, "largest frequency difference across the switch"),
    numberKey("synchronism", "voltage_pct", "%", 0.1, 50, 10, "largest voltage magnitude difference"),
    numberKey("synchronism", "angle_deg", "deg", 0.1, 90, 20, "largest phase angle difference"),

    otherKey("gfms[]", "name", KeyType::kText, "", "its name, unique among gfms and pvs"),
    otherKey("gfms[]", "bus", KeyType::kText, "", "its bus, in a block"),
    numberKey("gfms[]", "s_rated_kva", "kVA", 0.1, 1e5, kNone, "apparent power rating"),
    numberKey("gfms[]", "e_max_kwh", "kWh", 0.1, 1e6, kNone, "energy capacity"),
    numberKey("gfms[]", "soc_initial", "pu", 0, 1, kNone, "state of charge at start"),
    numberKey("gfms[]", "soc_min", "pu", 0, 1, kNone, "lowest state of charge; below soc_initial"),
    numberKey("gfms[]", "inertia_h_s", "s", 0.01, 60, kNone, "virtual inertia constant H of the VSG control"),
    numberKey("gfms[]", "damping_pu", "pu", 0, 1000, kNone, "damping D, pu power per pu frequency"),
    numberKey("gfms[]", "droop_pu", "pu", 0.1, 1000, kNone,
              "frequency droop gain k_f, pu power per pu frequency (100: a 1 % droop)"),
    numberKey("gfms[]", "governor_tau_s", "s", 0.001, 60, kNone, "time constant T_g of the first-order power loop"),
    numberKey("gfms[]", "v_ref_pu", "pu", 0.9, 1.1, 1.0, "voltage set point"),

    otherKey("pvs[]", "name", KeyType::kText, "", "its name, unique among gfms and pvs"),
    otherKey("pvs[]", "bus", KeyType::kText, "", "its bus, in a block"),
    numberKey("pvs[]", "p_rated_kw", "kW", 0, 1e5, kNone,
              "rated power; available power is the rating times GHI / 1000 W/m2, at most the rating"),

    otherKey("switches[]", "name", KeyType::kText, "", "its name, unique among switches"),
    otherKey("switches[]", "from", KeyType::kText, "", "the bus on one side, in a block"),
    otherKey("switches[]", "to", KeyType::kText, "", "the bus on the other side, in another block"),
    otherKey("switches[]", "type", KeyType::kText, "",
             "ESW: closes onto an unenergized block; SSW: a synchronizing switch, closes two energized islands "
             "together under the synchronism conditions",
             "ESW, SSW"),

    otherKey("blocks[]", "name", KeyType::kText, "", "its name, unique among blocks"),
    otherKey("blocks[]", "buses", KeyType::kTextList, "", "its buses (at least one); a bus is in one block only"),

    numberKey("houses[]", "id", "", 0, 1'000'000, kNone, "its id, unique among houses", KeyType::kInteger),
    otherKey("houses[]", "bus", KeyType::kText, "", "its bus, in a block"),
    numberKey("houses[]", "phases", "", 1, 3, kNone, "the phases it is connected to (at least one)",
              KeyType::kIntegerList),

    numberKey("runtime", "startup_deadline_s", "s", 1, 3600, 90,
              "how long grid_sim waits for every participant at start-up"),
    numberKey("runtime", "phase_deadline_s", "s", 0.5, 3600, 60,
              "how long grid_sim waits for the houses in a step's ranges and operation phases"),
    numberKey("runtime", "plan_deadline_s", "s", 0.5, 3600, 180,
              "how long grid_sim waits for the utility's plan in a step; with the mpc controller at least "
              "mpc.time_limit_s + 5"),
    numberKey("runtime", "pacing_s", "s", 0, 3600, 0,
              "wall seconds a step takes at least, for live demos (0: as fast as possible)"),
    numberKey("runtime", "restart_grace_s", "s", 0, 86400, 300,
              "how long a house or the utility waits for grid_sim's clock to come back (a cut link, a lease run "
              "out) before it gives up"),
    numberKey("runtime", "join_wait_s", "s", 1, 3600, 30,
              "how long a starting house waits for grid_sim and the utility to match its endpoints before it "
              "joins again with a new participant (three times, then it goes on)"),

    numberKey("mpc", "time_limit_s", "s", 0.1, 3600, 45,
              "CBC's time limit per step; the incumbent is kept when it is reached (utility_controller "
              "--mpc-time-limit overrides)"),
    numberKey("mpc", "rel_gap", "", 0, 1, 0.005, "CBC's relative gap (utility_controller --mpc-gap overrides)"),
    numberKey("mpc", "threads", "", 1, 64, 2, "CBC's threads (whole: a fraction is dropped)", KeyType::kInteger),
    numberKey("mpc", "frequency_margin", "", 0, 0.9, 0.03,
              "the plan keeps RoCoF, nadir, QSS deviation and the frequency band within (1 - frequency_margin) "
              "of their limits (what the realized steps may differ by is the stated mismatch below); grid_sim "
              "checks the real limits"),
    numberKey("mpc", "mismatch_base_kw", "kW", 0, 1000, 1.0,
              "how far an island's realized GFM output may be from the planned one whatever is served (AC "
              "losses the lossless model leaves out, reactive power, imbalance); the frequency rows and the "
              "plan check hold for every step within it"),
    numberKey("mpc", "gei_residual_kw", "kW", 0, 100, 0.0,
              "standard deviation of one served GEI house's meter off its dispatch (its battery at a power, "
              "ramp or energy limit cannot hold the meter there), independently of the others; measured about "
              "0.05, off by default (docs/frequency.md: with it, an island loaded near the band's edge fails "
              "the plan check alone before its merge, and the default run's merge waits until the TG returns)"),
    numberKey("mpc", "passive_error_frac", "", 0, 1, 0.05,
              "each passive house's load may be off its published forecast by up to this fraction, "
              "independently of the others (the houses' simulated error is uniform within +-5 %)"),
    numberKey("mpc", "mismatch_sigmas", "", 0, 10, 3,
              "standard deviations of the island's summed house errors added to mismatch_base_kw (sigma^2 = "
              "(passive_error_frac^2 / 3) * sum of the passive forecasts squared + GEI houses * "
              "gei_residual_kw^2)"),
    numberKey("mpc", "capacity_margin", "", 0, 0.9, 0.15,
              "the plan keeps each GFM's apparent power within (1 - capacity_margin) of its rating"),
    numberKey("mpc", "verify_tolerance", "", 0, 0.5, 0.02,
              "each plan's first interval is simulated (VSG dynamics) before it is sent and must keep every "
              "frequency limit within (1 - verify_tolerance) of it, or it is repaired"),
};

// An optional number's default, for Scenario.h's members: a key missing from the table
// or without a default does not compile.
consteval double keyDefault(std::string_view section, std::string_view key) {
  for (const auto& k : kScenarioKeys)
    if (k.section == section && k.key == key && !k.required) return k.default_value;
  throw "no optional number key of that name in kScenarioKeys";
}

std::span<const ScenarioKey> scenarioKeys();

// The key of a section; throws std::logic_error when the table has no such key (a
// loader reading a key that is not documented).
const ScenarioKey& scenarioKey(std::string_view section, std::string_view key);

// docs/scenario.md: the reference of every key, section by section, in Markdown.
std::string scenarioReferenceMarkdown();

}  // namespace gei::scenario
