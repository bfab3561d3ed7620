// Face detectors by name, and the one config both the camera participant and `facetrack detect`
// use, so the two can never disagree on a default.
//
// Inputs:  DetectorConfig (kind, model files in data_dir, cascade override, tracker settings).
// Outputs: `full`, the whole-frame search (for BlazeFace, FaceSearch: both models, tiles, rolled
//          passes and a second look at each candidate), and `roi`, the detector for crops around
//          a tracked face (BlazeFace's front model; a cascade is both).
// A detector registers itself from its own source file with a DetectorRegistry::Registrar, so a
// new one touches its own files and the build only.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "facetrack/camera_face_detector/frame.h"
#include "facetrack/camera_face_detector/search.h"
#include "facetrack/camera_face_detector/tracker.h"
#include "facetrack/runtime/config_schema.h"

namespace facetrack::camera_face_detector {

struct DetectorConfig {
  std::string kind = "blazeface";        // a DetectorRegistry name: blazeface | haar | lbp
  std::string data_dir = ".cache/data";  // models live here; $FACETRACK_DATA when set
  std::string model_front = "face_detection_front_128x128_barracuda.onnx";  // in data_dir unless absolute
  std::string model_back = "face_detection_back_256x256_barracuda.onnx";    // "": no fallback
  std::string cascade;                                                      // override of the installed cascade
  SearchConfig search;
  TrackerConfig tracker;

  // The config's defaults, with data_dir from $FACETRACK_DATA when it is set.
  static DetectorConfig from_environment();
  // `file` in data_dir unless it is absolute or empty.
  std::string in_data_dir(const std::string& file) const;
};

struct Detectors {
  std::unique_ptr<FaceDetector> full;
  FaceDetector* roi = nullptr;  // owned by `full`, or `full` itself
};

class DetectorRegistry {
 public:
  // Throws DetectorError (one line, the file) for a missing or wrong model or cascade.
  using Factory = std::function<Detectors(const DetectorConfig&)>;
  struct Entry {
    std::string name;
    std::string doc;
    Factory make;
  };
  static DetectorRegistry& instance();
  void add(Entry e) { entries_.push_back(std::move(e)); }
  std::vector<std::string> names() const;
  // The detectors of config.kind; throws DetectorError for an unknown kind.
  Detectors make(const DetectorConfig& config) const;

  struct Registrar {
    Registrar(std::string name, std::string doc, Factory f) {
      instance().add({std::move(name), std::move(doc), std::move(f)});
    }
  };

 private:
  std::vector<Entry> entries_;
};

// Its keys: components.camera_face_detector.detector.*
inline void declare(config::Fields& f, DetectorConfig& c) {
  f.one_of("kind", c.kind, DetectorRegistry::instance().names(), "the face detector");
  f.field("data_dir", c.data_dir, "", {},
          "models and photos (scripts/fetch-data); default $FACETRACK_DATA or .cache/data");
  f.field("model_front", c.model_front, "", {}, "BlazeFace's front model, in data_dir unless absolute");
  f.field("model_back", c.model_back, "", {},
          "BlazeFace's back model, tried on full frames where the front one finds none (\"\": never)");
  f.field("cascade", c.cascade, "", {}, "a cascade file instead of the installed one (haar, lbp)");
  f.section("search", c.search, "how BlazeFace searches a whole frame");
  f.section("tracker", c.tracker, "keeps one person between detections");
}

}  // namespace facetrack::camera_face_detector
