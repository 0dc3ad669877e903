#pragma once
// What the scenario format knows, as data (ARGoS's `argos3 -q`): every robot kind, arena entity, sensor,
// actuator and medium, with the attributes the loader reads, their defaults and allowed values. Built from the
// loader's own table (scenario/limits.hpp) and the defaults of the structs in scenario.hpp, so it always says
// what the loader does. `swarm_world --list` prints it, with the world's model parameters added.
#include <string>
#include <vector>

namespace swarm::scenario {

struct AttributeInfo {
  std::string name;
  std::string default_value;  // "" = required
  std::string allowed;
  std::string doc;
};

struct ElementInfo {
  std::string category;  // "robot", "entity", "sensor", "actuator", "medium"
  std::string name;      // the XML element name
  std::string where;     // where it goes in a scenario file
  std::string doc;
  std::vector<AttributeInfo> attributes;
};

const std::vector<ElementInfo>& scenario_catalog();

}  // namespace swarm::scenario
