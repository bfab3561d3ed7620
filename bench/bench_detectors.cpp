// Per-frame time of each detector and of the tracking mode, on Megamind.avi frames at 320x240 and
// 640x480, one thread. Reports the median and p99 per frame, and each median as a ratio to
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
  while (clip.next(f) && raw.size() < 120) raw.push_back(f.image.clone());
  cf::CascadeDetector haar("haar"), lbp("lbp");
  cf::BlazeFaceDetector front({data + "/face_detection_front_128x128_barracuda.onnx"});
  cf::BlazeFaceDetector back({data + "/face_detection_back_256x256_barracuda.onnx"});
  std::printf("| size | detector | median ms | p99 ms | median / Haar |\n|---|---|---:|---:|---:|\n");
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(640, 480)}) {
    std::vector<cv::Mat> frames;
    for (const auto& r : raw) {
      cv::Mat m;
      cv::resize(r, m, size);
      frames.push_back(m);
    }
    std::vector<cf::FaceBox> faces;
    const Stats h = time_frames(frames, 1, [&](const cv::Mat& m, int) { haar.detect(m, faces); });
    const Stats l = time_frames(frames, 1, [&](const cv::Mat& m, int) { lbp.detect(m, faces); });
    const Stats b = time_frames(frames, 2, [&](const cv::Mat& m, int) { front.detect(m, faces); });
    cf::FirstOfDetector full(front, back);
    cf::FaceTracker tracker({}, full, front);
    const Stats t = time_frames(frames, 3, [&](const cv::Mat& m, int k) { tracker.update(m, k / 24.0); });
    const auto row = [&](const char* name, const Stats& s) {
      std::printf("| %dx%d | %s | %.2f | %.2f | %.3f |\n", size.width, size.height, name, s.median, s.p99, s.median / h.median);
    };
    row("Haar, full frame", h);
    row("LBP, full frame", l);
    row("BlazeFace front, full frame", b);
    row("tracking (ROI + re-detect every 15)", t);
  }
  return 0;
}
