#include "reflo/sim/world.h"

#include <unordered_map>

namespace reflo::sim {

ReflectorMap TrueMap(const World& world, const ReflectorMap& reference) {
  std::unordered_map<int, bool> init_by_id;
  for (const Reflector& r : reference.reflectors) init_by_id[r.id] = r.init;
  ReflectorMap out;
  out.frame = reference.frame;
  out.reflector_radius = reference.reflector_radius;
  for (Reflector r : world.reflectors) {
    const auto it = init_by_id.find(r.id);
    r.init = it != init_by_id.end() && it->second;
    out.reflectors.push_back(r);
  }
  return out;
}

}  // namespace reflo::sim
