#include "robot_agent/controllers/footbot_diffusion.hpp"

#include <cctype>
#include <cmath>
#include <string>

#include "robot_agent/controllers/param_table.hpp"

namespace swarm::agent {

namespace {

constexpr double kPi = 3.14159265358979323846;

const std::vector<ParamField<DiffusionParams>>& table() {
  using P = DiffusionParams;
  static const std::vector<ParamField<P>> fields = {
      {"alpha", 0, 180, "half-width of the go-straight cone, degrees (ARGoS: 7.5)",
       [](P& p) -> double& { return p.alpha; }},
      {"delta", 0, 1, "largest mean proximity reading that still goes straight (ARGoS: 0.1)",
       [](P& p) -> double& { return p.delta; }},
      {"velocity", 0, 100, "wheel rim speed, cm/s (ARGoS: 5)", [](P& p) -> double& { return p.velocity; }},
      {"wheel_radius", 0.001, 10, "wheel radius to turn velocity into rad/s, m (Table 3.1: 0.032)",
       [](P& p) -> double& { return p.wheel_radius; }},
  };
  return fields;
}

// The trailing decimal digits of the id ("fb9999" -> 9999), 0 if there are none; any size (the message carries
// 32 bits, unlike the one-byte index of rab_protocol.hpp).
std::uint32_t trailing_index(const std::string& id) {
  std::size_t first = id.size();
  while (first > 0 && std::isdigit(static_cast<unsigned char>(id[first - 1]))) --first;
  std::uint32_t index = 0;
  for (std::size_t i = first; i < id.size() && i < first + 9; ++i) index = index * 10 + static_cast<std::uint32_t>(id[i] - '0');
  return index;
}

}  // namespace

DiffusionParams default_diffusion_params() { return DiffusionParams{}; }

std::vector<ParamInfo> diffusion_param_infos() { return param_infos(table(), default_diffusion_params()); }

DiffusionParams diffusion_params(const std::map<std::string, double>& values) {
  return fill_params(table(), default_diffusion_params(), values);
}

DiffusionWheels diffusion_wheels(const DiffusionParams& params, const std::array<double, kProximitySensors>& value,
                                 const std::array<double, kProximitySensors>& angle) {
  double x = 0, y = 0;
  for (std::size_t i = 0; i < kProximitySensors; ++i) {
    x += value[i] * std::cos(angle[i]);
    y += value[i] * std::sin(angle[i]);
  }
  x /= static_cast<double>(kProximitySensors);
  y /= static_cast<double>(kProximitySensors);
  const double heading = std::atan2(y, x);
  const double alpha = params.alpha * kPi / 180.0;
  const double wheel = params.velocity / 100.0 / params.wheel_radius;  // cm/s at the rim -> rad/s
  DiffusionWheels out;
  if (heading >= -alpha && heading <= alpha && std::hypot(x, y) < params.delta) {
    out.left = out.right = wheel;
  } else if (heading > 0) {
    out.left = wheel;  // obstacle to the left: turn clockwise
  } else {
    out.right = wheel;
  }
  return out;
}

RabPayload diffusion_message(std::uint32_t robot_index, std::uint32_t tick) {
  RabPayload bytes{};
  for (std::size_t b = 0; b < 4; ++b) bytes[b] = static_cast<std::uint8_t>(robot_index >> (8 * b));
  for (std::size_t b = 0; b < 4; ++b) bytes[4 + b] = static_cast<std::uint8_t>(tick >> (8 * b));
  bytes[8] = 0xd1;
  bytes[9] = 0xff;
  return bytes;
}

DiffusionController::DiffusionController(const DiffusionParams& params, const ControllerContext& context)
    : params_(params), index_(trailing_index(context.robot_id)) {}

FootBotActions DiffusionController::step(const FootBotReadings& readings) {
  std::array<double, kProximitySensors> value{}, angle{};
  for (std::size_t i = 0; i < kProximitySensors; ++i) {
    value[i] = readings.proximity[i].value;
    angle[i] = readings.proximity[i].angle;
  }
  const DiffusionWheels wheels = diffusion_wheels(params_, value, angle);
  FootBotActions actions;
  actions.left_wheel_speed = wheels.left;
  actions.right_wheel_speed = wheels.right;
  actions.rab_data = diffusion_message(index_, readings.tick);
  return actions;
}

std::unique_ptr<FootBotController> make_diffusion(const std::map<std::string, double>& values,
                                                  const ControllerContext& context) {
  return std::make_unique<DiffusionController>(diffusion_params(values), context);
}

}  // namespace swarm::agent
