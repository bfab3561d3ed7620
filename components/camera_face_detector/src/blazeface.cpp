#include "facetrack/camera_face_detector/blazeface.h"
#include "facetrack/camera_face_detector/detector.h"

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace facetrack::camera_face_detector {

namespace {
// facetrack's face box in units of the model's box side (see detect()).
constexpr double kLabelWidth = 0.81, kLabelHeight = 1.11, kLabelShiftDown = -0.05;
const char* kExpected =
    "expected BlazeFace: a square RGB input (128 or 256) and outputs 1x512x1, 1x384x1, "
    "1x512x16, 1x384x16 (896 anchors)";
}  // namespace

BlazeFaceDetector::BlazeFaceDetector(const BlazeFaceConfig& config) : config_(config) {
  if (!std::filesystem::is_regular_file(config.model))
    throw DetectorError(config.model + ": BlazeFace model not found (scripts/fetch-data fetches it)");
  try {
    net_ = cv::dnn::readNetFromONNX(config.model);
  } catch (const cv::Exception& e) {
    throw DetectorError(config.model + ": not a loadable ONNX model");
  }
  net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  for (const auto& n : net_.getUnconnectedOutLayersNames()) outputs_.push_back(n);
  if (!probe(128) && !probe(256))
    throw DetectorError(config.model + ": " + kExpected + "; this model has " + std::to_string(outputs_.size()) +
                        " output(s)");
}

bool BlazeFaceDetector::probe(int size) {
  if (outputs_.size() != 4) return false;
  const int shape[] = {1, size, size, 3};
  cv::Mat zeros(4, shape, CV_32F, cv::Scalar(0));
  std::vector<cv::Mat> outs;
  // A size the model does not take throws; OpenCV also logs it as an error, so quiet it here.
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  bool ran = true;
  try {
    net_.setInput(zeros);
    net_.forward(outs, outputs_);
  } catch (const cv::Exception&) {
    ran = false;
  }
  cv::utils::logging::setLogLevel(level);
  if (!ran) return false;
  // Pair score heads (last dim 1) with regressor heads (last dim 16) by anchor count.
  std::vector<int> scores, boxes;
  for (int i = 0; i < 4; ++i) {
    if (outs[static_cast<std::size_t>(i)].dims != 3) return false;
    const int last = outs[static_cast<std::size_t>(i)].size[2];
    if (last == 1)
      scores.push_back(i);
    else if (last == 16)
      boxes.push_back(i);
    else
      return false;
  }
  if (scores.size() != 2 || boxes.size() != 2) return false;
  auto anchors = [&](int i) { return outs[static_cast<std::size_t>(i)].size[1]; };
  std::sort(scores.begin(), scores.end(), [&](int a, int b) { return anchors(a) > anchors(b); });
  std::sort(boxes.begin(), boxes.end(), [&](int a, int b) { return anchors(a) > anchors(b); });
  const int grids[2] = {16, 8};
  for (int h = 0; h < 2; ++h) {
    const int n = anchors(scores[static_cast<std::size_t>(h)]);
    if (n != anchors(boxes[static_cast<std::size_t>(h)]) || n % (grids[h] * grids[h]) != 0) return false;
    heads_[h] = {grids[h], n / (grids[h] * grids[h]), scores[static_cast<std::size_t>(h)],
                 boxes[static_cast<std::size_t>(h)]};
  }
  if (anchors(scores[0]) + anchors(scores[1]) != 896) return false;
  size_ = size;
  return true;
}

void BlazeFaceDetector::detect(const cv::Mat& image, std::vector<FaceBox>& faces) {
  faces.clear();
  if (image.empty() || image.type() != CV_8UC3) return;
  // Letterbox into the square input, keeping the aspect ratio.
  const double s = std::min(static_cast<double>(size_) / image.cols, static_cast<double>(size_) / image.rows);
  const int w = std::max(1, static_cast<int>(std::lround(image.cols * s)));
  const int h = std::max(1, static_cast<int>(std::lround(image.rows * s)));
  const int px = (size_ - w) / 2, py = (size_ - h) / 2;
  letterboxed_.create(size_, size_, CV_8UC3);
  letterboxed_.setTo(cv::Scalar(0, 0, 0));
  // Area averaging when shrinking more than 3 times: a photo many times the input aliases
  // otherwise. (A camera frame is 2.5 times the input: linear, 0.02 ms against area's 0.2.)
  cv::resize(image, letterboxed_(cv::Rect(px, py, w, h)), cv::Size(w, h), 0, 0,
             s < 1.0 / 3 ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::cvtColor(letterboxed_, rgb_, cv::COLOR_BGR2RGB);
  const int shape[] = {1, size_, size_, 3};
  blob_.create(4, shape, CV_32F);
  cv::Mat flat(size_, size_, CV_32FC3, blob_.ptr<float>());
  rgb_.convertTo(flat, CV_32FC3, 2.0 / 255.0, -1.0);  // NHWC, [-1, 1]
  net_.setInput(blob_);
  net_.forward(results_, outputs_);
  ++calls_;

  candidates_.clear();
  for (const Head& head : heads_) {
    const float* sc = results_[static_cast<std::size_t>(head.score_out)].ptr<float>();
    const float* rg = results_[static_cast<std::size_t>(head.box_out)].ptr<float>();
    const double cell = static_cast<double>(size_) / head.grid;
    for (int gy = 0, a = 0; gy < head.grid; ++gy)
      for (int gx = 0; gx < head.grid; ++gx)
        for (int k = 0; k < head.per_cell; ++k, ++a) {
          const double score = 1.0 / (1.0 + std::exp(-std::clamp(static_cast<double>(sc[a]), -100.0, 100.0)));
          if (score < config_.score_threshold) continue;
          // Offsets are in px of the input, from the anchor's centre: the box's centre and size,
          // then the six landmarks.
          const float* r = rg + 16 * a;
          const double ax = (gx + 0.5) * cell, ay = (gy + 0.5) * cell;
          // The model's box is a square from the brows to below the chin, a little wider than the
          // cheeks; facetrack's box is the face's skin, cheek to cheek and hairline to chin, as
          // the dev set is labelled by hand (docs/performance.md: the medians over its faces).
          FaceBox f;
          const double side = r[2] / s;
          f.width = kLabelWidth * side;
          f.height = kLabelHeight * side;
          f.left = (ax + r[0] - px) / s - f.width / 2;
          f.top = (ay + r[1] - py) / s + kLabelShiftDown * side - f.height / 2;
          f.confidence = score;
          f.landmarks = true;
          for (int p = 0; p < 6; ++p) {
            f.points[static_cast<std::size_t>(2 * p)] = (ax + r[4 + 2 * p] - px) / s;
            f.points[static_cast<std::size_t>(2 * p + 1)] = (ay + r[5 + 2 * p] - py) / s;
          }
          candidates_.push_back(f);
        }
  }
  blend_overlapping(candidates_, config_.nms_iou, faces);
}

void blend_overlapping(std::vector<FaceBox>& candidates, double min_iou, std::vector<FaceBox>& out) {
  // MediaPipe's weighted suppression: the anchors around one face each see it, and their
  // score-weighted mean is a steadier, tighter box than the single best one.
  out.clear();
  std::sort(candidates.begin(), candidates.end(),
            [](const FaceBox& a, const FaceBox& b) { return a.confidence > b.confidence; });
  // A candidate taken into a blend is marked by a negative confidence (no scratch to allocate).
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (candidates[i].confidence < 0) continue;
    const FaceBox top = candidates[i];
    FaceBox sum;
    sum.landmarks = top.landmarks;
    double weight = 0.0;
    for (std::size_t j = i; j < candidates.size(); ++j) {
      if (candidates[j].confidence < 0 || iou(top, candidates[j]) <= min_iou) continue;
      const FaceBox c = candidates[j];
      candidates[j].confidence = -1.0;
      const double w = c.confidence;
      weight += w;
      sum.left += w * c.left;
      sum.top += w * c.top;
      sum.width += w * c.width;
      sum.height += w * c.height;
      sum.landmarks = sum.landmarks && c.landmarks;
      for (std::size_t k = 0; k < sum.points.size(); ++k) sum.points[k] += w * c.points[k];
    }
    sum.left /= weight;
    sum.top /= weight;
    sum.width /= weight;
    sum.height /= weight;
    for (auto& v : sum.points) v /= weight;
    if (!sum.landmarks) sum.points.fill(0.0);
    sum.confidence = top.confidence;
    out.push_back(sum);
  }
}

}  // namespace facetrack::camera_face_detector
