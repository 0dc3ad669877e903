#include "world/physics/ground_physics.hpp"

#include <cmath>

namespace swarm::world {

GroundPhysics::GroundPhysics(const GroundPhysicsParams& params, const FootBotDriveParams& drive,
                             const std::vector<scenario::BoxDef>& boxes)
    : params_(params), drive_(drive), world_(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))) {
  world_->SetContactListener(&contacts_);
  // Top view, no gravity: the floor carries the robots, rolling friction lives in the wheel model.
  for (const auto& box : boxes) {
    b2BodyDef def;
    def.type = b2_staticBody;
    def.position.Set(static_cast<float>(box.position.x()), static_cast<float>(box.position.y()));
    def.angle = static_cast<float>(box.yaw);
    b2Body* body = world_->CreateBody(&def);
    b2PolygonShape shape;
    shape.SetAsBox(static_cast<float>(box.size.x() / 2), static_cast<float>(box.size.y() / 2));
    b2FixtureDef fixture;
    fixture.shape = &shape;
    fixture.friction = static_cast<float>(params_.friction);
    body->CreateFixture(&fixture);
  }
}

GroundPhysics::~GroundPhysics() = default;

void GroundPhysics::ContactCounter::BeginContact(b2Contact* contact) {
  if (contact->GetFixtureA()->GetBody()->GetType() == b2_dynamicBody &&
      contact->GetFixtureB()->GetBody()->GetType() == b2_dynamicBody) {
    ++began;
  }
}

int GroundPhysics::add_foot_bot(double x, double y, double yaw) {
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.position.Set(static_cast<float>(x), static_cast<float>(y));
  def.angle = static_cast<float>(yaw);
  def.bullet = false;
  b2Body* body = world_->CreateBody(&def);
  b2CircleShape shape;
  shape.m_radius = static_cast<float>(params_.foot_bot_radius);
  b2FixtureDef fixture;
  fixture.shape = &shape;
  const double area = M_PI * params_.foot_bot_radius * params_.foot_bot_radius;
  fixture.density = static_cast<float>(params_.foot_bot_mass / area);
  fixture.friction = static_cast<float>(params_.friction);
  fixture.restitution = 0.0f;
  body->CreateFixture(&fixture);
  bodies_.push_back(body);
  FootBotBodyState state;
  state.x = x;
  state.y = y;
  state.yaw = yaw;
  states_.push_back(state);
  return static_cast<int>(states_.size()) - 1;
}

void GroundPhysics::set_wheel_command(int index, const WheelSpeeds& commanded) {
  states_[index].commanded = commanded;
}

void GroundPhysics::step(double dt, int substeps) {
  const double h = dt / substeps;
  contacts_.began = 0;
  for (int s = 0; s < substeps; ++s) {
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      FootBotBodyState& state = states_[i];
      b2Body* body = bodies_[i];
      // Wheels: eq. (10) integrated over the sub-step, then eq. (5) for the chassis. The chassis velocity
      // Box2D ended the last sub-step with (after contacts) is replaced by the wheels' one: wheels do not slip
      // sideways, so the lateral component is the non-holonomic constraint's zero.
      state.wheels = step_wheels(drive_, state.wheels, state.commanded, h);
      const ChassisVelocity chassis = chassis_velocity(drive_, state.wheels);
      const float angle = body->GetAngle();
      body->SetLinearVelocity(b2Vec2(static_cast<float>(chassis.forward * std::cos(angle)),
                                     static_cast<float>(chassis.forward * std::sin(angle))));
      body->SetAngularVelocity(static_cast<float>(chassis.yaw_rate));
    }
    world_->Step(static_cast<float>(h), params_.velocity_iterations, params_.position_iterations);
  }
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const b2Vec2 p = bodies_[i]->GetPosition();
    states_[i].x = p.x;
    states_[i].y = p.y;
    states_[i].yaw = std::remainder(static_cast<double>(bodies_[i]->GetAngle()), 2 * M_PI);
  }
}

}  // namespace swarm::world
