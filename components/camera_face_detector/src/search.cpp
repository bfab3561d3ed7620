#include "facetrack/camera_face_detector/search.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "facetrack/camera_face_detector/detector.h"

namespace facetrack::camera_face_detector {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCropSpan = 2.2;                   // a second look's crop, times the candidate's box
constexpr double kSmallestInBack = 12.0;            // px of the back model's input a whole-frame face needs
constexpr double kTileFace = 16.0;                  // px a min_face face becomes in a tile's input
constexpr double kRefineRoll = 12.0 * kPi / 180.0;  // a second look turned by less is upright enough
constexpr double kUprightRoll = 10.0 * kPi / 180.0;

cv::Point2d apply(const cv::Matx23d& m, double x, double y) {
  return {m(0, 0) * x + m(0, 1) * y + m(0, 2), m(1, 0) * x + m(1, 1) * y + m(1, 2)};
}

double centre_x(const FaceBox& f) { return f.left + f.width / 2; }
double centre_y(const FaceBox& f) { return f.top + f.height / 2; }

// `image` seen through `to_frame` (output px -> frame px) as a side x side image. A large shrink is
// area-averaged first: a linear warp of a region many times the output aliases.
void warp_into(const cv::Mat& image, const cv::Matx23d& to_frame, int side, cv::Mat& shrunk, cv::Mat& out) {
  const double scale = std::hypot(to_frame(0, 0), to_frame(1, 0));  // frame px per output px
  if (scale <= 1.5) {
    cv::warpAffine(image, out, to_frame, cv::Size(side, side), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
    return;
  }
  // The crop's bounding region of the frame, shrunk to about the output's scale.
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& c :
       {apply(to_frame, 0, 0), apply(to_frame, side, 0), apply(to_frame, 0, side), apply(to_frame, side, side)}) {
    x0 = std::min(x0, c.x), y0 = std::min(y0, c.y), x1 = std::max(x1, c.x), y1 = std::max(y1, c.y);
  }
  const cv::Rect region = cv::Rect(cv::Point(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0))),
                                   cv::Point(static_cast<int>(std::ceil(x1)), static_cast<int>(std::ceil(y1)))) &
                          cv::Rect(0, 0, image.cols, image.rows);
  if (region.width < 2 || region.height < 2) {
    out.create(side, side, image.type());
    out.setTo(cv::Scalar(0, 0, 0));
    return;
  }
  const double k = 1.0 / scale;
  cv::resize(image(region), shrunk,
             cv::Size(std::max(1, static_cast<int>(std::lround(region.width * k))),
                      std::max(1, static_cast<int>(std::lround(region.height * k)))),
             0, 0, cv::INTER_AREA);
  const double kx = static_cast<double>(shrunk.cols) / region.width,
               ky = static_cast<double>(shrunk.rows) / region.height;
  // Output px -> frame px -> shrunk px.
  cv::Matx23d m;
  for (int c = 0; c < 3; ++c) {
    m(0, c) = to_frame(0, c) * kx;
    m(1, c) = to_frame(1, c) * ky;
  }
  m(0, 2) -= region.x * kx;
  m(1, 2) -= region.y * ky;
  cv::warpAffine(shrunk, out, m, cv::Size(side, side), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                 cv::Scalar(0, 0, 0));
}

}  // namespace

double roll_of(const FaceBox& b) {
  if (!b.landmarks) return 0.0;
  return std::atan2(b.points[3] - b.points[1], b.points[2] - b.points[0]);
}

