#include "orchestrator/trajectory.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace swarm::orchestrator {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("swarm_test_" + name);
  std::ofstream(path) << text;
  return path.string();
}

TEST(Trajectory, ReadsRowsPerRobotAndTicks) {
  const std::string path = write_temp("poses_ok.csv",
                                      "time,tick,robot,kind,x,y,z,yaw,alive\n"
                                      "0.000,0,fb0,foot-bot,1.000000,2.000000,0.000000,0.500000,1\n"
                                      "0.000,0,eb0,eye-bot,0.500000,0.000000,0.000000,0.000000,1\n"
                                      "0.100,1,fb0,foot-bot,1.100000,2.000000,0.000000,0.500000,1\n"
                                      "0.100,1,eb0,eye-bot,0.500000,0.000000,0.200000,0.000000,0\n");
  const Trajectories t = read_poses_csv(path);
  ASSERT_EQ(t.ticks.size(), 2u);
  EXPECT_EQ(t.ticks[1], 1u);
  EXPECT_DOUBLE_EQ(t.times[1], 0.1);
  ASSERT_EQ(t.by_robot.at("fb0").size(), 2u);
  EXPECT_DOUBLE_EQ(t.by_robot.at("fb0")[1].x, 1.1);
  EXPECT_EQ(t.by_robot.at("eb0")[1].kind, "eye-bot");
  EXPECT_FALSE(t.by_robot.at("eb0")[1].alive);
  EXPECT_DOUBLE_EQ(t.by_robot.at("eb0")[1].z, 0.2);
}

TEST(Trajectory, RejectsWrongHeaderAndBadRows) {
  EXPECT_THROW(read_poses_csv(write_temp("poses_hdr.csv", "t,x\n")), std::runtime_error);
  try {
    read_poses_csv(write_temp("poses_bad.csv", "time,tick,robot,kind,x,y,z,yaw,alive\n0,0,fb0,foot-bot,abc,0,0,0,1\n"));
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_poses_csv("/nonexistent/poses.csv"), std::runtime_error);
}

}  // namespace
}  // namespace swarm::orchestrator
