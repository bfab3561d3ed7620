#include "facetrack/camera_face_detector/detector.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "facetrack/camera_face_detector/cascade.h"

namespace facetrack::camera_face_detector {

using config::in_range;
using config::non_negative;
using config::positive;

DetectorConfig DetectorConfig::from_environment() {
  DetectorConfig c;
  if (const char* env = std::getenv("FACETRACK_DATA")) c.data_dir = env;
  return c;
}

std::string DetectorConfig::in_data_dir(const std::string& file) const {
  return file.empty() || std::filesystem::path(file).is_absolute() ? file : data_dir + "/" + file;
}

void declare(config::Fields& f, TrackerConfig& c) {
  f.field("redetect_every", c.redetect_every, "frames", in_range(1, 1000),
          "between full-frame searches (150: 5 s at 30 fps)");
  f.field("flow", c.flow, "", {},
          "optical flow carries the face between detections; false: the detector searches around it every frame");
  f.field("roi_scale", c.roi_scale, "", in_range(1.0, 10.0), "search region around the face, times its box");
  f.field("stickiness", c.stickiness, "s", non_negative(),
          "a lost person is kept this long before another face may be picked");
  f.option("first_pick", c.first_pick,
           {{"confident", FirstPick::Confident}, {"largest", FirstPick::Largest}, {"central", FirstPick::Central}},
           "which face a new track starts on");
  f.field("min_confidence", c.min_confidence, "", in_range(0.0, 1.0), "detections below this are ignored");
  f.field("process_noise", c.process_noise, "px²/s³", positive(), "white acceleration of the box filter");
  f.field("measurement_noise", c.measurement_noise, "px", positive(), "per box coordinate");
  f.field("flow_face_width", c.flow_face_width, "px", in_range(16.0, 400.0),
          "larger faces are tracked on a scaled-down crop");
  f.field("flow_max_error", c.flow_max_error, "px", positive(), "median forward-backward flow error allowed");
}

void declare(config::Fields& f, DetectorConfig& c) {
  f.one_of("kind", c.kind, DetectorRegistry::instance().names(), "the face detector");
  f.field("data_dir", c.data_dir, "", {},
          "models and photos (scripts/fetch-data); default $FACETRACK_DATA or .cache/data");
  f.field("model_front", c.model_front, "", {}, "BlazeFace's front model, in data_dir unless absolute");
  f.field("model_back", c.model_back, "", {},
          "BlazeFace's back model, tried on full frames where the front one finds none (\"\": never)");
  f.field("cascade", c.cascade, "", {}, "a cascade file instead of the installed one (haar, lbp)");
  f.section("tracker", c.tracker, "keeps one person between detections");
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