bool plausible_landmarks(const FaceBox& b) {
  if (!b.landmarks) return true;
  // In the face's own frame: x from the right eye to the left, y down the face.
  const double roll = roll_of(b), c = std::cos(roll), s = std::sin(roll);
  const double ox = (b.points[0] + b.points[2]) / 2, oy = (b.points[1] + b.points[3]) / 2;
  const auto local = [&](int k, double& x, double& y) {
    const double dx = b.points[static_cast<std::size_t>(2 * k)] - ox;
    const double dy = b.points[static_cast<std::size_t>(2 * k + 1)] - oy;
    x = c * dx + s * dy;
    y = -s * dx + c * dy;
  };
  const double w = std::max(1.0, b.width);
  double ex, ey, nx, ny, mx, my;  // ey is 0
  local(1, ex, ey);               // the left eye: (half the eye distance, 0) by construction
  local(2, nx, ny);
  local(3, mx, my);
  // In units of the box's width: a turned head (three-quarter, profile) brings the eyes together
  // and the nose toward the side, so the bounds are loose; they refuse what no head looks like.
  const double eyes = 2 * ex / w, nose_down = ny / w, mouth_down = my / w;
  if (eyes < 0.08 || eyes > 0.8) return false;                           // eyes apart
  if (nose_down < 0.03 || nose_down > 0.6) return false;                 // the nose below the eyes
  if (mouth_down < nose_down + 0.02 || mouth_down > 0.9) return false;   // the mouth below the nose
  if (std::abs(nx) > 0.45 * w || std::abs(mx) > 0.45 * w) return false;  // near the face's midline
  for (int k = 0; k < 4; ++k) {  // eyes, nose, mouth inside the box (with a margin)
    const double x = b.points[static_cast<std::size_t>(2 * k)], y = b.points[static_cast<std::size_t>(2 * k + 1)];
    if (x < b.left - 0.1 * w || x > b.left + 1.1 * w || y < b.top - 0.1 * b.height || y > b.top + 1.1 * b.height)
      return false;
  }
  return true;
}

FaceBox image_region(const FaceBox& b) {
  const double roll = roll_of(b), c = std::abs(std::cos(roll)), s = std::abs(std::sin(roll));
  // A head within 10 degrees of upright is labelled upright (the eyes' roll wavers by a few).
  if (std::abs(roll) < kUprightRoll) return b;
  FaceBox r = b;
  r.width = b.width * c + b.height * s;
  r.height = b.width * s + b.height * c;
  r.left = centre_x(b) - r.width / 2;
  r.top = centre_y(b) - r.height / 2;
  return r;
}

cv::Matx23d crop_to_frame(double cx, double cy, double span, double roll, int side) {
  const double k = span / side, c = std::cos(roll) * k, s = std::sin(roll) * k, h = side / 2.0;
  // Crop px (u, v) -> frame: centre + R(roll) * k * (u - h, v - h).
  return {c, -s, cx - c * h + s * h, s, c, cy - s * h - c * h};
}

FaceBox map_face(const FaceBox& f, const cv::Matx23d& to_frame) {
  const double scale = std::hypot(to_frame(0, 0), to_frame(1, 0));
  const cv::Point2d centre = apply(to_frame, centre_x(f), centre_y(f));
  FaceBox out = f;
  out.width = f.width * scale;
  out.height = f.height * scale;
  out.left = centre.x - out.width / 2;
  out.top = centre.y - out.height / 2;
  for (std::size_t k = 0; k + 1 < f.points.size(); k += 2) {
    const cv::Point2d p = apply(to_frame, f.points[k], f.points[k + 1]);
    out.points[k] = p.x;
    out.points[k + 1] = p.y;
  }
  return out;
}

FaceSearch::FaceSearch(std::unique_ptr<BlazeFaceDetector> front, std::unique_ptr<BlazeFaceDetector> back,
                       const SearchConfig& config)
    : front_(std::move(front)), back_(std::move(back)), config_(config) {
  const std::string path = cascade_path("haar", "");
  bool ok = false;
  try {
    ok = std::filesystem::is_regular_file(path) && cascade_.load(path);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok)
    throw DetectorError(path +
                        ": the Haar cascade BlazeFace's doubtful faces are checked with is missing or bad (apt-get "
                        "install opencv-data)");
}

void FaceSearch::run_mapped(BlazeFaceDetector& model, const cv::Mat& image, const cv::Matx23d& to_frame) {
  warp_into(image, to_frame, model.input_size(), shrunk_, warped_);
  model.detect(warped_, scratch_);
  for (const FaceBox& f : scratch_) found_.push_back(map_face(f, to_frame));
}

