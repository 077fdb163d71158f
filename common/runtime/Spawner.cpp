#include "common/runtime/Spawner.h"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace gei::runtime {
namespace {

std::vector<std::string> splitTabs(const std::string& line) {
  std::vector<std::string> fields;
  size_t from = 0;
  for (;;) {
    const auto tab = line.find('\t', from);
    fields.push_back(line.substr(from, tab == std::string::npos ? std::string::npos : tab - from));
    if (tab == std::string::npos) return fields;
    from = tab + 1;
  }
}

void writeAll(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<size_t>(n);
  }
}

// In the child: its namespace, output and environment, then its main. Never returns.
[[noreturn]] void becomeChild(const SpawnRequest& r, const ChildMain& child_main) {
  const int out = ::open(r.output.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
  if (out < 0) _exit(126);
  ::dup2(out, STDOUT_FILENO);
  ::dup2(out, STDERR_FILENO);
  ::close(out);
  const int null = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (null >= 0) {
    ::dup2(null, STDIN_FILENO);
    ::close(null);
  }
  if (!r.netns.empty()) {
    const int ns = ::open(r.netns.c_str(), O_RDONLY | O_CLOEXEC);
    if (ns < 0 || ::setns(ns, CLONE_NEWNET) != 0) {
      writeAll(STDERR_FILENO, "gei spawner: cannot join the network namespace " + r.netns + " (" + std::strerror(errno) + ")\n");
      _exit(126);
    }
    ::close(ns);
  }
  for (const auto& [name, value] : r.env) ::setenv(name.c_str(), value.c_str(), 1);
  std::exit(child_main(r.args));
}

void recordExit(const std::string& exits_file, pid_t pid, int status) {
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  const int fd = ::open(exits_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;
  writeAll(fd, std::to_string(pid) + " " + std::to_string(rc) + "\n");
  ::close(fd);
}

}  // namespace

SpawnRequest parseSpawnRequest(const std::string& line) {
  const auto f = splitTabs(line);
  if (f.size() < 4)
    throw std::invalid_argument("expected 'NETNS<TAB>OUTPUT<TAB>[NAME=VALUE<TAB>]...--<TAB>ARG...', got " +
                                std::to_string(f.size()) + " field(s)");
  SpawnRequest r;
  r.netns = f[0] == "-" ? "" : f[0];
  r.output = f[1];
  if (r.output.empty()) throw std::invalid_argument("no output file (field 2)");
  size_t i = 2;
  for (; i < f.size() && f[i] != "--"; ++i) {
    const auto eq = f[i].find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument("'" + f[i] + "' is not NAME=VALUE (the environment comes before '--')");
    r.env.emplace_back(f[i].substr(0, eq), f[i].substr(eq + 1));
  }
  if (i == f.size()) throw std::invalid_argument("no '--' before the command's arguments");
  r.args.assign(f.begin() + static_cast<long>(i) + 1, f.end());
  if (r.args.empty()) throw std::invalid_argument("no arguments after '--'");
  return r;
}

int serveSpawns(int in_fd, int out_fd, const std::string& exits_file, const ChildMain& child_main) {
  std::string pending;
  bool input_open = true;
  int children = 0;
  auto reap = [&](int flags) {
    for (;;) {
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, flags);
      if (pid > 0) {
        recordExit(exits_file, pid, status);
        --children;
      } else if (!(pid < 0 && errno == EINTR)) {
        return;  // none ended yet (WNOHANG), or none left (ECHILD)
      }
    }
  };
  ::signal(SIGCHLD, SIG_DFL);  // an ignored SIGCHLD (inherited) would reap the children unseen
  while (input_open) {
    pollfd p{in_fd, POLLIN, 0};
    // Children are reaped at least every 100 ms, so their exits are known soon after.
    const int ready = ::poll(&p, 1, 100);
    reap(WNOHANG);
    if (ready <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(in_fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      input_open = false;
      break;
    }
    pending.append(buf, static_cast<size_t>(n));
    for (auto eol = pending.find('\n'); eol != std::string::npos; eol = pending.find('\n')) {
      const std::string line = pending.substr(0, eol);
      pending.erase(0, eol + 1);
      if (line.empty()) continue;
      SpawnRequest r;
      try {
        r = parseSpawnRequest(line);
      } catch (const std::invalid_argument& e) {
        writeAll(out_fd, std::string("error: ") + e.what() + "\n");
        continue;
      }
      const pid_t pid = ::fork();
      if (pid == 0) becomeChild(r, child_main);
      if (pid < 0) {
        writeAll(out_fd, std::string("error: fork failed (") + std::strerror(errno) + ")\n");
        continue;
      }
      ++children;
      writeAll(out_fd, std::to_string(pid) + "\n");
    }
  }
  if (children > 0) reap(0);
  return 0;
}

}  // namespace gei::runtime
