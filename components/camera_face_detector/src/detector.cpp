#include "facetrack/camera_face_detector/detector.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "facetrack/camera_face_detector/cascade.h"

namespace facetrack::camera_face_detector {

DetectorConfig DetectorConfig::from_environment() {
  DetectorConfig c;
  if (const char* env = std::getenv("FACETRACK_DATA")) c.data_dir = env;
  return c;
}

std::string DetectorConfig::in_data_dir(const std::string& file) const {
  return file.empty() || std::filesystem::path(file).is_absolute() ? file : data_dir + "/" + file;
}

DetectorRegistry& DetectorRegistry::instance() {
  static DetectorRegistry r;
  return r;
}

std::vector<std::string> DetectorRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.name);
  std::sort(out.begin(), out.end());  // registration order is link order: never rely on it
  return out;
}

Detectors DetectorRegistry::make(const DetectorConfig& config) const {
  std::string known;
  for (const auto& e : entries_) {
    if (e.name == config.kind) return e.make(config);
    known += (known.empty() ? "" : ", ") + e.name;
  }
  throw DetectorError("unknown detector '" + config.kind + "' (" + known + ")");
}

}  // namespace facetrack::camera_face_detector
