// The fault schedule of <cosimulation><faults>: fixed faults, chaos expanded from the seed, and its errors.
#include <gtest/gtest.h>

#include <algorithm>

#include "scenario/scenario.hpp"

namespace swarm::scenario {
namespace {

std::string with_faults(const std::string& faults, const std::string& seed = "5") {
  return R"(<argos-configuration>
  <framework><experiment length="60" ticks_per_second="10" random_seed=")" + seed + R"("/></framework>
  <controllers><spring_damper_line id="sdl"><params/></spring_damper_line></controllers>
  <arena size="10,10,4" center="0,0,2">
    <foot-bot id="fb0"><body position="0,0,0" orientation="0,0,0"/><controller config="sdl"/></foot-bot>
    <foot-bot id="fb1"><body position="1,0,0" orientation="0,0,0"/><controller config="sdl"/></foot-bot>
    <foot-bot id="fb2"><body position="2,0,0" orientation="0,0,0"/><controller config="sdl"/></foot-bot>
  </arena>
  <cosimulation><faults>)" + faults + R"(</faults></cosimulation>
</argos-configuration>)";
}

std::string error_of(const std::string& xml) {
  try {
    parse_scenario(xml, "faults.argos");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFaults, FixedFaultsAreSortedByTime) {
  const Scenario s = parse_scenario(with_faults(R"(<fault time="20" action="restart" robot="fb1"/>
      <fault time="10" action="kill" robot="fb1"/><fault time="10" action="stop" robot="fb2"/>)"),
                                    "faults.argos");
  ASSERT_EQ(s.faults.size(), 3u);
  EXPECT_EQ(s.faults[0].time, 10);
  EXPECT_EQ(s.faults[0].action, FaultAction::Kill);  // stable: file order for equal times
  EXPECT_EQ(s.faults[1].action, FaultAction::Stop);
  EXPECT_EQ(s.faults[1].robot, "fb2");
  EXPECT_EQ(s.faults[2].time, 20);
  EXPECT_EQ(s.faults[2].action, FaultAction::Restart);
  EXPECT_FALSE(s.faults[2].chaos);
}

TEST(ScenarioFaults, ChaosIsReproducibleFromTheSeedAndStaysInItsWindow) {
  const std::string chaos = R"(<chaos action="kill" rate="0.5" start="5" end="45" restart_after="3"/>)";
  const Scenario a = parse_scenario(with_faults(chaos, "5"), "faults.argos");
  const Scenario b = parse_scenario(with_faults(chaos, "5"), "faults.argos");
  const Scenario c = parse_scenario(with_faults(chaos, "6"), "faults.argos");
  // 0.5 faults/s over 40 s: 20 kills expected; each followed by a restart 3 s later.
  ASSERT_GT(a.faults.size(), 20u);
  ASSERT_EQ(a.faults.size(), b.faults.size());
  int kills = 0, restarts = 0;
  for (std::size_t i = 0; i < a.faults.size(); ++i) {
    EXPECT_EQ(a.faults[i].time, b.faults[i].time);
    EXPECT_EQ(a.faults[i].robot, b.faults[i].robot);
    EXPECT_TRUE(a.faults[i].chaos);
    if (i > 0) {
      EXPECT_LE(a.faults[i - 1].time, a.faults[i].time);
    }
    if (a.faults[i].action == FaultAction::Kill) {
      ++kills;
      EXPECT_GE(a.faults[i].time, 5.0);
      EXPECT_LT(a.faults[i].time, 45.0);
    } else {
      ++restarts;
      EXPECT_EQ(a.faults[i].action, FaultAction::Restart);
    }
  }
  EXPECT_EQ(kills, restarts);
  EXPECT_GE(kills, 8);   // Poisson(20): far outside 8..35 would mean a broken process
  EXPECT_LE(kills, 35);
  bool differs = c.faults.size() != a.faults.size();
  for (std::size_t i = 0; !differs && i < a.faults.size(); ++i) differs = a.faults[i].time != c.faults[i].time;
  EXPECT_TRUE(differs);
}

TEST(ScenarioFaults, ChaosDoesNotMoveTheRobots) {
  // The fault stream is separate from placement's.
  const Scenario plain = parse_scenario(with_faults(""), "faults.argos");
  const Scenario chaotic =
      parse_scenario(with_faults(R"(<chaos action="stop" rate="1" end="10"/>)"), "faults.argos");
  ASSERT_EQ(plain.robots.size(), chaotic.robots.size());
  for (std::size_t i = 0; i < plain.robots.size(); ++i) EXPECT_EQ(plain.robots[i].position, chaotic.robots[i].position);
}

TEST(ScenarioFaults, ErrorsNameTheElementAndTheAllowedValues) {
  std::string e = error_of(with_faults(R"(<fault time="10" action="explode" robot="fb1"/>)"));
  EXPECT_NE(e.find("faults.argos: /argos-configuration/cosimulation/faults/fault@action"), std::string::npos) << e;
  EXPECT_NE(e.find("kill, stop, cont or restart"), std::string::npos) << e;
  e = error_of(with_faults(R"(<fault time="10" action="kill" robot="fb9"/>)"));
  EXPECT_NE(e.find("fault@robot"), std::string::npos) << e;
  EXPECT_NE(e.find("fb9"), std::string::npos) << e;
  e = error_of(with_faults(R"(<fault time="nan" action="kill" robot="fb1"/>)"));
  EXPECT_NE(e.find("fault@time"), std::string::npos) << e;
  e = error_of(with_faults(R"(<chaos action="restart" rate="1" end="10"/>)"));
  EXPECT_NE(e.find("chaos@action"), std::string::npos) << e;
  e = error_of(with_faults(R"(<chaos action="kill" rate="0" end="10"/>)"));
  EXPECT_NE(e.find("chaos@rate"), std::string::npos) << e;
  e = error_of(with_faults(R"(<chaos action="kill" rate="1" start="10" end="5"/>)"));
  EXPECT_NE(e.find("chaos@end"), std::string::npos) << e;
  e = error_of(with_faults(R"(<fault time="1" action="kill" robot="fb1" extra="1"/>)"));
  EXPECT_NE(e.find("extra"), std::string::npos) << e;
  e = error_of(with_faults(R"(<outage time="1"/>)"));
  EXPECT_NE(e.find("outage"), std::string::npos) << e;
}

// The schedule has a count limit (scenario.hpp kMaxFaults), for fixed faults and chaos together.
TEST(ScenarioFaults, AtMostTheDocumentedNumberOfFaults) {
  std::string faults;
  for (std::size_t i = 0; i < kMaxFaults; ++i) {
    faults += "<fault time=\"" + std::to_string(i % 60) + "\" action=\"stop\" robot=\"fb" + std::to_string(i % 3) + "\"/>";
  }
  const Scenario full = parse_scenario(with_faults(faults), "faults.argos");
  EXPECT_EQ(full.faults.size(), kMaxFaults);
  EXPECT_TRUE(std::is_sorted(full.faults.begin(), full.faults.end(),
                             [](const FaultDef& a, const FaultDef& b) { return a.time < b.time; }));
  std::string e = error_of(with_faults(faults + R"(<fault time="1" action="kill" robot="fb1"/>)"));
  EXPECT_NE(e.find("fault[100001]@time: more than " + std::to_string(kMaxFaults) + " faults"), std::string::npos) << e;
  // Chaos on top of fixed faults counts against the same limit.
  e = error_of(with_faults(faults + R"(<chaos action="kill" rate="10" end="50"/>)"));
  EXPECT_NE(e.find("chaos@rate: more than " + std::to_string(kMaxFaults) + " faults"), std::string::npos) << e;
}

}  // namespace
}  // namespace swarm::scenario

