#pragma once
// One table per controller ties a registry parameter (name, range, doc) to a field of the controller's
// parameter struct, so the defaults the registry lists are the ones the struct's default function returns,
// and resolving a Params map and filling the struct cannot drift apart.
#include <map>
#include <string>
#include <vector>

#include "robot_agent/control_interface/controller.hpp"

namespace swarm::agent {

template <class Struct>
struct ParamField {
  const char* name;
  double min;
  double max;
  const char* doc;
  double& (*field)(Struct&);
};

template <class Struct>
std::vector<ParamInfo> param_infos(const std::vector<ParamField<Struct>>& table, Struct defaults) {
  std::vector<ParamInfo> infos;
  infos.reserve(table.size());
  for (const ParamField<Struct>& entry : table) {
    infos.push_back({entry.name, entry.field(defaults), entry.min, entry.max, entry.doc});
  }
  return infos;
}

// Writes every value named in `values` into `params` (names not in the table are ignored: resolve_params has
// already rejected them).
template <class Struct>
Struct fill_params(const std::vector<ParamField<Struct>>& table, Struct params,
                   const std::map<std::string, double>& values) {
  for (const ParamField<Struct>& entry : table) {
    const auto found = values.find(entry.name);
    if (found != values.end()) entry.field(params) = found->second;
  }
  return params;
}

}  // namespace swarm::agent
