// `swarm_world --list`, the binary itself: it prints every element of the scenario catalog (robot kinds,
// entities, sensors, actuators, media) with its attributes and defaults, and exits 0 without a scenario.
#include <gtest/gtest.h>

#include "scenario/catalog.hpp"
#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

TEST(WorldList, PrintsEveryKnownElementWithItsAttributes) {
  const std::string dir = fresh_dir("world_list");
  orchestrator::ProcessGroup group;
  const std::size_t index = group.start("swarm_world", {bin("swarm_world"), "--list"}, dir + "/list.txt");
  ASSERT_TRUE(group.wait(index, std::chrono::seconds(30)));
  ASSERT_TRUE(group.child(index).exit.has_value());
  EXPECT_EQ(group.child(index).exit->code, 0);
  const std::string text = read_file(dir + "/list.txt");
  for (const scenario::ElementInfo& e : scenario::scenario_catalog()) {
    EXPECT_NE(text.find("  " + e.name + "  (in " + e.where + ")"), std::string::npos) << e.name << "\n" << text;
    for (const scenario::AttributeInfo& a : e.attributes) {
      const std::string line = "    " + a.name + "=" + (a.default_value.empty() ? "(required)" : a.default_value);
      EXPECT_NE(text.find(line), std::string::npos) << e.name << ": " << line;
    }
  }
}

}  // namespace
}  // namespace swarm::testing