void FaceSearch::upright_passes(const cv::Mat& image, bool both_models) {
  front_->detect(image, scratch_);
  found_.insert(found_.end(), scratch_.begin(), scratch_.end());
  if (!back_) return;
  // The front model sees faces above about 30 px of its input only: where it finds none that
  // looks like a face (or only a cat), the back model looks for smaller ones.
  const bool any_face =
      std::any_of(found_.begin(), found_.end(), [](const FaceBox& f) { return plausible_landmarks(f); });
  if (both_models || !any_face) {
    back_->detect(image, scratch_);
    found_.insert(found_.end(), scratch_.begin(), scratch_.end());
  }
  const int n = back_->input_size();
  const double longest = std::max(image.cols, image.rows);
  // A face under 1/64 of a very large photo's side is not looked for: 94 px tiles of a 6000 px
  // photo would be 150 network calls.
  const double min_face = std::max(config_.min_face, longest / 64.0);
  if (min_face * n / longest >= kSmallestInBack) return;
  // Square tiles that take min_face to kTileFace px of the back model's input, overlapping by a
  // quarter, the last of a row or column flush with the frame's edge; then tiles twice as large,
  // and so on up to the frame: a face a tile's edge cuts (up to a quarter of the tile) lies whole
  // in a tile of the next level.
  int tile = std::min(static_cast<int>(longest), static_cast<int>(std::lround(n * min_face / kTileFace)));
  for (; tile < longest; tile *= 2) {
    const int step = std::max(1, tile * 3 / 4);
    const auto starts = [&](int extent) {
      std::vector<int> s;
      for (int x = 0;; x += step) {
        if (x + tile >= extent) {
          s.push_back(std::max(0, extent - tile));
          break;
        }
        s.push_back(x);
      }
      return s;
    };
    for (const int y : starts(image.rows))
      for (const int x : starts(image.cols)) {
        const cv::Rect r = cv::Rect(x, y, tile, tile) & cv::Rect(0, 0, image.cols, image.rows);
        back_->detect(image(r), scratch_);
        for (FaceBox f : scratch_) {
          f.left += r.x;
          f.top += r.y;
          for (std::size_t k = 0; k + 1 < f.points.size(); k += 2) f.points[k] += r.x, f.points[k + 1] += r.y;
          found_.push_back(f);
        }
      }
  }
}

void FaceSearch::rolled_passes(const cv::Mat& image) {
  BlazeFaceDetector& model = back_ ? *back_ : *front_;
  const double span = std::hypot(image.cols, image.rows);  // the turned frame fits whole
  for (const double sign : {-1.0, 1.0})
    run_mapped(model, image,
               crop_to_frame(image.cols / 2.0, image.rows / 2.0, span, sign * config_.roll_search * kPi / 180.0,
                             model.input_size()));
}

void FaceSearch::coarse(const cv::Mat& image, std::vector<FaceBox>& faces, bool thorough) {
  found_.clear();
  upright_passes(image, thorough);
  blend_overlapping(found_, 0.3, faces);
  faces.erase(std::remove_if(faces.begin(), faces.end(), [](const FaceBox& f) { return !plausible_landmarks(f); }),
              faces.end());
}

void FaceSearch::detect(const cv::Mat& image, std::vector<FaceBox>& faces) {
  faces.clear();
  if (image.empty() || image.type() != CV_8UC3) return;
  found_.clear();
  upright_passes(image, true);
  if (found_.empty() && config_.roll_search > 0) rolled_passes(image);
  blend_overlapping(found_, 0.3, merged_);
  const std::size_t n = std::min(merged_.size(), static_cast<std::size_t>(std::max(0, config_.max_candidates)));
  for (std::size_t i = 0; i < n; ++i) {
    FaceBox f;
    if (!look_again(image, merged_[i], f, 2)) continue;
    // Two candidates of one face (a tile's and the whole frame's) refine to the same box.
    const bool seen = std::any_of(faces.begin(), faces.end(), [&](const FaceBox& kept) { return iou(kept, f) > 0.4; });
    if (!seen) faces.push_back(f);
  }
}

bool FaceSearch::confirm(const cv::Mat& image, const FaceBox& candidate, FaceBox& face) {
  return look_again(image, candidate, face, 1);
}

