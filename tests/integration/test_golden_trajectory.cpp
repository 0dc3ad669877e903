// Determinism pinned by a golden hash, as Box2D pins its cross-thread determinism: the thesis scenario at its
// own seed, in lockstep, real processes over Fast DDS; the FNV-1a 64 hash of every byte of its poses.csv must
// be the one recorded in tests/integration/golden/thesis_lockstep_poses.txt. Any change to the models, the
// controllers, the lockstep barrier or the pose log's format changes it.
//
// When the change is intended, regenerate the recorded hash (from the repository root, after building):
//
//   SWARM_UPDATE_GOLDEN=1 build/tests/test_golden_trajectory
//
// and commit the file with the change that moved it.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "swarm_cli.hpp"

namespace swarm::testing {
namespace {

// FNV-1a, 64 bits (Fowler, Noll, Vo): small, with no dependency, and enough to tell two trajectories apart.
std::uint64_t fnv1a_64(const std::string& bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ull;  // offset basis
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ull;  // FNV prime
  }
  return hash;
}

std::string hex(std::uint64_t v) {
  char buffer[19];
  std::snprintf(buffer, sizeof(buffer), "0x%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

const std::string kGoldenFile = "tests/integration/golden/thesis_lockstep_poses.txt";

// The golden file: '#' comment lines, then "fnv1a64 0x..." and "bytes N".
struct Golden {
  std::string hash;
  std::string bytes;
};

Golden read_golden(const std::string& path) {
  std::istringstream in(read_file(path));
  Golden g;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string key, value;
    fields >> key >> value;
    if (key == "fnv1a64") g.hash = value;
    if (key == "bytes") g.bytes = value;
  }
  return g;
}

void write_golden(const std::string& path, const std::string& hash, std::size_t bytes) {
  std::ofstream out(path);
  out << "# The thesis scenario's lockstep trajectories, pinned: the FNV-1a 64 hash and size of poses.csv from\n"
         "#   build/bin/swarm run experiments/thesis.argos --seed 124 --mode lockstep\n"
         "# (60 s at 10 ticks/s, every tick logged). Checked by tests/integration/test_golden_trajectory.cpp.\n"
         "# After an intended change of the trajectories, regenerate it from the repository root with\n"
         "#   SWARM_UPDATE_GOLDEN=1 build/tests/test_golden_trajectory\n"
         "# and commit it with that change.\n"
      << "fnv1a64 " << hash << "\n"
      << "bytes " << bytes << "\n";
}

TEST(GoldenTrajectory, Fnv1a64OfKnownInputs) {
  // The published FNV-1a 64 test vectors.
  EXPECT_EQ(fnv1a_64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a_64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a_64("foobar"), 0x85944171f73967e8ull);
}

TEST(GoldenTrajectory, ThesisLockstepPosesMatchTheRecordedHash) {
  const std::string out = fresh_dir("golden");
  const auto shm_before = shm_files();
  const CliResult r = run_swarm({"run", source("experiments/thesis.argos"), "--out", out, "--seed", "124", "--mode",
                                 "lockstep", "--quiet", "--domain", std::to_string(test_domain(21))},
                                out + "/swarm.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const auto& f : stale_shm(shm_before, process_pids(read_file(out + "/summary.json")))) {
    ADD_FAILURE() << "stale /dev/shm/" << f;
  }
  const std::string poses = read_file(out + "/poses.csv");
  ASSERT_GT(poses.size(), 1000u);
  const auto summary = nlohmann::json::parse(read_file(out + "/summary.json"));
  // A missed command at the barrier would make this some other run than the seed's; fail on that, not on a hash.
  ASSERT_EQ(summary["messages"]["missed_commands"], 0) << "the run was not its seed's deterministic run";
  ASSERT_EQ(summary["ticks"], 600);

  const std::string hash = hex(fnv1a_64(poses));
  const std::string path = source(kGoldenFile);
  if (std::getenv("SWARM_UPDATE_GOLDEN") != nullptr) {
    write_golden(path, hash, poses.size());
    std::cout << "wrote " << path << ": " << hash << ", " << poses.size() << " bytes\n";
  }
  const Golden golden = read_golden(path);
  ASSERT_FALSE(golden.hash.empty()) << path << " has no fnv1a64 line";
  EXPECT_EQ(golden.bytes, std::to_string(poses.size())) << "poses.csv changed size (" << out << "/poses.csv)";
  EXPECT_EQ(golden.hash, hash) << "the thesis scenario's lockstep trajectories changed (" << out
                               << "/poses.csv). If the change is intended, regenerate the hash with\n"
                               << "  SWARM_UPDATE_GOLDEN=1 " << SWARM_BIN_DIR << "/../tests/test_golden_trajectory";
}

}  // namespace
}  // namespace swarm::testing
