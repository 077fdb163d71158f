#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/core/Error.h"
#include "common/feeder/DssParser.h"
#include "common/feeder/TapTable.h"

using namespace gei::feeder;

namespace {

const Line& lineOf(const FeederModel& m, const std::string& n) { return m.lines[static_cast<size_t>(m.lineIndex(n))]; }
const Transformer& xfOf(const FeederModel& m, const std::string& n) {
  return m.transformers[static_cast<size_t>(m.transformerIndex(n))];
}
const Load& loadOf(const FeederModel& m, const std::string& n) {
  for (const auto& l : m.loads)
    if (l.name == n) return l;
  throw std::runtime_error("no load " + n);
}

// Runs parseDss and returns the InputError message ("" if none).
std::string errorOf(const std::string& text) {
  try {
    parseDss(text, "bad.dss", "tests/data/feeder");
  } catch (const gei::InputError& e) {
    return e.what();
  }
  return "";
}

const std::string kHead = "Clear\nNew Circuit.t basekv=4.16 bus1=s\nNew Line.L1 Bus1=s Bus2=a r1=0.1 x1=0.2 length=1\n"
                          "New Line.L2 Phases=1 Bus1=a.2 Bus2=b.2 r1=0.1 x1=0.2 length=1\n";

}  // namespace

TEST(feeder_parser, SmallFeederRedirectUnitsAndMatrices) {
  FeederModel m = loadDss("tests/data/feeder/small_master.dss");
  EXPECT_EQ(m.name, "small");
  EXPECT_EQ(m.source.bus, "src");
  // L1: code in ohm/kft, 500 ft -> factor 0.5.
  const Line& l1 = lineOf(m, "L1");
  ASSERT_EQ(l1.nphases(), 3);
  EXPECT_NEAR(l1.z_ohm(0, 0).real(), 0.15, 1e-12);
  EXPECT_NEAR(l1.z_ohm(1, 0).imag(), 0.1, 1e-12);
  EXPECT_NEAR(l1.z_ohm(0, 2).imag(), 0.1, 1e-12);  // lower triangle mirrored
  // cmatrix 3 nF/kft * 0.5 kft -> B = w C
  EXPECT_NEAR(l1.y_shunt_s(0, 0).imag(), 2 * std::numbers::pi * 60 * 1.5e-9, 1e-15);
  // L2: symmetrical components, 1 phase, 0.1 km of a km code.
  const Line& l2 = lineOf(m, "l2");
  EXPECT_EQ(l2.phases1, std::vector<int>{2});
  EXPECT_NEAR(l2.z_ohm(0, 0).real(), 0.05, 1e-12);
  EXPECT_NEAR(l2.z_ohm(0, 0).imag(), 0.025, 1e-12);
  // Switch: r1 = 1e-3 per unit length times length 0.001.
  const Line& sw = lineOf(m, "SW");
  EXPECT_TRUE(sw.is_switch);
  EXPECT_NEAR(sw.z_ohm(0, 0).real(), 1e-6, 1e-15);
  EXPECT_NEAR(sw.z_ohm(0, 1).real(), 0.0, 1e-15);
  // like= copies, buses override, RPN tap edits winding 2.
  const Transformer& regc = xfOf(m, "regc");
  EXPECT_EQ(regc.windings[0].bus, "c");
  EXPECT_EQ(regc.windings[0].nodes, std::vector<int>{3});
  EXPECT_EQ(regc.bank, "reg");
  EXPECT_NEAR(regc.windings[1].tap_pu, 1.01875, 1e-12);
  EXPECT_NEAR(regc.xhl_percent, 0.01, 1e-12);
  EXPECT_NEAR(xfOf(m, "rega").windings[1].tap_pu, 1.0, 1e-12);
  ASSERT_EQ(m.regcontrols.size(), 1u);
  EXPECT_NEAR(m.regcontrols[0].vreg, 122, 1e-12);
  // Loads: pf, delta nodes, '~' continuation.
  EXPECT_NEAR(loadOf(m, "lb").kvar, 15.0, 1e-9);
  EXPECT_EQ(loadOf(m, "lb").model, 2);
  const Load& ld = loadOf(m, "ld");
  EXPECT_EQ(ld.conn, Connection::Delta);
  EXPECT_EQ(ld.nodes, (std::vector<int>{1, 2}));
  EXPECT_NEAR(ld.kvar, 10.0, 1e-12);
  // Buses: phases from wires, bases, coordinates.
  EXPECT_EQ(m.bus("b").phases, std::vector<int>{2});
  EXPECT_EQ(m.bus("cr").phases, (std::vector<int>{1, 3}));
  EXPECT_NEAR(m.bus("cr").kv_base_ll, 4.16, 1e-12);
  EXPECT_TRUE(m.bus("c").has_coords);
  EXPECT_NEAR(m.bus("c").y, -50, 1e-12);
}

TEST(feeder_parser, Ieee123Flattened) {
  FeederModel m = loadDss("data/ieee123/ieee123.dss");
  EXPECT_EQ(m.source.bus, "150");
  EXPECT_EQ(m.loads.size(), 91u);
  EXPECT_EQ(m.capacitors.size(), 4u);
  EXPECT_EQ(m.transformers.size(), 8u);  // reg1a, 6 single-phase regulator units, XFM1
  EXPECT_NEAR(m.bus("610").kv_base_ll, 0.48, 1e-12);
  EXPECT_NEAR(m.bus("160r").kv_base_ll, 4.16, 1e-12);
  // L115 = line code 1 (ohm/kft) x 0.4 kft
  EXPECT_NEAR(lineOf(m, "l115").z_ohm(0, 0).real(), 0.086666667 * 0.4, 1e-9);
  EXPECT_NEAR(lineOf(m, "l81").length, 0.475, 1e-12);  // Kersting's length (README)
  const Transformer& x = xfOf(m, "xfm1");
  EXPECT_EQ(x.windings[0].conn, Connection::Delta);
  EXPECT_NEAR(x.windings[1].kv, 0.48, 1e-12);
  EXPECT_NEAR(x.xhl_percent, 2.72, 1e-12);
  EXPECT_TRUE(m.bus("61s").has_coords);
}

