// The camera_face_detector's one config struct, its keys (declare), and the factory of its
// observation sources.
//
// Inputs:  YAML through config::Fields: components.camera_face_detector.* (this struct) and the
//          deployment's `camera:` section (CameraModel: image size and intrinsics in px, F in m).
// Outputs: CameraConfig; make_source() builds the configured source (sim, render, camera, video,
//          image). Units: px for the image, s for times, Hz for the rate.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "facetrack/camera_face_detector/detector.h"
#include "facetrack/camera_face_detector/pipeline.h"
#include "facetrack/camera_face_detector/source.h"
#include "facetrack/runtime/config_schema.h"

namespace facetrack::camera_face_detector {

struct CameraConfig {
  std::string source = "sim";  // a source_names() entry: sim | render | camera | video | image
  std::string input;           // camera: device index or path ("0" by default); video/image: the file(s)
  DetectorConfig detector = DetectorConfig::from_environment();  // render, camera, video, image
  RenderConfig render;                                           // file names in detector.data_dir unless absolute
  double rate = 30.0;                                            // Hz
  PersonConfig person;                                           // sim and render sources
  double pixel_noise = 0.0;                                      // px, standard deviation, sim source
  std::uint64_t seed = 1;
  // Sim source, lockstep: frames reach the controller `delay` s after capture (rounded to whole
  // frames), stamped with their capture time.
  double delay = 0.0;               // s
  double occlusion_start = -1.0;    // s; the face is hidden from here (negative: never)
  double occlusion_duration = 0.0;  // s
  bool view = false;                // a window with the overlay (needs a display)
  std::string record_video;         // write the overlay to this video file (.avi, MJPG)
  // The camera_image topic: the frame with its overlay, JPEG, for an operator's view. Encoded on a
  // thread of its own in real time, so the observations never wait for it.
  double image_rate = 10.0;  // Hz; 0: off
  int image_quality = 80;    // JPEG, 1..100

  // Not keys: the deployment's shared facts (derived once).
  CameraModel camera;
  model::RobotGeometry geometry;
  Eigen::Vector3d desired{0.0, 0.0, 40.0};  // px, the controller's X_f, drawn in the overlay

  std::uint32_t delay_frames() const;
};

// The source names, and the configured source. Sim-only sources need lockstep or real time alike;
// camera, video and image run in real time only (throws std::runtime_error in lockstep).
// Throws DetectorError or FrameError (one line, the file) for a missing model or photo.
const std::vector<std::string>& source_names();
std::unique_ptr<ObservationSource> make_source(const CameraConfig& c, bool lockstep);

// Its keys: components.camera_face_detector.*
inline void declare(config::Fields& f, CameraConfig& c) {
  f.one_of("source", c.source, source_names(),
           "sim: ideal pinhole projection of the simulated person | render: real photos drawn from the "
           "simulated poses | camera: a V4L2 webcam | video, image: files");
  if (f.reading() && c.source == "camera" && c.input.empty()) c.input = "0";
  f.field("input", c.input, "", {}, "camera: device index or path | video, image: the file(s)");
  if (f.reading() && (c.source == "video" || c.source == "image") && c.input.empty())
    f.fail("input", "source " + c.source + " needs input: the file to read");
  f.section("detector", c.detector, "for the render, camera, video and image sources");
  f.section("render", c.render, "source render only");
  f.field("view", c.view, "", {}, "a window with the overlay (needs a display; --view)");
  f.field("record_video", c.record_video, "", {}, "write the overlay to this .avi (--record-video)");
  f.field("rate", c.rate, "Hz", config::in_range(1.0, 1000.0), "the camera rate; also the lockstep step");
  f.field("image_rate", c.image_rate, "Hz", config::in_range(0.0, 1000.0),
          "camera_image: the frame with its overlay, JPEG, at most this often (0: off)");
  if (f.reading() && c.image_rate > c.rate)
    f.fail("image_rate", "at most the camera's rate (" + config::exact_number(c.rate) + " Hz)");
  f.field("image_quality", c.image_quality, "", config::in_range(1, 100), "camera_image's JPEG quality");
  f.field("pixel_noise", c.pixel_noise, "px", config::non_negative(), "std of Gaussian noise on x_i, y_i, d_x (sim)");
  f.field("seed", c.seed, "", config::non_negative(), "of the sim source's noise");
  f.section("person", c.person, "the simulated person (sim and render)");
  f.field("delay", c.delay, "s", config::in_range(0.0, 2.0),
          "from capture to delivery (lockstep, rounded to whole frames)");
  f.field("occlusion_start", c.occlusion_start, "s", {},
          "the face is hidden from here for occlusion_duration (< 0: never)");
  f.field("occlusion_duration", c.occlusion_duration, "s", config::non_negative(), "");
}

}  // namespace facetrack::camera_face_detector
