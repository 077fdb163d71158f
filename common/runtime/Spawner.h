#pragma once
// A process that starts others by fork, without exec: `gei_agent spawn`.
//
// Starting 340 house processes on two cores was mostly the cost of starting a process:
// mapping and relocating 29 shared libraries (about 800 page faults a process, dear in this
// paravirtualized guest) and, in the launcher, a shell fork and an nsenter exec per house.
// A spawner has the libraries loaded once; each child it forks shares them and runs the
// house's own main, as its own process with its own PID, network namespace, environment
// and output file. It forks before it has any thread, so a child is a clean copy.
//
// Requests come one per line on `in`, fields separated by tabs:
//   NETNS <TAB> OUTPUT <TAB> [NAME=VALUE <TAB>]... -- <TAB> ARG [<TAB> ARG]...
// NETNS is a network namespace file (/run/netns/NAME) the child joins, or "-"; OUTPUT the
// file its stdout and stderr are appended to; NAME=VALUE set in its environment; ARGs
// its command line after the program name. For each line the spawner answers on `out`
// with the child's PID, or "error: WHY". Each child that ends is appended to `exits_file`
// as "PID EXIT_CODE" (128 + the signal for a killed one, as a shell says). When `in` ends,
// the spawner waits for its children and returns 0.
#include <functional>
#include <string>
#include <vector>

namespace gei::runtime {

struct SpawnRequest {
  std::string netns;   // "" for none
  std::string output;  // stdout and stderr
  std::vector<std::pair<std::string, std::string>> env;
  std::vector<std::string> args;
};

// Parses one request line; throws std::invalid_argument saying what is wrong.
SpawnRequest parseSpawnRequest(const std::string& line);

// The child's main: its arguments (after the program name); returns its exit code.
using ChildMain = std::function<int(const std::vector<std::string>& args)>;

// Serves requests from file descriptor `in_fd`, answering on `out_fd`, until `in_fd` ends
// and every child has been reaped.
int serveSpawns(int in_fd, int out_fd, const std::string& exits_file, const ChildMain& child_main);

}  // namespace gei::runtime
