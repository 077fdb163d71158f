#pragma once
// JSON (nlohmann) for the snapshot (BlackStartInput) and the plan. Entities refer
// to each other by name (a line's buses, a bus's block, ...). Readers are strict:
// a missing or mistyped field, an unknown key or an unknown name throws
// gei::InputError naming the file, the field path and what was expected.
#include <string>

#include <nlohmann/json.hpp>

#include "utility_controller/milp/BlackStartInput.h"
#include "utility_controller/milp/BlackStartPlan.h"

namespace gei::milp {

nlohmann::json snapshotToJson(const BlackStartInput& in);
// `file` only labels the error messages.
BlackStartInput snapshotFromJson(const nlohmann::json& j, const std::string& file);
BlackStartInput readSnapshot(const std::string& path);
void writeSnapshot(const std::string& path, const BlackStartInput& in);

nlohmann::json planToJson(const BlackStartPlan& plan);
BlackStartPlan planFromJson(const nlohmann::json& j, const std::string& file);
BlackStartPlan readPlan(const std::string& path);
void writePlan(const std::string& path, const BlackStartPlan& plan);

}  // namespace gei::milp
