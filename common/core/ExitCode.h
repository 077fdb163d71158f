#pragma once
// Process exit codes shared by the three executables and the launcher.
namespace gei {
enum ExitCode : int {
  kExitOk = 0,
  kExitRuntimeError = 1,  // a failure during the run (DDS, solver adapter, I/O)
  kExitBadInput = 2,      // bad scenario, options or data files
  kExitInterrupted = 130  // stopped by SIGINT/SIGTERM
};
}  // namespace gei
