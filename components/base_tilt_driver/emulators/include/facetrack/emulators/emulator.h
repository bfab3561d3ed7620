// Device emulators by name, for `facetrack emulate NAME`: each emulator registers itself from its
// own source file, so a new device's emulator touches no other file.
//
// Inputs:  the path of a symlink to make to the pseudo-terminal. Outputs: a running emulator.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace facetrack::emulators {

class Emulator {
 public:
  virtual ~Emulator() = default;
  virtual std::string port() const = 0;
  // What the device received, as CSV with a header (facetrack emulate --log); "": nothing logged.
  virtual std::string log_csv() const { return ""; }
};

class EmulatorRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Emulator>(const std::string& link)>;
  static EmulatorRegistry& instance();
  std::vector<std::string> names() const;  // sorted
  // nullptr for an unknown name.
  std::unique_ptr<Emulator> make(const std::string& name, const std::string& link) const;

  struct Registrar {
    Registrar(const std::string& name, Factory f) { instance().factories_.emplace_back(name, std::move(f)); }
  };

 private:
  std::vector<std::pair<std::string, Factory>> factories_;
};

}  // namespace facetrack::emulators