TEST(feeder_parser, KerstingTapsCsv) {
  FeederModel m = loadDss("data/ieee123/ieee123.dss");
  applyTaps(m, readTapsCsv("data/ieee123/kersting_taps.csv"), "kersting_taps.csv");
  EXPECT_NEAR(xfOf(m, "reg1a").windings[1].tap_pu, 1 + 0.00625 * 7, 1e-12);
  EXPECT_NEAR(xfOf(m, "reg4a").windings[1].tap_pu, 1.05, 1e-12);
  EXPECT_NEAR(xfOf(m, "reg3c").windings[1].tap_pu, 0.99375, 1e-12);
}

TEST(feeder_parser, RpnArithmetic) {
  EXPECT_NEAR(evalDssNumber("(0.00625 -1 * 1 +)", "t"), 0.99375, 1e-15);
  EXPECT_NEAR(evalDssNumber("(2 3 ^ 4 /)", "t"), 2.0, 1e-15);
  EXPECT_NEAR(evalDssNumber("7.5", "t"), 7.5, 1e-15);
  EXPECT_THROW(evalDssNumber("(1 +)", "t"), gei::InputError);
  EXPECT_THROW(evalDssNumber("(1 2 %)", "t"), gei::InputError);
  EXPECT_THROW(evalDssNumber("12kv", "t"), gei::InputError);
}

TEST(feeder_parser, MissingFileNamesFileAndLine) {
  EXPECT_THROW(loadDss("tests/data/feeder/no_such.dss"), gei::InputError);
  std::string e = errorOf(kHead + "Redirect nowhere.dss\n");
  EXPECT_NE(e.find("bad.dss:5"), std::string::npos) << e;
  EXPECT_NE(e.find("nowhere.dss"), std::string::npos) << e;
}

TEST(feeder_parser, UnknownLineCode) {
  std::string e = errorOf(kHead + "New Line.L3 Bus1=a Bus2=c LineCode=999 length=1\n");
  EXPECT_NE(e.find("bad.dss:5"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown line code '999'"), std::string::npos) << e;
}

TEST(feeder_parser, PhaseTheBusDoesNotHave) {
  std::string e = errorOf(kHead + "\nNew Load.X Bus1=b.3 phases=1 kV=2.4 kW=10 kvar=1\n");
  EXPECT_NE(e.find("bad.dss:6"), std::string::npos) << e;
  EXPECT_NE(e.find("has no phase 3"), std::string::npos) << e;
}

TEST(feeder_parser, LoadOnMissingBus) {
  std::string e = errorOf(kHead + "New Load.X Bus1=zz.1 phases=1 kV=2.4 kW=10 kvar=1\n");
  EXPECT_NE(e.find("bad.dss:5"), std::string::npos) << e;
  EXPECT_NE(e.find("bus 'zz' does not exist"), std::string::npos) << e;
}

TEST(feeder_parser, UnknownWordsAreErrors) {
  EXPECT_NE(errorOf(kHead + "Solve\n").find("bad.dss:5: unknown command 'Solve'"), std::string::npos);
  EXPECT_NE(errorOf(kHead + "New Line.L3 Bus1=a Bus2=c colour=red\n").find("unknown property 'colour'"),
            std::string::npos);
  EXPECT_NE(errorOf(kHead + "New Fuse.F1 Bus1=a\n").find("unknown element class 'Fuse'"), std::string::npos);
  EXPECT_NE(errorOf(kHead + "Set MaxControlIter=30\n").find("unknown Set option 'maxcontroliter'"),
            std::string::npos);
  EXPECT_NE(errorOf(kHead + "New Line.L3 Bus1=a Bus2=c units=furlong\n").find("bad.dss:5"), std::string::npos);
  EXPECT_NE(errorOf(kHead + "New Line.L3 Bus1=a.4 Bus2=c\n").find("node '4'"), std::string::npos);
}

TEST(feeder_parser, TapCsvErrorsNameTheLine) {
  FeederModel m = loadDss("data/ieee123/ieee123.dss");
  try {
    applyTaps(m, {{"regx", 1.0, 3}}, "t.csv");
    FAIL();
  } catch (const gei::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv:3"), std::string::npos);
  }
}

// The regulator lines of Run_IEEE123Bus.DSS (RPN taps, RegControl edits) give
// the taps the project ships in kersting_taps.csv.
TEST(feeder_parser, RunScriptTapsEqualKerstingCsv) {
  FeederModel run = loadDss("tests/data/feeder/kersting_run_taps.dss");
  auto taps = readTapsCsv("data/ieee123/kersting_taps.csv");
  ASSERT_EQ(taps.size(), 7u);
  for (const auto& t : taps) EXPECT_NEAR(xfOf(run, t.transformer).windings[1].tap_pu, t.tap_pu, 1e-12) << t.transformer;
  for (const auto& r : run.regcontrols) EXPECT_EQ(r.max_tap_change, 0) << r.name;
}
