// Rendered variants of the detection dev set, for bench/detect_quality.py: what the held-out photos
// have and the dev set lacks.
// - large: each photo with faces, at a third to two thirds of a 1920 x 1280 frame (so its faces
//   become small), on a dimmed, blurred photo without faces, with sensor noise;
// - dim: the same photo alone at 0.35 of its brightness, with noise;
// - roll: turned by -45, -30, +30 and +45 degrees (a tilted head);
// - the photos without faces in the large frame too (false faces in a big, dim photo).
// The labels move with the pixels; a turned label becomes the axis-aligned box around it, as the
// hand labels of tilted faces are. Seeded, so every run writes the same images.
//
// Usage: facetrack_bench_devset_variants LABELS_JSON PHOTO_DIR OUT_DIR (writes OUT_DIR/labels.json)
#include <yaml-cpp/yaml.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace {

using Box = std::array<double, 4>;  // left, top, width, height (px)

struct Photo {
  std::string file;
  std::vector<Box> faces, ignore;
};

std::vector<Box> boxes(const YAML::Node& n) {
  std::vector<Box> out;
  for (const auto& b : n) out.push_back({b[0].as<double>(), b[1].as<double>(), b[2].as<double>(), b[3].as<double>()});
  return out;
}

// The axis-aligned box around `b` mapped by the affine `m`.
Box mapped(const Box& b, const cv::Matx23d& m) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& [x, y] :
       {std::pair{b[0], b[1]}, {b[0] + b[2], b[1]}, {b[0], b[1] + b[3]}, {b[0] + b[2], b[1] + b[3]}}) {
    const double u = m(0, 0) * x + m(0, 1) * y + m(0, 2), v = m(1, 0) * x + m(1, 1) * y + m(1, 2);
    x0 = std::min(x0, u), y0 = std::min(y0, v), x1 = std::max(x1, u), y1 = std::max(y1, v);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

void add_noise(cv::Mat& img, double sigma) {
  cv::Mat n(img.size(), CV_16SC3), f;
  cv::randn(n, 0, sigma);
  img.convertTo(f, CV_16SC3);
  f += n;
  f.convertTo(img, CV_8UC3);
}

std::string json_boxes(const std::vector<Box>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    char t[96];
    std::snprintf(t, sizeof t, "%s[%.0f, %.0f, %.0f, %.0f]", i ? ", " : "", v[i][0], v[i][1], v[i][2], v[i][3]);
    s += t;
  }
  return s + "]";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: facetrack_bench_devset_variants LABELS_JSON PHOTO_DIR OUT_DIR\n");
    return 2;
  }
  const std::string dir = argv[2], out = argv[3];
  std::vector<Photo> photos;
  for (const auto& p : YAML::LoadFile(argv[1])["photos"])
    photos.push_back({p["file"].as<std::string>(), boxes(p["faces"]), boxes(p["ignore"])});
  std::vector<cv::Mat> empty_scenes;
  for (const auto& p : photos)
    if (p.faces.empty() && p.ignore.empty()) empty_scenes.push_back(cv::imread(dir + "/" + p.file));
  std::mt19937 rng(12);
  cv::setRNGSeed(12);
  std::ofstream labels(out + "/labels.json");
  labels << "{\"photos\": [\n";
  bool first = true;
  const auto write = [&](const std::string& name, const cv::Mat& img, const std::vector<Box>& faces,
                         const std::vector<Box>& ignore) {
    cv::imwrite(out + "/" + name, img, {cv::IMWRITE_JPEG_QUALITY, 92});
    labels << (first ? "" : ",\n") << "{\"file\": \"" << name << "\", \"faces\": " << json_boxes(faces)
           << ", \"ignore\": " << json_boxes(ignore) << "}";
    first = false;
  };
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int n = 0;
  for (const auto& p : photos) {
    const cv::Mat img = cv::imread(dir + "/" + p.file);
    if (img.empty()) {
      std::fprintf(stderr, "devset_variants: %s/%s is missing (scripts/fetch-data --devset)\n", dir.c_str(),
                   p.file.c_str());
      return 1;
    }
    const std::string stem = p.file.substr(0, p.file.rfind('.'));
    // large: the photo scaled to a third to two thirds of the frame's width, at a seeded place.
    {
      const cv::Size frame(1920, 1280);
      cv::Mat canvas;
      cv::resize(empty_scenes[static_cast<std::size_t>(n) % empty_scenes.size()], canvas, frame);
      cv::GaussianBlur(canvas, canvas, cv::Size(), 3.0);
      const double k = std::min((640 + 640 * unit(rng)) / img.cols, 1000.0 / img.rows);
      cv::Mat small;
      cv::resize(img, small, cv::Size(), k, k, k < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
      const int x = static_cast<int>(unit(rng) * (frame.width - small.cols));
      const int y = static_cast<int>(unit(rng) * (frame.height - small.rows));
      small.copyTo(canvas(cv::Rect(x, y, small.cols, small.rows)));
      canvas.convertTo(canvas, -1, 0.45, 0.0);
      add_noise(canvas, 4.0);
      const cv::Matx23d m(k, 0, x, 0, k, y);
      std::vector<Box> faces, ignore;
      for (const auto& b : p.faces) faces.push_back(mapped(b, m));
      for (const auto& b : p.ignore) ignore.push_back(mapped(b, m));
      write("large__" + stem + ".jpg", canvas, faces, ignore);
    }
    if (p.faces.empty()) {
      ++n;
      continue;
    }
    {
      cv::Mat dim;
      img.convertTo(dim, -1, 0.35, 0.0);
      add_noise(dim, 3.0);
      write("dim__" + stem + ".jpg", dim, p.faces, p.ignore);
    }
    for (const double deg : {-45.0, -30.0, 30.0, 45.0}) {
      const double a = deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
      const cv::Size size(static_cast<int>(std::abs(img.cols * c) + std::abs(img.rows * s)),
                          static_cast<int>(std::abs(img.cols * s) + std::abs(img.rows * c)));
      cv::Mat r = cv::getRotationMatrix2D(
          cv::Point2f(static_cast<float>(img.cols) / 2, static_cast<float>(img.rows) / 2), deg, 1.0);
      r.at<double>(0, 2) += (size.width - img.cols) / 2.0;
      r.at<double>(1, 2) += (size.height - img.rows) / 2.0;
      cv::Mat turned;
      cv::warpAffine(img, turned, r, size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(96, 96, 96));
      const cv::Matx23d m(r.at<double>(0, 0), r.at<double>(0, 1), r.at<double>(0, 2), r.at<double>(1, 0),
                          r.at<double>(1, 1), r.at<double>(1, 2));
      std::vector<Box> faces, ignore;
      for (const auto& b : p.faces) faces.push_back(mapped(b, m));
      for (const auto& b : p.ignore) ignore.push_back(mapped(b, m));
      write("roll" + std::to_string(static_cast<int>(deg)) + "__" + stem + ".jpg", turned, faces, ignore);
    }
    ++n;
  }
  labels << "\n]}\n";
  std::printf("%s: variants of %zu photos\n", out.c_str(), photos.size());
  return 0;
}
