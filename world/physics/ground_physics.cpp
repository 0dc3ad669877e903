#include "world/physics/ground_physics.hpp"

#include <box2d/b2_timer.h>

#include <cmath>
#include <cstring>

namespace swarm::world {
namespace {

// Bit-for-bit equality (== would take -0 for +0), the condition for reusing a pure function's result.
template <typename T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

bool same_bits(const WheelSpeeds& a, const WheelSpeeds& b) {
  return same_bits(a.left, b.left) && same_bits(a.right, b.right);
}

std::uint64_t bits_of(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

// splitmix64's finaliser, to spread the inputs' bits over the cache slots.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

WheelSpeeds GroundPhysics::cached_step_wheels(const WheelSpeeds& current, const WheelSpeeds& commanded,
                                              double dt) {
  if (wheel_cache_.empty()) wheel_cache_.resize(kWheelCacheSlots);
  std::uint64_t key = mix(bits_of(current.left));
  key = mix(key ^ bits_of(current.right));
  key = mix(key ^ bits_of(commanded.left));
  key = mix(key ^ bits_of(commanded.right));
  key = mix(key ^ bits_of(dt));
  WheelCacheSlot& slot = wheel_cache_[key & (kWheelCacheSlots - 1)];
  if (slot.used && same_bits(slot.current, current) && same_bits(slot.commanded, commanded) &&
      same_bits(slot.dt, dt)) {
    return slot.result;
  }
  slot.used = true;
  slot.current = current;
  slot.commanded = commanded;
  slot.dt = dt;
  slot.result = step_wheels(drive_, current, commanded, dt);
  return slot.result;
}

GroundPhysics::GroundPhysics(const GroundPhysicsParams& params, const FootBotDriveParams& drive,
                             const std::vector<scenario::BoxDef>& boxes,
                             const std::vector<scenario::CylinderDef>& cylinders)
    : params_(params), drive_(drive), world_(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))) {
  world_->SetContactListener(&contacts_);
  // No forces are ever applied (the wheels set velocities), so there is nothing to clear after a step. And no
  // continuous collision: Box2D 2.4 sweeps only dynamic bodies against static ones (and bullets), for bodies
  // fast enough to pass through a wall within a sub-step; a foot-bot moves at most 0.32 m/s x 10 ms = 3.2 mm
  // per sub-step of the default 10, against its 85 mm radius, so the contact solver alone always stops it.
  // Together they were a tenth of the physics stage at 10,000 robots (bench/RESULTS.md); the state hash of
  // the benchmark is unchanged.
  world_->SetAutoClearForces(false);
  world_->SetContinuousPhysics(false);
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
  for (const auto& cylinder : cylinders) {
    b2BodyDef def;
    def.type = b2_staticBody;
    def.position.Set(static_cast<float>(cylinder.position.x()), static_cast<float>(cylinder.position.y()));
    b2Body* body = world_->CreateBody(&def);
    b2CircleShape shape;
    shape.m_radius = static_cast<float>(cylinder.radius);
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
  memos_.emplace_back();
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
      SubstepMemo& memo = memos_[i];
      b2Body* body = bodies_[i];
      // Wheels: eq. (10) integrated over the sub-step, then eq. (5) for the chassis. The chassis velocity
      // Box2D ended the last sub-step with (after contacts) is replaced by the wheels' one: wheels do not slip
      // sideways, so the lateral component is the non-holonomic constraint's zero.
      if (!(memo.valid && same_bits(memo.wheels_in, state.wheels) && same_bits(memo.commanded, state.commanded) &&
            same_bits(memo.h, h))) {
        memo.valid = true;
        memo.wheels_in = state.wheels;
        memo.commanded = state.commanded;
        memo.h = h;
        memo.wheels_out = cached_step_wheels(state.wheels, state.commanded, h);
      }
      state.wheels = memo.wheels_out;
      const ChassisVelocity chassis = chassis_velocity(drive_, state.wheels);
      const float angle = body->GetAngle();
      if (!(memo.heading_valid && same_bits(memo.angle, angle))) {
        memo.heading_valid = true;
        memo.angle = angle;
        memo.cos_angle = std::cos(angle);
        memo.sin_angle = std::sin(angle);
      }
      const b2Vec2 velocity(static_cast<float>(chassis.forward * memo.cos_angle),
                            static_cast<float>(chassis.forward * memo.sin_angle));
      const auto angular_velocity = static_cast<float>(chassis.yaw_rate);
      if (params_.integrate_free_bodies && body->GetContactList() == nullptr) {
        // Nothing within Box2D's contact margin (0.1 m around each body, while a foot-bot moves 3.2 mm a
        // sub-step at most): nothing to collide with before a contact appears, which sends it back to Box2D.
        if (body->IsAwake()) body->SetAwake(false);
        memo.free = true;
        integrate_free(body, velocity, angular_velocity, static_cast<float>(h));
        continue;
      }
      if (memo.free) {
        body->SetAwake(true);  // asleep only because it was free; at rest it falls asleep as Box2D decides
        memo.free = false;
      }
      body->SetLinearVelocity(velocity);
      body->SetAngularVelocity(angular_velocity);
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

void GroundPhysics::integrate_free(b2Body* body, const b2Vec2& velocity, float angular_velocity, float h) {
  // b2Island::Solve for a lone dynamic body, float for float: no gravity, force or damping change the velocity
  // (each adds an exact zero or multiplies by an exact one), no constraint moves it, then the speed limits and
  // the explicit step. SetTransform then leaves the body where SynchronizeTransform would have (the circle's
  // centre of mass is the body origin) and moves its broad-phase proxy, so that Box2D finds the first contact.
  b2Vec2 v = velocity;
  float w = angular_velocity;
  const b2Vec2 translation = h * v;
  if (b2Dot(translation, translation) > b2_maxTranslationSquared) v *= b2_maxTranslation / translation.Length();
  const float rotation = h * w;
  if (rotation * rotation > b2_maxRotationSquared) w *= b2_maxRotation / b2Abs(rotation);
  b2Vec2 c = body->GetWorldCenter();
  float a = body->GetAngle();
  c += h * v;
  a += h * w;
  body->SetTransform(c, a);
}

}  // namespace swarm::world

// ---- Box2D's profile timers, switched off ---------------------------------------------------------------------
// Box2D 2.4 times every stage of b2World::Step for its b2Profile (which this project never reads) with b2Timer,
// and b2Island::Solve runs seven timer reads per island; with no contacts every foot-bot is its own island, so at
// 10,000 robots and 10 sub-steps a tick makes 700,000 gettimeofday calls, about a fifth of the tick on this VM
// (bench/RESULTS.md). The installed libbox2d cannot be built without them, but it calls b2Timer through its PLT,
// so these definitions, linked into every program that steps GroundPhysics, take their place: the timers read
// nothing and report 0 ms. They change no result (b2Timer feeds only b2Profile; the world's state hash is the
// same), and World::profile() keeps its own clock. Box2D v3 has no such timers.
b2Timer::b2Timer() {}
void b2Timer::Reset() {}
float b2Timer::GetMilliseconds() const { return 0.0f; }
