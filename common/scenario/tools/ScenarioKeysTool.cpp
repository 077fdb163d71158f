// scenario_keys: prints the scenario file reference (docs/scenario.md) from the table of
// keys the loader uses.
//   scenario_keys > docs/scenario.md
#include <iostream>

#include "common/core/CommandLine.h"
#include "common/scenario/ScenarioKeys.h"

int main(int argc, char** argv) {
  CLI::App app{
      "scenario_keys: prints the scenario file reference in Markdown (docs/scenario.md) from the table "
      "of keys, units, defaults and ranges the loader uses"};
  if (int rc = 0; !gei::parseCommandLine(app, argc, argv, rc)) return rc;
  std::cout << gei::scenario::scenarioReferenceMarkdown();
  return gei::kExitOk;
}
