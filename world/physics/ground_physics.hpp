#pragma once
// Ground physics: Box2D 2.4 bodies for the foot-bots (dynamic circles) and the arena's boxes (static), with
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
};

struct FootBotBodyState {
  double x = 0, y = 0, yaw = 0;
  WheelSpeeds wheels;              // current alpha_1', alpha_2'
  WheelSpeeds commanded;           // the motor loop's target
};

class GroundPhysics {
 public:
  GroundPhysics(const GroundPhysicsParams& params, const FootBotDriveParams& drive,
                const std::vector<scenario::BoxDef>& boxes);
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

  GroundPhysicsParams params_;
  FootBotDriveParams drive_;
  ContactCounter contacts_;  // before world_: it must outlive the b2World that calls it
  std::unique_ptr<b2World> world_;
  std::vector<b2Body*> bodies_;
  std::vector<FootBotBodyState> states_;
};

}  // namespace swarm::world