namespace swarm::scenario {
namespace {

std::string with_network(const std::string& links) {
  return R"(<argos-configuration>
  <framework><experiment length="60" ticks_per_second="10" random_seed="5"/></framework>
  <controllers><spring_damper_line id="sdl"><params/></spring_damper_line></controllers>
  <arena size="10,10,4" center="0,0,2">
    <foot-bot id="fb0"><body position="0,0,0" orientation="0,0,0"/><controller config="sdl"/></foot-bot>
    <foot-bot id="fb1"><body position="1,0,0" orientation="0,0,0"/><controller config="sdl"/></foot-bot>
  </arena>
  <cosimulation><network>)" + links + R"(</network></cosimulation>
</argos-configuration>)";
}

TEST(ScenarioNetwork, GlobalLinksThenPerRobotOverrides) {
  const Scenario s = parse_scenario(with_network(R"(<link robot="*" latency="0.05" loss="0.2"/>
      <link robot="fb1" direction="sensors" jitter="0.01" bandwidth="5000" reorder="0.1"/>)"),
                                    "net.argos");
  const RobotDef& fb0 = s.robots[0];
  const RobotDef& fb1 = s.robots[1];
  EXPECT_DOUBLE_EQ(fb0.sensors_link.latency, 0.05);
  EXPECT_DOUBLE_EQ(fb0.commands_link.loss, 0.2);
  EXPECT_TRUE(fb0.commands_link.active());
  // fb1's sensor link was replaced as a whole; its command link keeps the global one.
  EXPECT_DOUBLE_EQ(fb1.sensors_link.latency, 0.0);
  EXPECT_DOUBLE_EQ(fb1.sensors_link.jitter, 0.01);
  EXPECT_DOUBLE_EQ(fb1.sensors_link.bandwidth, 5000);
  EXPECT_DOUBLE_EQ(fb1.sensors_link.reorder, 0.1);
  EXPECT_DOUBLE_EQ(fb1.commands_link.latency, 0.05);
  EXPECT_DOUBLE_EQ(fb1.commands_link.loss, 0.2);
}

TEST(ScenarioNetwork, NoNetworkMeansPerfectLinks) {
  const Scenario s = parse_scenario(with_network(""), "net.argos");
  EXPECT_FALSE(s.robots[0].sensors_link.active());
  EXPECT_FALSE(s.robots[1].commands_link.active());
}

TEST(ScenarioNetwork, ErrorsNameTheAttribute) {
  auto error_of_net = [](const std::string& links) -> std::string {
    try {
      parse_scenario(with_network(links), "net.argos");
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "";
  };
  std::string e = error_of_net(R"(<link robot="*" loss="1.5"/>)");
  EXPECT_NE(e.find("link@loss"), std::string::npos) << e;
  e = error_of_net(R"(<link robot="*" latency="-0.1"/>)");
  EXPECT_NE(e.find("link@latency"), std::string::npos) << e;
  e = error_of_net(R"(<link robot="fb7" loss="0.1"/>)");
  EXPECT_NE(e.find("link@robot"), std::string::npos) << e;
  e = error_of_net(R"(<link robot="*" direction="up" loss="0.1"/>)");
  EXPECT_NE(e.find("sensors, commands or both"), std::string::npos) << e;
  e = error_of_net(R"(<link robot="*" jitter="nan"/>)");
  EXPECT_NE(e.find("link@jitter"), std::string::npos) << e;
}

// ---- fault_tick: the tick a fault applies at in lockstep ---------------------------------------------------
TEST(FaultTick, IsTheFirstTickAtOrAfterTheFaultsTime) {
  EXPECT_EQ(fault_tick(10.0, 10), 100u);
  EXPECT_EQ(fault_tick(10.01, 10), 101u);   // between ticks: the next one
  EXPECT_EQ(fault_tick(10.09, 10), 101u);
  EXPECT_EQ(fault_tick(0.0, 10), 0u);
  EXPECT_EQ(fault_tick(0.5, 1), 1u);
  EXPECT_EQ(fault_tick(2.5, 1000), 2500u);
  EXPECT_EQ(fault_tick(1e7, 1000), 10'000'000'000ull);  // the schema's limits do not overflow
}

TEST(FaultTick, DecimalTimesLandOnTheirTickDespiteBinaryRounding) {
  // 0.3 * 10 is 3.0000000000000004 in binary: a plain ceil would say tick 4.
  EXPECT_EQ(fault_tick(0.3, 10), 3u);
  EXPECT_EQ(fault_tick(0.7, 10), 7u);
  EXPECT_EQ(fault_tick(2.3, 10), 23u);
  EXPECT_EQ(fault_tick(0.15, 20), 3u);
  // Every decimal tenth at 10 ticks/s, up to an hour.
  for (int k = 0; k <= 36000; ++k) ASSERT_EQ(fault_tick(k / 10.0, 10), static_cast<std::uint64_t>(k)) << k;
}

TEST(FaultTick, OfTheThesisLivelinessTimeout) {
  // The dead tick of a silenced agent is fault tick + fault_tick(liveliness_timeout): 1 s at 10 ticks/s.
  EXPECT_EQ(fault_tick(1.0, 10), 10u);
  EXPECT_EQ(fault_tick(0.25, 10), 3u);  // a timeout between ticks rounds up: never dead early
}

}  // namespace
}  // namespace swarm::scenario
