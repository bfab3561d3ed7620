// facetrack detect: the camera's detectors and tracker offline, with the participant's defaults.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "facetrack/app/cli.h"
#include "facetrack/camera_face_detector/cascade.h"
#include "facetrack/camera_face_detector/detector.h"
#include "facetrack/camera_face_detector/tracker.h"

namespace facetrack::app {

namespace cf = camera_face_detector;

namespace {
const char* kUsage =
    "usage: facetrack detect INPUT [--detector blazeface|haar|lbp] [--cascade FILE] [--model FILE]\n"
    "                        [--track] [--json]\n"
    "\n"
    "Runs a face detector over INPUT (an image, a comma-separated list of images, or a video) and\n"
    "prints one line per frame (boxes in px, scores, and the time per frame) and a summary. The\n"
    "defaults are the camera participant's (components.camera_face_detector.detector).\n"
    "\n"
    "options:\n"
    "  --detector NAME     blazeface (default: MediaPipe's model, fetched by scripts/fetch-data),\n"
    "                      or haar or lbp (OpenCV's frontal-face cascades, opencv-data)\n"
    "  --cascade FILE      the cascade file instead of the installed one\n"
    "  --model FILE        the BlazeFace .onnx; by default the front model, and the back one\n"
    "                      (better at small faces) on frames where the front one finds none, as\n"
    "                      the camera participant does (both in $FACETRACK_DATA)\n"
    "  --track             follow one face with the tracker (flow, sticky id): each line\n"
    "                      holds the tracked face and its track id\n"
    "  --json              JSON lines\n"
    "  -h, --help          show this text\n";
}  // namespace

int detect_main(const std::vector<std::string>& args) {
  std::string input, model;
  bool track = false, json = false;
  cf::DetectorConfig config = cf::DetectorConfig::from_environment();
  if (!Options("detect", kUsage, args)
           .positional("INPUT", input)
           .value("--detector", config.kind)
           .value("--cascade", config.cascade)
           .value("--model", model)
           .flag("--track", track)
           .flag("--json", json)
           .parse())
    return 0;
  // One model, as given: a relative path is from the working directory, as any command line path.
  if (!model.empty()) config.model_front = std::filesystem::absolute(model).string(), config.model_back = "";
  cf::Detectors detectors;
  std::unique_ptr<cf::FileSource> source;
  try {
    detectors = cf::DetectorRegistry::instance().make(config);
    source = std::make_unique<cf::FileSource>(input, false);
  } catch (const std::exception& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  cf::FaceDetector& full = *detectors.full;
  cf::FaceTracker tracker(config.tracker, full, *detectors.roi);
  cf::Frame frame;
  std::vector<cf::FaceBox> faces;
  std::uint64_t frames = 0, with_face = 0, switches = 0;
  std::int32_t last_id = -1;
  double total_ms = 0.0;
  while (source->next(frame)) {
    const auto t0 = std::chrono::steady_clock::now();
    std::int32_t id = -1;
    if (track) {
      const cf::TrackResult r = tracker.update(frame.image, frame.seq / 30.0);
      faces.clear();
      if (r.measured) faces.push_back(r.box);
      id = r.measured ? r.track_id : -1;
      if (r.tracking && last_id >= 0 && r.track_id != last_id) ++switches;
      if (r.tracking) last_id = r.track_id;
    } else {
      full.detect(frame.image, faces);
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    total_ms += ms;
    ++frames;
    if (!faces.empty()) ++with_face;
    if (json) {
      std::printf("{\"frame\": %u, \"ms\": %.3f, \"track_id\": %d, \"faces\": [", frame.seq, ms, id);
      for (std::size_t i = 0; i < faces.size(); ++i) {
        // The region the face covers in the image: for a tilted head, the upright box around the
        // face's own (turned) box, as a person labels it. The tracker keeps the face's own size.
        const cf::FaceBox r = cf::image_region(faces[i]);
        std::printf(
            "%s{\"left\": %.1f, \"top\": %.1f, \"width\": %.1f, \"height\": %.1f, \"score\": %.3f, \"roll\": %.1f}",
            i ? ", " : "", r.left, r.top, r.width, r.height, faces[i].confidence, cf::roll_of(faces[i]) * 180.0 / M_PI);
      }
      std::printf("]}\n");
    } else {
      std::printf("frame %u: %zu face(s) in %.2f ms\n", frame.seq, faces.size(), ms);
    }
  }
  const double mean = frames ? total_ms / static_cast<double>(frames) : 0.0;
  if (json)
    std::printf(
        "{\"summary\": {\"detector\": \"%s\", \"frames\": %llu, \"frames_with_face\": %llu, \"mean_ms\": %.3f, "
        "\"track_switches\": %llu}}\n",
        config.kind.c_str(), static_cast<unsigned long long>(frames), static_cast<unsigned long long>(with_face), mean,
        static_cast<unsigned long long>(switches));
  else
    std::printf("summary: %s, %llu frames, a face in %llu, %.2f ms per frame\n", config.kind.c_str(),
                static_cast<unsigned long long>(frames), static_cast<unsigned long long>(with_face), mean);
  return 0;
}

}  // namespace facetrack::app
