// Per-frame time of each detector and of the tracking mode, on Megamind.avi frames at 320x240 and
// 640x480, one thread. The tracking modes run over the whole clip three times (the restart is a
// cut the tracker must recover from). Reports the median and p99 per frame, and each median as a ratio to
// full-frame Haar measured in the same run. Usage: facetrack_bench_detectors [DATA_DIR].
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "facetrack/camera_face_detector/blazeface.h"
#include "facetrack/camera_face_detector/cascade.h"
#include "facetrack/camera_face_detector/detector.h"
#include "facetrack/camera_face_detector/pipeline.h"
#include "facetrack/camera_face_detector/tracker.h"

namespace cf = facetrack::camera_face_detector;

namespace {

struct Stats {
  double median, p99;
};

Stats time_frames(const std::vector<cv::Mat>& frames, int rounds, const std::function<void(const cv::Mat&, int)>& run) {
  std::vector<double> ms;
  for (int r = 0; r < rounds; ++r)
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      run(frames[i], static_cast<int>(r * frames.size() + i));
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  std::sort(ms.begin(), ms.end());
  const std::size_t p99 = std::min(ms.size() - 1, ms.size() * 99 / 100);
  return {ms[ms.size() / 2], ms[p99]};
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const char* env = std::getenv("FACETRACK_DATA");
  const std::string data = argc > 1 ? argv[1] : env ? env : ".cache/data";
  cf::FileSource clip(data + "/Megamind.avi", false);
  std::vector<cv::Mat> raw;
  cf::Frame f;
  while (clip.next(f)) raw.push_back(f.image.clone());
  cf::CascadeDetector haar("haar"), lbp("lbp");
  cf::BlazeFaceDetector front({data + "/face_detection_front_128x128_barracuda.onnx"});
  // The camera's own: the whole-frame search over both models, and the front model for crops.
  cf::DetectorConfig config;
  config.data_dir = data;
  const cf::Detectors camera = cf::DetectorRegistry::instance().make(config);
  std::printf(
      "| size | detector | frames detected on | median ms | p99 ms | median / Haar |\n|---|---|---:|---:|---:|---:|\n");
  struct Ratios {
    cv::Size size;
    double tracking_p99, search;
  };
  std::vector<Ratios> ratios;
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(640, 480)}) {
    std::vector<cv::Mat> frames;
    for (const auto& r : raw) {
      cv::Mat m;
      cv::resize(r, m, size);
      frames.push_back(m);
    }
    // The detectors on the first 120 frames; the tracking modes on the whole clip, three times over.
    const std::vector<cv::Mat> first(
        frames.begin(), frames.begin() + std::min<std::ptrdiff_t>(120, static_cast<std::ptrdiff_t>(frames.size())));
    std::vector<cf::FaceBox> faces;
    const Stats h = time_frames(first, 1, [&](const cv::Mat& m, int) { haar.detect(m, faces); });
    const Stats l = time_frames(first, 1, [&](const cv::Mat& m, int) { lbp.detect(m, faces); });
    const Stats b = time_frames(first, 2, [&](const cv::Mat& m, int) { front.detect(m, faces); });
    const Stats search = time_frames(first, 1, [&](const cv::Mat& m, int) { camera.full->detect(m, faces); });
    const auto tracking = [&](const cf::TrackerConfig& tracker_config, double& detector_share) {
      cf::FaceTracker tracker(tracker_config, *camera.full, *camera.roi);
      int ran = 0, n = 0;
      const Stats s = time_frames(frames, 3, [&](const cv::Mat& m, int k) {
        ran += tracker.update(m, k / 23.98).detector_ran ? 1 : 0;
        ++n;
      });
      detector_share = static_cast<double>(ran) / n;
      return s;
    };
    cf::TrackerConfig roi_config;
    roi_config.flow = false;
    roi_config.redetect_every = 15;
    double flow_share = 0, roi_share = 0;
    const Stats t = tracking(cf::TrackerConfig{}, flow_share);
    const Stats r = tracking(roi_config, roi_share);
    const auto row = [&](const char* name, double share, const Stats& s) {
      std::printf("| %dx%d | %s | %.1f%% | %.2f | %.2f | %.3f |\n", size.width, size.height, name, 100 * share,
                  s.median, s.p99, s.median / h.median);
    };
    row("Haar, full frame", 1, h);
    row("LBP, full frame", 1, l);
    row("BlazeFace front, full frame", 1, b);
    row("whole-frame search (facetrack detect): both models, tiles, second looks", 1, search);
    row("tracking (default): flow, BlazeFace full frame every 150", flow_share, t);
    row("tracking without flow: BlazeFace ROI every frame, full every 15", roi_share, r);
    ratios.push_back({size, t.p99 / b.median, search.median / b.median});
  }
  std::printf(
      "\n| size | tracking p99 / one BlazeFace call (median) | whole-frame search / one call |\n|---|---:|---:|\n");
  for (const auto& q : ratios)
    std::printf("| %dx%d | %.2f | %.2f |\n", q.size.width, q.size.height, q.tracking_p99, q.search);
  // A continuous camera, which Megamind's cuts are not: 20 s of rendered frames (the astronaut's
  // face on the stadium background) of a person walking across in front of the robot and back.
  cf::PersonConfig walk;
  walk.motion = cf::PersonMotion::Waypoints;
  walk.waypoints = {{0.0, 0.25, 1.6, 1.3}, {10.0, -0.15, 1.55, 2.0}, {20.0, 0.25, 1.6, 1.3}};
  cf::RenderConfig render;
  render.background = data + "/messi5.jpg";
  render.background_crop = {0, 230, 200, 112};
  render.face = data + "/astronaut.png";
  cf::DetectorConfig detector;
  detector.data_dir = data;
  cf::RenderSource source(cf::CameraModel{}, {}, walk, render, detector);
  std::vector<cv::Mat> rendered;
  for (int k = 0; k < 600; ++k) {
    source.render(k / 30.0, {});
    rendered.push_back(source.frame()->clone());
  }
  cf::FaceTracker tracker({}, *camera.full, *camera.roi);
  int ran = 0;
  const Stats w = time_frames(
      rendered, 1, [&](const cv::Mat& m, int k) { ran += tracker.update(m, k / 30.0).detector_ran ? 1 : 0; });
  std::printf(
      "\nRendered walk, 320x240, %zu frames: tracking median %.2f ms, p99 %.2f ms, detector on %.1f%% of frames\n",
      rendered.size(), w.median, w.p99, 100.0 * ran / static_cast<double>(rendered.size()));
  return 0;
}
