#pragma once
// The lines `swarm run` ends a failed start-up with (before tick 0 is answered by every agent): a process of the
// run that exited, or the launch deadline with the robots that never connected. Pure, for run.cpp and its tests.
#include <swarm_msgs/swarm_msgs.h>

#include <string>
#include <vector>

#include "orchestrator/process.hpp"

namespace swarm::orchestrator {

// The last non-blank line of a log, trimmed, cut to 300 characters; "" if there is none or no file.
std::string last_log_line(const std::string& path);

// "exited with code 3", "was killed by signal 9 (Killed)".
std::string describe_exit(const ChildExit& exit);

// ids, all of them up to 20, else the first 20 and "and N more".
std::string name_robots(const std::vector<std::string>& ids);

// A process of the run (`name`: "world", "discovery" or a robot id) exited before the run started.
std::string exit_before_start(const std::string& name, const ChildExit& exit, const std::string& log_path);

// The launch deadline passed. robots: the scenario's, in order; startup: the world's latest start-up status
// (tick 0, not finished, robot_status[].alive = connected), or nullptr if none arrived.
std::string launch_deadline_message(double timeout, const std::vector<std::string>& robots,
                                    const swarm_msgs::msg::WorldStatus* startup, const std::string& out_dir);

}  // namespace swarm::orchestrator
