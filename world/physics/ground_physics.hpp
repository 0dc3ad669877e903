#pragma once
// Ground physics: Box2D 2.4 bodies for the foot-bots (dynamic circles) and the arena's boxes and cylinders (static), with
// each foot-bot driven through its wheel dynamics (world/models/foot_bot_drive.hpp) inside every Box2D
// sub-step. The wheels give the chassis velocity of eq. (5); Box2D then resolves contacts, so robots push
// each other and stop at walls instead of passing through.
#include <box2d/box2d.h>

#include <memory>
#include <vector>

#include "scenario/scenario.hpp"
#include "world/models/foot_bot_drive.hpp"

namespace swarm::world {

struct GroundPhysicsParams {
  double foot_bot_radius = 0.085;  // m
  double foot_bot_mass = 0.5;      // kg, 2 m_w + m_r of Table 3.1
  double friction = 0.3;           // body-body and body-wall contact friction
  int velocity_iterations = 8;     // Box2D solver iterations per sub-step
  int position_iterations = 3;
  // A foot-bot with no contact of any kind (its fattened bounds overlap no other body's, not even a wall's) is
  // integrated here exactly as Box2D's island solver would (the same float operations, so the same pose) and
  // kept asleep for Box2D, which then skips it: most robots of a sparse swarm cost a few operations a sub-step
  // instead of an island of their own. false: every robot goes through Box2D's solver (the reference of the
  // tests).
  bool integrate_free_bodies = true;
};

struct FootBotBodyState {
  double x = 0, y = 0, yaw = 0;
  WheelSpeeds wheels;              // current alpha_1', alpha_2'
  WheelSpeeds commanded;           // the motor loop's target
};

class GroundPhysics {
 public:
  GroundPhysics(const GroundPhysicsParams& params, const FootBotDriveParams& drive,
                const std::vector<scenario::BoxDef>& boxes,
                const std::vector<scenario::CylinderDef>& cylinders = {});
  ~GroundPhysics();
  GroundPhysics(const GroundPhysics&) = delete;
  GroundPhysics& operator=(const GroundPhysics&) = delete;

  // Returns the foot-bot's index in this engine.
  int add_foot_bot(double x, double y, double yaw);
  void set_wheel_command(int index, const WheelSpeeds& commanded);

  // Advances dt in `substeps` equal Box2D steps, integrating the wheel dynamics in each.
  void step(double dt, int substeps);

  const FootBotBodyState& foot_bot(int index) const { return states_[index]; }
  std::size_t foot_bot_count() const { return states_.size(); }
  // Contacts between two foot-bots that began during the last step.
  int new_robot_contacts() const { return contacts_.began; }

 private:
  struct ContactCounter : b2ContactListener {
    void BeginContact(b2Contact* contact) override;
    int began = 0;
  };

  // step_wheels and the heading's cos and sin are pure functions, and in a swarm most of their calls repeat
  // earlier ones bit for bit, so their results are reused (they were a third of the physics stage,
  // bench/RESULTS.md). Reuse needs bit-identical inputs, so it returns exactly what a new call would.
  //  - A robot driving at a constant command reaches the wheel loop's fixed point within about a second (50 to
  //    100 sub-steps, after which step_wheels returns its input exactly), and a robot going straight keeps its
  //    heading: each body remembers its last call (SubstepMemo).
  //  - After a command change, every robot that was at the same fixed point goes through the same sequence of
  //    wheel speeds: the calls are shared between robots through a direct-mapped cache keyed by the inputs'
  //    bits (a slot is overwritten on a collision, which costs a recomputation and nothing else).
  struct SubstepMemo {
    bool valid = false;
    WheelSpeeds wheels_in, commanded, wheels_out;  // step_wheels(drive_, wheels_in, commanded, h)
    double h = 0;
    bool heading_valid = false;
    float angle = 0;                              // Box2D's body angle, and its cos and sin as doubles
    double cos_angle = 1, sin_angle = 0;
    bool free = false;                            // integrated here last sub-step (asleep for Box2D)
  };
  // One sub-step of h of a body without contacts at velocity (v, w): b2Island::Solve's integration for it.
  static void integrate_free(b2Body* body, const b2Vec2& velocity, float angular_velocity, float h);

  struct WheelCacheSlot {
    bool used = false;
    WheelSpeeds current, commanded;
    double dt = 0;
    WheelSpeeds result;
  };
  static constexpr std::size_t kWheelCacheSlots = std::size_t{1} << 15;
  WheelSpeeds cached_step_wheels(const WheelSpeeds& current, const WheelSpeeds& commanded, double dt);

  GroundPhysicsParams params_;
  FootBotDriveParams drive_;
  ContactCounter contacts_;  // before world_: it must outlive the b2World that calls it
  std::unique_ptr<b2World> world_;
  std::vector<b2Body*> bodies_;
  std::vector<FootBotBodyState> states_;
  std::vector<SubstepMemo> memos_;  // parallel to bodies_
  std::vector<WheelCacheSlot> wheel_cache_;  // kWheelCacheSlots, allocated on first use
};

}  // namespace swarm::world
