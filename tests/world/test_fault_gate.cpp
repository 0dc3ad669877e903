// The lockstep fault gate's bookkeeping (world/server/fault_gate.hpp), without DDS: which faults are due at a
// tick, and what each does to the world's view of its robot's agent.
#include "world/server/fault_gate.hpp"

#include <gtest/gtest.h>

namespace swarm::world {
namespace {

using scenario::FaultAction;
using scenario::FaultDef;

const std::vector<std::string> kRobots = {"fb0", "fb1", "fb2"};

FaultDef fault(double time, FaultAction action, const std::string& robot) {
  FaultDef f;
  f.time = time;
  f.action = action;
  f.robot = robot;
  return f;
}

// liveliness_timeout 1 s at 10 ticks/s: dead 10 ticks after falling silent.
FaultGateBook book(const std::vector<FaultDef>& faults) { return FaultGateBook(faults, 10, kRobots, 1.0); }

TEST(FaultGate, GatesOnlyTheTicksWithFaultsDue) {
  FaultGateBook b = book({fault(10, FaultAction::Kill, "fb1"), fault(20.05, FaultAction::Restart, "fb1")});
  EXPECT_EQ(b.size(), 2u);
  EXPECT_TRUE(b.due(99).empty());
  ASSERT_EQ(b.due(100).size(), 1u);
  EXPECT_EQ(b.due(100)[0].robot, 1u);
  EXPECT_EQ(b.due(100)[0].robot_id, "fb1");
  b.apply(100, {true});
  EXPECT_EQ(b.applied(), 1u);
  EXPECT_TRUE(b.due(100).empty());  // taken
  EXPECT_TRUE(b.due(200).empty());
  ASSERT_EQ(b.due(201).size(), 1u);  // 20.05 s is between ticks 200 and 201
  EXPECT_EQ(b.due(201)[0].tick, 201u);
}

TEST(FaultGate, AGateTakesEveryFaultDueAtOrBeforeItInScheduleOrder) {
  // due() is everything no gate took yet, so a gate never leaves a fault behind, whatever ticks it falls on.
  FaultGateBook b = book({fault(3, FaultAction::Stop, "fb0"), fault(3, FaultAction::Kill, "fb2"),
                          fault(5, FaultAction::Continue, "fb0")});
  const auto due = b.due(50);
  ASSERT_EQ(due.size(), 3u);
  EXPECT_EQ(due[0].action, FaultAction::Stop);
  EXPECT_EQ(due[1].action, FaultAction::Kill);
  EXPECT_EQ(due[2].action, FaultAction::Continue);
  const auto effects = b.apply(50, {true, true, true});
  EXPECT_EQ(effects, (std::vector<GateEffect>{GateEffect::Silenced, GateEffect::Silenced, GateEffect::Revived}));
  EXPECT_FALSE(b.silent(0));
  EXPECT_TRUE(b.reviving(0));
  EXPECT_TRUE(b.silent(2));
}

TEST(FaultGate, ASilencedAgentIsDeadOneLivelinessTimeoutLaterInTicks) {
  FaultGateBook b = book({fault(10, FaultAction::Kill, "fb1")});
  b.apply(100, {true});
  EXPECT_TRUE(b.silent(1));
  EXPECT_FALSE(b.silent(0));
  EXPECT_EQ(b.dead_after_ticks(), 10u);
  EXPECT_FALSE(b.dead_by(1, 109));
  EXPECT_TRUE(b.dead_by(1, 110));
  EXPECT_TRUE(b.dead_by(1, 500));
  EXPECT_FALSE(b.dead_by(0, 500));
}

TEST(FaultGate, ContinueRevivesAStoppedAgentUntilItAnswers) {
  FaultGateBook b = book({fault(15, FaultAction::Stop, "fb1"), fault(25, FaultAction::Continue, "fb1")});
  EXPECT_EQ(b.apply(150, {true}), std::vector<GateEffect>{GateEffect::Silenced});
  EXPECT_EQ(b.apply(250, {true}), std::vector<GateEffect>{GateEffect::Revived});
  EXPECT_FALSE(b.silent(1));
  EXPECT_FALSE(b.dead_by(1, 300));
  EXPECT_TRUE(b.reviving(1));
  b.answered(1);
  EXPECT_FALSE(b.reviving(1));
}

TEST(FaultGate, ContinueOfAnAgentThatIsNotSilentChangesNothing) {
  FaultGateBook b = book({fault(5, FaultAction::Continue, "fb0")});
  EXPECT_EQ(b.apply(50, {true}), std::vector<GateEffect>{GateEffect::None});
  EXPECT_FALSE(b.reviving(0));
}

TEST(FaultGate, RestartRevivesSilentOrNot) {
  FaultGateBook b = book({fault(10, FaultAction::Kill, "fb0"), fault(20, FaultAction::Restart, "fb0"),
                          fault(30, FaultAction::Restart, "fb2")});
  b.apply(100, {true});
  EXPECT_EQ(b.apply(200, {true}), std::vector<GateEffect>{GateEffect::Restarted});
  EXPECT_FALSE(b.silent(0));
  EXPECT_TRUE(b.reviving(0));
  EXPECT_EQ(b.apply(300, {true}), std::vector<GateEffect>{GateEffect::Restarted});
  EXPECT_TRUE(b.reviving(2));
}

TEST(FaultGate, StopThenKillStaysSilentSinceTheStop) {
  FaultGateBook b = book({fault(10, FaultAction::Stop, "fb0"), fault(10.5, FaultAction::Kill, "fb0")});
  b.apply(100, {true});
  EXPECT_EQ(b.apply(105, {true}), std::vector<GateEffect>{GateEffect::None});
  EXPECT_TRUE(b.dead_by(0, 110));  // counted from tick 100, not 105
}

TEST(FaultGate, AFaultTheOrchestratorCouldNotApplyChangesNothing) {
  FaultGateBook b = book({fault(10, FaultAction::Kill, "fb0"), fault(20, FaultAction::Continue, "fb0")});
  b.apply(100, {true});
  // A cont of a killed agent: not running, so the orchestrator reports it not applied; the robot stays silent.
  EXPECT_EQ(b.apply(200, {false}), std::vector<GateEffect>{GateEffect::None});
  EXPECT_TRUE(b.silent(0));
  EXPECT_FALSE(b.reviving(0));
  EXPECT_EQ(b.applied(), 2u);
}

TEST(FaultGate, AnAnswerForAnotherNumberOfFaultsIsRefused) {
  FaultGateBook b = book({fault(10, FaultAction::Kill, "fb0")});
  EXPECT_THROW(b.apply(100, {}), std::runtime_error);
  EXPECT_THROW(b.apply(100, {true, true}), std::runtime_error);
  EXPECT_EQ(b.applied(), 0u);
}

TEST(FaultGate, FaultsOnUnknownRobotsAreRefused) {
  EXPECT_THROW(book({fault(1, FaultAction::Kill, "eb9")}), std::invalid_argument);
}

}  // namespace
}  // namespace swarm::world
