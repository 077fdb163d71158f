#include <gtest/gtest.h>

#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "common/runtime/Spawner.h"

using gei::runtime::parseSpawnRequest;
using gei::runtime::serveSpawns;

namespace {
std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
std::string parseError(const std::string& line) {
  try {
    parseSpawnRequest(line);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(runtime_Spawner, RequestsAreParsedOrRefusedWithTheReason) {
  const auto r = parseSpawnRequest("/run/netns/n1\t/tmp/h.out\tA=1\tB=x=y\t--\trun\t--house\t7");
  EXPECT_EQ(r.netns, "/run/netns/n1");
  EXPECT_EQ(r.output, "/tmp/h.out");
  ASSERT_EQ(r.env.size(), 2u);
  EXPECT_EQ(r.env[1].first, "B");
  EXPECT_EQ(r.env[1].second, "x=y");
  EXPECT_EQ(r.args, (std::vector<std::string>{"run", "--house", "7"}));
  EXPECT_TRUE(parseSpawnRequest("-\to\t--\trun").netns.empty());
  EXPECT_NE(parseError("-\to\trun").find("field"), std::string::npos);
  EXPECT_NE(parseError("-\to\tNOEQUALS\t--\trun").find("not NAME=VALUE"), std::string::npos);
  EXPECT_NE(parseError("-\to\tA=1\tB=2").find("no '--'"), std::string::npos);
  EXPECT_NE(parseError("-\to\tA=1\t--").find("no arguments"), std::string::npos);
  EXPECT_NE(parseError("-\t\t--\trun").find("no output"), std::string::npos);
}

// Each request becomes a process of its own (its PID answered, its output, environment and
// arguments its own); each exit is recorded with its code, a killed one as 128 + signal.
TEST(runtime_Spawner, ChildrenRunApartAndTheirExitsAreRecorded) {
  const auto dir = std::filesystem::temp_directory_path() / ("gei_spawner_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string exits = (dir / "exits").string();
  int in[2], out[2];
  ASSERT_EQ(::pipe(in), 0);
  ASSERT_EQ(::pipe(out), 0);
  std::ostringstream req;
  req << "-\t" << (dir / "a.out").string() << "\tGEI_SPAWN_TEST=alpha\t--\tsay\t3\n"
      << "not a request\n"
      << "-\t" << (dir / "b.out").string() << "\t--\tdie\n";
  const std::string text = req.str();
  ASSERT_EQ(::write(in[1], text.data(), text.size()), static_cast<ssize_t>(text.size()));
  ::close(in[1]);
  const int rc = serveSpawns(in[0], out[1], exits, [](const std::vector<std::string>& args) {
    if (args.at(0) == "die") std::raise(SIGKILL);
    std::cout << "pid " << ::getpid() << " env " << std::getenv("GEI_SPAWN_TEST") << " arg " << args.at(1) << std::endl;
    return std::stoi(args.at(1));
  });
  ::close(in[0]);
  ::close(out[1]);
  EXPECT_EQ(rc, 0);
  std::string answers;
  char buf[512];
  for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) answers.append(buf, static_cast<size_t>(n));
  ::close(out[0]);
  std::istringstream lines(answers);
  std::string first, second, third;
  std::getline(lines, first);
  std::getline(lines, second);
  std::getline(lines, third);
  ASSERT_FALSE(first.empty());
  EXPECT_NE(std::stoi(first), ::getpid());
  EXPECT_EQ(second.rfind("error: ", 0), 0u) << second;
  EXPECT_EQ(slurp(dir / "a.out"), "pid " + first + " env alpha arg 3\n");
  EXPECT_EQ(std::getenv("GEI_SPAWN_TEST"), nullptr);  // set in the child only
  const std::string recorded = slurp(exits);
  EXPECT_NE(recorded.find(first + " 3\n"), std::string::npos) << recorded;
  EXPECT_NE(recorded.find(third + " " + std::to_string(128 + SIGKILL) + "\n"), std::string::npos) << recorded;
  std::filesystem::remove_all(dir);
}
