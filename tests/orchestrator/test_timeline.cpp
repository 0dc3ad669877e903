// Formation metrics over time and convergence, on hand-made trajectories whose answers are known in advance.
#include "orchestrator/timeline.hpp"

#include "robot_agent/control_interface/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

namespace swarm::orchestrator {
namespace {

// 10 logged ticks per second, tick k at time k / 10, for `seconds` seconds.
struct Pose {
  double x = 0, y = 0, z = 0;
  bool alive = true;
};
using PoseAt = std::function<Pose(std::size_t robot, double t)>;

Trajectories make_trajectories(const std::vector<std::string>& ids, const std::string& kind, double seconds,
                               const PoseAt& pose_at) {
  Trajectories t;
  const auto ticks = static_cast<std::uint32_t>(std::lround(seconds * 10));
  for (std::uint32_t k = 0; k <= ticks; ++k) {
    const double time = k / 10.0;
    t.ticks.push_back(k);
    t.times.push_back(time);
    for (std::size_t r = 0; r < ids.size(); ++r) {
      const Pose p = pose_at(r, time);
      PoseRow row;
      row.time = time;
      row.tick = k;
      row.robot = ids[r];
      row.kind = kind;
      row.x = p.x;
      row.y = p.y;
      row.z = p.z;
      row.alive = p.alive;
      t.by_robot[ids[r]].push_back(row);
    }
  }
  return t;
}

FormationSpec line_spec() {
  FormationSpec spec;
  spec.group = "sdl";
  spec.controller = "spring_damper_line";
  spec.kind = FormationKind::Line;
  spec.robots = {"fb0", "fb1", "fb2", "fb3"};
  spec.d0 = 1.0;
  return spec;
}

// Four robots on the x axis with equal spacing `spacing(t)`, offset in y by +a, -a, -a, +a (the offsets are
// symmetric about x = 1.5 s, so the best-fit line stays the x axis and the RMS distance to it is exactly a).
Trajectories line_run(const std::function<double(double)>& spacing, const std::function<double(double)>& offset,
                      double seconds = 10) {
  return make_trajectories({"fb0", "fb1", "fb2", "fb3"}, "foot-bot", seconds, [&](std::size_t r, double t) {
    const double sign = (r == 0 || r == 3) ? 1.0 : -1.0;
    return Pose{static_cast<double>(r) * spacing(t), sign * offset(t), 0, true};
  });
}

TimelineOptions every_tick() {
  TimelineOptions options;
  options.sample_interval = 0;
  return options;
}

TEST(Timeline, LineMetricsPerSample) {
  const Trajectories t = line_run([](double time) { return 1.0 + 0.1 * time; }, [](double) { return 0.02; }, 2);
  const Timeline timeline = compute_timeline({line_spec()}, t, every_tick());
  ASSERT_EQ(timeline.groups.size(), 1u);
  const GroupTimeline& g = timeline.groups[0];
  ASSERT_EQ(g.times.size(), 21u);
  EXPECT_DOUBLE_EQ(g.times[10], 1.0);
  EXPECT_EQ(g.ticks[10], 10u);
  EXPECT_NEAR(g.series.at("max_spacing_error")[10], 0.1, 1e-12);  // spacing 1.1
  EXPECT_NEAR(g.series.at("mean_spacing")[20], 1.2, 1e-12);
  EXPECT_NEAR(g.series.at("rms_distance")[5], 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(g.series.at("robots")[0], 4.0);
  EXPECT_EQ(g.band, (std::map<std::string, double>{{"rms_distance", 0.05}, {"max_spacing_error", 0.10}}));
}

TEST(Timeline, SamplesEveryIntervalPlusTheLastLoggedTick) {
  const Trajectories t = line_run([](double) { return 1.0; }, [](double) { return 0.0; }, 2.3);
  TimelineOptions options;
  options.sample_interval = 0.5;
  const GroupTimeline g = compute_timeline({line_spec()}, t, options).groups[0];
  EXPECT_EQ(g.ticks, (std::vector<std::uint32_t>{0, 5, 10, 15, 20, 23}));
}

TEST(Convergence, LineConvergesWhenBothSpacingAndRmsAreInBand) {
  // Spacing error 0.455 - 0.1 t until it floors at 0.02: 0.105 at t = 3.5, 0.095 at t = 3.6, so the spacing
  // enters its 10% band at 3.6 s. RMS 0.1505 - 0.02 t until it floors at 0.01: 0.0505 at 5.0, 0.0485 at 5.1,
  // so the line as a whole converges at 5.1 s. The spacing error only decreases: overshoot = its value at entry.
  const Trajectories t = line_run([](double time) { return 1.0 + std::max(0.02, 0.455 - 0.1 * time); },
                                  [](double time) { return std::max(0.01, 0.1505 - 0.02 * time); });
  const GroupTimeline g = compute_timeline({line_spec()}, t, every_tick()).groups[0];
  const Convergence c = convergence(g);
  ASSERT_TRUE(c.time.has_value());
  EXPECT_DOUBLE_EQ(*c.time, 5.1);
  ASSERT_TRUE(c.band_entry_time.has_value());
  EXPECT_DOUBLE_EQ(*c.band_entry_time, 3.6);
  ASSERT_TRUE(c.overshoot.has_value());
  EXPECT_NEAR(*c.overshoot, 0.095, 1e-9);
  EXPECT_NEAR(*c.rebound, 0.0, 1e-12);  // never swings back
}

TEST(Convergence, LineThatLeavesTheBandAtTheEndNeverConverges) {
  // In band from 2 s; from 9.5 s every spacing is 1.2 (20% off): the last samples are out of band.
  const Trajectories t = line_run([](double time) { return time < 2 ? 1.5 : (time < 9.45 ? 1.02 : 1.2); },
                                  [](double) { return 0.0; });
  const Convergence c = convergence(compute_timeline({line_spec()}, t, every_tick()).groups[0]);
  EXPECT_FALSE(c.time.has_value());
  ASSERT_TRUE(c.band_entry_time.has_value());
  EXPECT_DOUBLE_EQ(*c.band_entry_time, 2.0);
  EXPECT_NEAR(*c.overshoot, 0.2, 1e-9);
  EXPECT_NEAR(*c.rebound, 0.18, 1e-9);  // from 0.02 back up to 0.2
}

TEST(Convergence, LineThatNeverReachesTheBand) {
  const Trajectories t = line_run([](double) { return 1.3; }, [](double) { return 0.0; });
  const Convergence c = convergence(compute_timeline({line_spec()}, t, every_tick()).groups[0]);
  EXPECT_FALSE(c.time.has_value());
  EXPECT_FALSE(c.band_entry_time.has_value());
  EXPECT_FALSE(c.overshoot.has_value());
  EXPECT_FALSE(c.rebound.has_value());
}

TEST(Convergence, OvershootIsTheWorstSwingAfterFirstEnteringTheBand) {
  // Spacing error 0.3 until 2 s, 0.05 (in band) until 3 s, swings to 0.15 (spacing 0.85, under d0) until
  // 3.5 s, then settles at 0.02. Band entry 2.0 s, overshoot 0.15, converged (for good) at 3.5 s.
  const Trajectories t = line_run(
      [](double time) {
        if (time < 1.95) return 1.3;
        if (time < 2.95) return 1.05;
        if (time < 3.45) return 0.85;
        return 1.02;
      },
      [](double) { return 0.0; });
  const Convergence c = convergence(compute_timeline({line_spec()}, t, every_tick()).groups[0]);
  ASSERT_TRUE(c.time.has_value());
  EXPECT_DOUBLE_EQ(*c.time, 3.5);
  EXPECT_DOUBLE_EQ(*c.band_entry_time, 2.0);
  EXPECT_NEAR(*c.overshoot, 0.15, 1e-9);
  EXPECT_NEAR(*c.rebound, 0.10, 1e-9);  // from 0.05 up to 0.15
}

TEST(Convergence, DeadRobotsLeaveTooFewForAFormation) {
  // Two robots in a perfect line; one is dead for the last second: those samples have no value, out of band.
  FormationSpec spec = line_spec();
  spec.robots = {"fb0", "fb1"};
  const Trajectories t = make_trajectories({"fb0", "fb1"}, "foot-bot", 5, [](std::size_t r, double time) {
    return Pose{static_cast<double>(r), 0, 0, !(r == 1 && time > 3.95)};
  });
  const GroupTimeline g = compute_timeline({spec}, t, every_tick()).groups[0];
  EXPECT_TRUE(std::isnan(g.series.at("max_spacing_error").back()));
  EXPECT_DOUBLE_EQ(g.series.at("robots").back(), 1.0);
  EXPECT_FALSE(convergence(g).time.has_value());
}

FormationSpec circle_spec() {
  FormationSpec spec;
  spec.group = "ebc";
  spec.controller = "eye_bot_circle";
  spec.kind = FormationKind::Circle;
  spec.robots = {"eb0", "eb1", "eb2", "eb3"};
  spec.center = {0, 0};
  spec.radius = 1.5;
  spec.altitude = 3.0;
  return spec;
}

TEST(Convergence, CircleNeedsAltitudeRadiusAndEvenGaps) {
  // Altitude 0.5 t + 0.025 up to 3: error 0.125 at 5.7 s, 0.075 at 5.8 s. Radius 1.5 from the start. eb3 sits
  // 20 degrees off its even slot until 7 s (gap error 20 deg), so the circle converges at 7.0 s.
  const Trajectories t = make_trajectories({"eb0", "eb1", "eb2", "eb3"}, "eye-bot", 10, [](std::size_t r, double time) {
    const double deg = 90.0 * static_cast<double>(r) + (r == 3 && time < 6.95 ? 20.0 : 0.0);
    const double a = deg * M_PI / 180;
    return Pose{1.5 * std::cos(a), 1.5 * std::sin(a), std::min(3.0, 0.5 * time + 0.025), true};
  });
  const GroupTimeline g = compute_timeline({circle_spec()}, t, every_tick()).groups[0];
  EXPECT_EQ(g.band, (std::map<std::string, double>{{"radius_error", 0.05},
                                                   {"radius_spread", 0.05},
                                                   {"max_gap_error_deg", 10.0},
                                                   {"max_altitude_error", 0.1}}));
  EXPECT_NEAR(g.series.at("max_gap_error_deg")[0], 20.0, 1e-9);
  EXPECT_NEAR(g.series.at("max_altitude_error")[57], 0.125, 1e-9);
  EXPECT_NEAR(g.series.at("radius_error")[0], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(*convergence(g).time, 7.0);
  EXPECT_FALSE(convergence(g).overshoot.has_value());  // lines only

  // Without the gap fault it is the altitude that decides: 5.8 s.
  const Trajectories even = make_trajectories({"eb0", "eb1", "eb2", "eb3"}, "eye-bot", 10, [](std::size_t r, double time) {
    const double a = M_PI / 2 * static_cast<double>(r);
    return Pose{1.5 * std::cos(a), 1.5 * std::sin(a), std::min(3.0, 0.5 * time + 0.025), true};
  });
  EXPECT_DOUBLE_EQ(*convergence(compute_timeline({circle_spec()}, even, every_tick()).groups[0]).time, 5.8);
}

TEST(Convergence, EvenCircleAtTheWrongRadiusHasNotConverged) {
  // The eye-bots' start: a perfect square 0.5 m from the centre, at altitude. Spread and gaps are perfect, the
  // radius is a third of the target's.
  const Trajectories t = make_trajectories({"eb0", "eb1", "eb2", "eb3"}, "eye-bot", 3, [](std::size_t r, double) {
    const double a = M_PI / 2 * static_cast<double>(r);
    return Pose{0.5 * std::cos(a), 0.5 * std::sin(a), 3.0, true};
  });
  const GroupTimeline g = compute_timeline({circle_spec()}, t, every_tick()).groups[0];
  EXPECT_NEAR(g.series.at("radius_error")[0], 2.0 / 3.0, 1e-12);
  EXPECT_FALSE(convergence(g).time.has_value());
}

TEST(Timeline, FootBotCircleHasNoAltitudeCriterion) {
  FormationSpec spec = circle_spec();
  spec.controller = "spring_damper_circle";
  spec.altitude.reset();
  const Trajectories t = make_trajectories({"eb0", "eb1", "eb2", "eb3"}, "foot-bot", 1, [](std::size_t r, double) {
    const double a = M_PI / 2 * static_cast<double>(r);
    return Pose{1.5 * std::cos(a), 1.5 * std::sin(a), 0, true};
  });
  const GroupTimeline g = compute_timeline({spec}, t, every_tick()).groups[0];
  EXPECT_EQ(g.band.count("max_altitude_error"), 0u);
  EXPECT_EQ(g.series.count("max_altitude_error"), 0u);
  EXPECT_DOUBLE_EQ(*convergence(g).time, 0.0);  // in band from the first sample
}

TEST(Convergence, LatticeLinkError) {
  // A triangle of side 1 + 0.3 - 0.1 t shrinking to d0 = 1 by 3 s: link error 0.3 - 0.1 t, < 10% after 2 s.
  // At 2.0 s it is exactly 0.1 in exact arithmetic; sample 2.1 is the first clearly in band. Before 1 s the
  // sides are longer than 1.2 d0: no links at all.
  FormationSpec spec;
  spec.group = "lat";
  spec.kind = FormationKind::Lattice;
  spec.robots = {"a", "b", "c"};
  spec.d0 = 1;
  const Trajectories t = make_trajectories({"a", "b", "c"}, "foot-bot", 5, [](std::size_t r, double time) {
    const double side = 1 + std::max(0.0, 0.3 - 0.1 * time);
    const double a = 2 * M_PI / 3 * static_cast<double>(r);
    const double radius = side / std::sqrt(3.0);
    return Pose{radius * std::cos(a), radius * std::sin(a), 0, true};
  });
  const GroupTimeline g = compute_timeline({spec}, t, every_tick()).groups[0];
  EXPECT_DOUBLE_EQ(g.series.at("links")[5], 0.0);
  EXPECT_DOUBLE_EQ(g.series.at("link_error")[5], 1.0);
  EXPECT_DOUBLE_EQ(g.series.at("well_linked_fraction")[5], 0.0);
  EXPECT_NEAR(g.series.at("link_error")[15], 0.15, 1e-9);
  EXPECT_DOUBLE_EQ(g.series.at("links")[15], 3.0);
  EXPECT_DOUBLE_EQ(g.series.at("well_linked_fraction")[15], 1.0);
  EXPECT_DOUBLE_EQ(g.series.at("loose_fraction")[15], 0.0);
  EXPECT_EQ(g.band, (std::map<std::string, double>{{"link_error", 0.10}, {"loose_fraction", 0.05}}));
  const double converged = *convergence(g).time;
  EXPECT_GE(converged, 2.0);
  EXPECT_LE(converged, 2.1);
}

TEST(Convergence, LatticeNeedsEveryRobotLinked) {
  // Two perfect pairs (link error 0) are no lattice: every robot has one link. From 3 s the four robots form a
  // rhombus of two unit equilateral triangles: five links, every robot with two or three.
  FormationSpec spec;
  spec.group = "lat";
  spec.kind = FormationKind::Lattice;
  spec.robots = {"a", "b", "c", "d"};
  const Trajectories t = make_trajectories({"a", "b", "c", "d"}, "foot-bot", 5, [](std::size_t r, double time) {
    if (time < 2.95) {
      const Pose pairs[] = {{0, 0, 0, true}, {1, 0, 0, true}, {5, 0, 0, true}, {6, 0, 0, true}};
      return pairs[r];
    }
    const double h = std::sqrt(3.0) / 2;
    const Pose rhombus[] = {{0, 0, 0, true}, {1, 0, 0, true}, {0.5, h, 0, true}, {1.5, h, 0, true}};
    return rhombus[r];
  });
  const GroupTimeline g = compute_timeline({spec}, t, every_tick()).groups[0];
  EXPECT_DOUBLE_EQ(g.series.at("link_error")[0], 0.0);
  EXPECT_DOUBLE_EQ(g.series.at("loose_fraction")[0], 1.0);
  EXPECT_DOUBLE_EQ(g.series.at("links")[40], 5.0);
  EXPECT_DOUBLE_EQ(g.series.at("loose_fraction")[40], 0.0);
  EXPECT_DOUBLE_EQ(*convergence(g).time, 3.0);
}

TEST(Convergence, LeaderFollowersFormUpAndComeAlong) {
  // Leader fb0 and three followers. Until 2 s the followers sit 2 m away as a unit triangle of their own
  // (detached, their links perfect); from 2 s on the four form a unit rhombus that drives along +x at 0.1 m/s.
  FormationSpec spec;
  spec.group = "lead";
  spec.kind = FormationKind::Leader;
  spec.robots = {"fb0", "fb1", "fb2", "fb3"};
  spec.leader = "fb0";
  const double h = std::sqrt(3.0) / 2;
  const Trajectories t = make_trajectories(spec.robots, "foot-bot", 5, [h](std::size_t r, double time) {
    if (time < 1.95) {
      const Pose apart[] = {{0, 0, 0, true}, {3, 0, 0, true}, {4, 0, 0, true}, {3.5, h, 0, true}};
      return apart[r];
    }
    const Pose rhombus[] = {{0, 0, 0, true}, {1, 0, 0, true}, {0.5, h, 0, true}, {1.5, h, 0, true}};
    Pose p = rhombus[r];
    p.x += 0.1 * time;
    return p;
  });
  const GroupTimeline g = compute_timeline({spec}, t, every_tick()).groups[0];
  EXPECT_EQ(g.band, (std::map<std::string, double>{{"max_link_error", 0.10}, {"detached_fraction", 0.05}}));
  EXPECT_NEAR(g.series.at("max_link_error")[0], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.series.at("detached_fraction")[0], 1.0);
  EXPECT_NEAR(g.series.at("max_link_error")[30], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.series.at("detached_fraction")[30], 0.0);
  EXPECT_DOUBLE_EQ(*convergence(g).time, 2.0);
  // A dead leader cuts every follower off.
  const Trajectories headless = make_trajectories({"fb0", "fb1", "fb2"}, "foot-bot", 1, [](std::size_t r, double) {
    return Pose{static_cast<double>(r), 0, 0, r != 0};
  });
  spec.robots = {"fb0", "fb1", "fb2"};
  const GroupTimeline dead = compute_timeline({spec}, headless, every_tick()).groups[0];
  EXPECT_DOUBLE_EQ(dead.series.at("detached_fraction")[5], 1.0);
  EXPECT_FALSE(convergence(dead).time.has_value());
}

TEST(Timeline, CollisionsCountNewContactsOnly) {
  // fb0 still at the origin; fb1 approaches along x. Centre distance d(t) per tick k:
  //   k 0-9: 1.0 (apart); 10-14: 0.16 (contact 1); 15-19: alternating 0.165 / 0.175 (inside the 0.01 m
  //   release margin: still the same contact); 20-24: 0.5 (apart); 25-29: 0.15 (contact 2); 30: fb1 dead.
  const Trajectories t = make_trajectories({"fb0", "fb1"}, "foot-bot", 3, [](std::size_t r, double time) {
    if (r == 0) return Pose{0, 0, 0, true};
    const long k = std::lround(time * 10);
    double d = 1.0;
    if (k >= 10 && k < 15) d = 0.16;
    if (k >= 15 && k < 20) d = k % 2 ? 0.175 : 0.165;
    if (k >= 20 && k < 25) d = 0.5;
    if (k >= 25) d = 0.15;
    return Pose{d, 0, 0, k < 30};
  });
  const Timeline timeline = compute_timeline({}, t, every_tick());
  ASSERT_TRUE(timeline.contacts.has_value());
  const ContactTimeline& c = *timeline.contacts;
  EXPECT_EQ(c.total_collisions, 2u);
  EXPECT_EQ(c.max_simultaneous, 1u);
  EXPECT_DOUBLE_EQ(c.collisions[9], 0.0);
  EXPECT_DOUBLE_EQ(c.collisions[10], 1.0);
  EXPECT_DOUBLE_EQ(c.contacts[17], 1.0);
  EXPECT_DOUBLE_EQ(c.collisions[19], 1.0);
  EXPECT_DOUBLE_EQ(c.contacts[22], 0.0);
  EXPECT_DOUBLE_EQ(c.collisions[25], 2.0);
  EXPECT_DOUBLE_EQ(c.contacts[30], 0.0);  // a dead robot touches nothing
}

TEST(Timeline, ContactsBetweenSamplesAreNotMissed) {
  // A touch lasting one logged tick (0.3 s), between 0.5 s samples.
  const Trajectories t = make_trajectories({"fb0", "fb1"}, "foot-bot", 1, [](std::size_t r, double time) {
    return Pose{r == 0 ? 0.0 : (std::lround(time * 10) == 3 ? 0.1 : 1.0), 0, 0, true};
  });
  TimelineOptions options;
  options.sample_interval = 0.5;
  const ContactTimeline c = *compute_timeline({}, t, options).contacts;
  EXPECT_EQ(c.ticks, (std::vector<std::uint32_t>{0, 5, 10}));
  EXPECT_EQ(c.collisions, (std::vector<double>{0, 1, 1}));
  EXPECT_EQ(c.contacts, (std::vector<double>{0, 0, 0}));
}

TEST(Timeline, EyeBotsNeverCollideAsFootBots) {
  const Trajectories t = make_trajectories({"eb0", "eb1"}, "eye-bot", 1, [](std::size_t, double) {
    return Pose{0, 0, 3, true};
  });
  EXPECT_FALSE(compute_timeline({}, t).contacts.has_value());
}

TEST(MetricsCsv, LongFormatRows) {
  const Trajectories t = line_run([](double) { return 1.1; }, [](double) { return 0.0; }, 0.1);
  const Timeline timeline = compute_timeline({line_spec()}, t, every_tick());
  const auto path = (std::filesystem::temp_directory_path() / "swarm_test_metrics.csv").string();
  write_metrics_csv(timeline, path);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "time,tick,group,metric,value\n"
            "0,0,sdl,robots,4\n"
            "0,0,sdl,rms_distance,0\n"
            "0,0,sdl,max_spacing_error,0.1\n"
            "0,0,sdl,mean_spacing,1.1\n"
            "0.1,1,sdl,robots,4\n"
            "0.1,1,sdl,rms_distance,0\n"
            "0.1,1,sdl,max_spacing_error,0.1\n"
            "0.1,1,sdl,mean_spacing,1.1\n"
            "0,0,foot-bots,contacts,0\n"
            "0,0,foot-bots,collisions,0\n"
            "0.1,1,foot-bots,contacts,0\n"
            "0.1,1,foot-bots,collisions,0\n");
}

TEST(FormationSpecs, FromTheThesisScenario) {
  const scenario::Scenario s = scenario::load_scenario(std::string(SWARM_SOURCE_DIR) + "/experiments/thesis.argos");
  const std::vector<FormationSpec> specs = formation_specs(s);
  ASSERT_EQ(specs.size(), 2u);
  EXPECT_EQ(specs[0].group, "sdl");
  EXPECT_EQ(specs[0].kind, FormationKind::Line);
  EXPECT_DOUBLE_EQ(specs[0].d0, 1.0);
  EXPECT_EQ(specs[0].robots, (std::vector<std::string>{"fb0", "fb1", "fb2", "fb3"}));
  EXPECT_EQ(specs[1].group, "ebc");
  EXPECT_EQ(specs[1].kind, FormationKind::Circle);
  EXPECT_DOUBLE_EQ(specs[1].radius, 1.5);
  ASSERT_TRUE(specs[1].altitude.has_value());
  EXPECT_DOUBLE_EQ(*specs[1].altitude, 3.0);
  EXPECT_EQ(specs[1].robots, (std::vector<std::string>{"eb0", "eb1", "eb2", "eb3"}));
}

TEST(FormationSpecs, LeaderFollowingNamesItsLeader) {
  const scenario::Scenario s =
      scenario::load_scenario(std::string(SWARM_SOURCE_DIR) + "/experiments/leader_following.argos");
  const std::vector<FormationSpec> specs = formation_specs(s);
  ASSERT_EQ(specs.size(), 1u);
  EXPECT_EQ(specs[0].kind, FormationKind::Leader);
  EXPECT_EQ(specs[0].leader, "fb0");
  EXPECT_EQ(specs[0].robots.size(), 7u);
  EXPECT_DOUBLE_EQ(specs[0].d0, 1.0);
  EXPECT_STREQ(to_string(specs[0].kind), "leader");
}

// experiments/ holds every mesh behaviour with both of Table 3.1's parameter sets: the same scenario, groups and
// robots, k 7 / c 1 in X.argos and k 15 / c 1.5 in X_k15.argos.
TEST(FormationSpecs, BothTable31SetsForEveryMeshBehaviour) {
  for (const std::string name : {"thesis", "lattice19", "circle12", "leader_following"}) {
    const std::string dir = std::string(SWARM_SOURCE_DIR) + "/experiments/";
    const scenario::Scenario set1 = scenario::load_scenario(dir + name + ".argos");
    const scenario::Scenario set2 = scenario::load_scenario(dir + name + "_k15.argos");
    const std::vector<FormationSpec> specs1 = formation_specs(set1), specs2 = formation_specs(set2);
    ASSERT_EQ(specs1.size(), specs2.size()) << name;
    ASSERT_FALSE(specs1.empty()) << name;
    for (std::size_t i = 0; i < specs1.size(); ++i) {
      EXPECT_EQ(specs1[i].kind, specs2[i].kind) << name;
      EXPECT_EQ(specs1[i].robots, specs2[i].robots) << name;
    }
    ASSERT_EQ(set1.controllers.size(), set2.controllers.size()) << name;
    EXPECT_EQ(set1.experiment.random_seed, set2.experiment.random_seed) << name;
    const auto& def1 = set1.controllers[0];
    const auto& def2 = set2.controllers[0];
    const auto* info = agent::find_controller(def1.name);
    ASSERT_NE(info, nullptr) << def1.name;
    const auto p1 = agent::resolve_params(*info, def1.params), p2 = agent::resolve_params(*info, def2.params);
    EXPECT_DOUBLE_EQ(p1.at("k"), 7) << name;
    EXPECT_DOUBLE_EQ(p1.at("c"), 1) << name;
    EXPECT_DOUBLE_EQ(p2.at("k"), 15) << name;
    EXPECT_DOUBLE_EQ(p2.at("c"), 1.5) << name;
    EXPECT_DOUBLE_EQ(p1.at("lambda"), 4) << name;
    EXPECT_DOUBLE_EQ(p2.at("lambda"), 4) << name;
  }
}
}  // namespace
}  // namespace swarm::orchestrator
