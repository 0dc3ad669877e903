#pragma once
// What `swarm_world --list` prints: the scenario catalog (every robot kind, entity, sensor, actuator and
// medium with the XML attributes the loader reads, their defaults and allowed values; scenario/catalog.hpp)
// with the fixed model parameters this world simulates each of them with, from the same default structs the
// World is built with. Nothing here is kept by hand beside the tables it prints.
#include <string>
#include <utility>
#include <vector>

#include "world/world.hpp"

namespace swarm::world {

// Model parameters of one catalog element, as (name, value with unit).
std::vector<std::pair<std::string, std::string>> model_parameters(const std::string& category, const std::string& name,
                                                                  const WorldParams& params);

// The full listing, one element per paragraph, grouped by category.
std::string list_known(const WorldParams& params = default_world_params());

}  // namespace swarm::world