bool FaceSearch::look_again(const cv::Mat& image, const FaceBox& candidate, FaceBox& face, int looks) {
  if (image.empty() || image.type() != CV_8UC3) return false;
  FaceBox crop_face;
  double roll = roll_of(candidate);
  if (!best_in_view(*front_, image, candidate, kCropSpan, roll, face, crop_face)) return false;
  const double turn = roll_of(crop_face);
  if (looks > 1 && std::abs(turn) >= kRefineRoll) {
    // Still rolled in the crop: look again, turned by what this look shows.
    roll += turn;
    const FaceBox first = face;
    if (!best_in_view(*front_, image, first, kCropSpan, roll, face, crop_face)) return false;
  }
  if (!plausible_landmarks(crop_face)) return false;
  // Evidence: the mean score over the views taken. One view for the tracker (the network runs
  // once a frame); the whole search also looks closer, wider, and with the back model.
  double sum = crop_face.confidence;
  int views = 1;
  if (looks > 1) {
    roll = roll_of(face);
    FaceBox ignored, seen;
    for (const auto& [model, span] : {std::pair<BlazeFaceDetector*, double>{front_.get(), 1.6},
                                      {front_.get(), 3.0},
                                      {back_ ? back_.get() : front_.get(), kCropSpan}}) {
      sum += best_in_view(*model, image, face, span, roll, ignored, seen) ? seen.confidence : 0.0;
      ++views;
    }
  }
  const double evidence = sum / views;
  const double believed = views == 1 ? config_.one_view_score : config_.views_score;
  face.confidence = evidence;
  if (evidence >= believed) return true;
  // Between the two: a face only if the Haar cascade, another kind of detector, agrees.
  return evidence >= config_.min_score && cascade_agrees(image, face, roll_of(face));
}

bool FaceSearch::best_in_view(BlazeFaceDetector& model, const cv::Mat& image, const FaceBox& around, double span,
                              double roll, FaceBox& face, FaceBox& in_crop) {
  const int side = model.input_size();
  const cv::Matx23d to_frame =
      crop_to_frame(centre_x(around), centre_y(around), span * std::max(around.width, around.height), roll, side);
  warp_into(image, to_frame, side, shrunk_, warped_);
  model.detect(warped_, scratch_);
  // The face in the middle of the crop, of about the candidate's size; the best score of those.
  const double expected = side / span;
  const FaceBox* best = nullptr;
  for (const FaceBox& f : scratch_) {
    const double off = std::hypot(centre_x(f) - side / 2.0, centre_y(f) - side / 2.0);
    const double ratio = f.width / expected;
    if (off > 0.35 * side || ratio < 0.5 || ratio > 2.0) continue;
    if (best == nullptr || f.confidence > best->confidence) best = &f;
  }
  if (best == nullptr) return false;
  in_crop = *best;
  face = map_face(*best, to_frame);
  return true;
}

bool FaceSearch::cascade_agrees(const cv::Mat& image, const FaceBox& face, double roll) {
  // The face about 45 px, from the cascade's 24 up, at few scales: 0.45 ms (96 px took 3 ms).
  constexpr int kSide = 72;
  const cv::Matx23d to_frame =
      crop_to_frame(centre_x(face), centre_y(face), 1.6 * std::max(face.width, face.height), roll, kSide);
  warp_into(image, to_frame, kSide, shrunk_, warped_);
  cv::cvtColor(warped_, grey_, cv::COLOR_BGR2GRAY);
  std::vector<cv::Rect> found;
  cascade_.detectMultiScale(grey_, found, 1.15, 3, 0, cv::Size(30, 30));
  return std::any_of(found.begin(), found.end(), [&](const cv::Rect& r) {
    return std::hypot(r.x + r.width / 2.0 - kSide / 2.0, r.y + r.height / 2.0 - kSide / 2.0) < 0.25 * kSide;
  });
}

namespace {

// Both models in one search: the front one for crops and faces above about 30 px of its input,
// the back one (better at small faces) on whole frames and tiles.
Detectors make_blazeface(const DetectorConfig& c) {
  auto front = std::make_unique<BlazeFaceDetector>(BlazeFaceConfig{c.in_data_dir(c.model_front)});
  std::unique_ptr<BlazeFaceDetector> back;
  if (!c.model_back.empty()) back = std::make_unique<BlazeFaceDetector>(BlazeFaceConfig{c.in_data_dir(c.model_back)});
  auto search = std::make_unique<FaceSearch>(std::move(front), std::move(back), c.search);
  Detectors d;
  d.roi = &search->front();
  d.full = std::move(search);
  return d;
}

const DetectorRegistry::Registrar registrar("blazeface", "MediaPipe's BlazeFace on OpenCV DNN", make_blazeface);

}  // namespace

}  // namespace facetrack::camera_face_detector
