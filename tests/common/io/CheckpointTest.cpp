#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "common/core/Error.h"
#include "common/io/Checkpoint.h"

using gei::io::CheckpointReader;
using gei::io::CheckpointWriter;

TEST(io_Checkpoint, EveryValueComesBackBitForBit) {
  CheckpointWriter w;
  const std::vector<double> v{0.1, -1.0 / 3.0, 1e-300, 6.02214076e23, std::numeric_limits<double>::denorm_min(), -0.0};
  w.put("x", 0.1 + 0.2);
  w.put("n", 42);
  w.put("big", 1LL << 60);
  w.put("ok", true);
  w.put("name", std::string("solved plan"));
  w.put("v", v);
  w.put("empty", std::vector<double>{});
  w.put("nan", std::nan(""));
  const auto path = std::filesystem::temp_directory_path() / "gei_checkpoint_test.state";
  w.save(path.string());
  const auto r = CheckpointReader::load(path.string());
  EXPECT_EQ(r.number("x"), 0.1 + 0.2);
  EXPECT_EQ(r.integer("n"), 42);
  EXPECT_EQ(r.integer("big"), 1LL << 60);
  EXPECT_TRUE(r.flag("ok"));
  EXPECT_EQ(r.text("name"), "solved plan");
  const auto back = r.numbers("v");
  ASSERT_EQ(back.size(), v.size());
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(std::signbit(back[i]), std::signbit(v[i])) << i;
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(back[i], v[i]) << i;
  EXPECT_TRUE(r.numbers("empty").empty());
  EXPECT_TRUE(std::isnan(r.number("nan")));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  std::filesystem::remove(path);
}

TEST(io_Checkpoint, BadFilesNameTheLineOrTheKey) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const gei::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { CheckpointReader::load("/nonexistent/x.state"); }).find("cannot read"), std::string::npos);
  EXPECT_NE(message([] { CheckpointReader::parse("a\tf\t0x1p+0\nbroken line\n", "c.state"); }).find("c.state:2"),
            std::string::npos);
  EXPECT_NE(message([] { CheckpointReader::parse("a\tq\t1\n", "c.state"); }).find("kind 'q'"), std::string::npos);
  const auto r = CheckpointReader::parse("a\tf\tzz\nb\tv\t3 0x1p+0\nc\ti\t7\n", "c.state");
  EXPECT_NE(message([&] { r.number("a"); }).find("not a number"), std::string::npos);
  EXPECT_NE(message([&] { r.numbers("b"); }).find("the count says 3"), std::string::npos);
  EXPECT_NE(message([&] { r.number("c"); }).find("expected f"), std::string::npos);
  EXPECT_NE(message([&] { r.integer("missing"); }).find("no 'missing'"), std::string::npos);
  CheckpointWriter w;
  EXPECT_THROW(w.put("k", std::string("two\nlines")), std::invalid_argument);
}

namespace {
std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void spit(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::trunc) << s; }
std::string loadError(const std::filesystem::path& p) {
  try {
    CheckpointReader::load(p.string());
  } catch (const gei::InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

// A small record is written in place: a shorter one over a longer one leaves the longer
// one's tail in the file, which the header's length excludes.
TEST(io_Checkpoint, ShorterRecordInPlaceIgnoresTheOldTail) {
  const auto path = std::filesystem::temp_directory_path() / "gei_checkpoint_inplace.state";
  std::filesystem::remove(path);
  CheckpointWriter longer;
  longer.put("a", 1);
  longer.put("zz_only_in_the_longer_one", std::string(300, 'x'));
  longer.save(path.string());
  const auto size_before = std::filesystem::file_size(path);
  CheckpointWriter shorter;
  shorter.put("a", 2);
  shorter.save(path.string());
  EXPECT_EQ(std::filesystem::file_size(path), size_before);  // written over, not replaced
  const auto r = CheckpointReader::load(path.string());
  EXPECT_EQ(r.integer("a"), 2);
  EXPECT_FALSE(r.has("zz_only_in_the_longer_one"));
  EXPECT_EQ(slurp(path).rfind("gei-checkpoint ", 0), 0u);
  std::filesystem::remove(path);
}

// A record over a page goes through a temporary file and a rename, and loads the same.
TEST(io_Checkpoint, LongRecordIsRenamedIntoPlace) {
  const auto path = std::filesystem::temp_directory_path() / "gei_checkpoint_long.state";
  CheckpointWriter w;
  w.put("v", std::vector<double>(400, 1.0 / 3.0));
  ASSERT_GT(w.text().size(), CheckpointWriter::kInPlaceBytes);
  w.save(path.string());
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  EXPECT_EQ(CheckpointReader::load(path.string()).numbers("v").size(), 400u);
  std::filesystem::remove(path);
}

// A torn, altered or foreign file is refused with its name, never half read.
TEST(io_Checkpoint, TornAlteredOrForeignFilesAreRefused) {
  const auto path = std::filesystem::temp_directory_path() / "gei_checkpoint_torn.state";
  CheckpointWriter w;
  w.put("agent.step", 7);
  w.put("agent.held_kw", 1.5);
  w.save(path.string());
  const std::string whole = slurp(path);
  spit(path, whole.substr(0, whole.size() - 5));
  EXPECT_NE(loadError(path).find("torn or altered"), std::string::npos) << loadError(path);
  std::string altered = whole;
  altered[altered.find("agent.step\ti\t7")] = 'b';
  spit(path, altered);
  EXPECT_NE(loadError(path).find("torn or altered"), std::string::npos);
  spit(path, w.text());  // the lines without a header
  EXPECT_NE(loadError(path).find("not a checkpoint"), std::string::npos);
  EXPECT_NE(loadError(path).find(path.string()), std::string::npos);
  spit(path, "");
  EXPECT_NE(loadError(path).find("not a checkpoint"), std::string::npos);
  std::filesystem::remove(path);
}
