#include "facetrack/emulators/emulator.h"

#include <algorithm>

namespace facetrack::emulators {

EmulatorRegistry& EmulatorRegistry::instance() {
  static EmulatorRegistry r;
  return r;
}

std::vector<std::string> EmulatorRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, factory] : factories_) out.push_back(name);
  std::sort(out.begin(), out.end());
  return out;
}

std::unique_ptr<Emulator> EmulatorRegistry::make(const std::string& name, const std::string& link) const {
  for (const auto& [n, factory] : factories_)
    if (n == name) return factory(link);
  return nullptr;
}

}  // namespace facetrack::emulators
