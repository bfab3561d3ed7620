// The cascade detectors and file sources on the real images scripts/fetch-data brings (never
// committed): astronaut.png from python3-skimage. Bad files get one line naming the path.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "facetrack/camera_face_detector/cascade.h"
#include "test_support.h"

namespace cf = facetrack::camera_face_detector;
namespace ft = facetrack::test;

namespace {

std::string data(const std::string& name) {
  const char* env = std::getenv("FACETRACK_DATA");
  const std::string dir = env ? env : ft::source_dir() + "/.cache/data";
  const std::string path = dir + "/" + name;
  if (!std::filesystem::exists(path)) ADD_FAILURE() << path << " is missing: run scripts/fetch-data";
  return path;
}

// Labelled by hand: the skin of the face, cheek to cheek and hairline to chin, in the 512 x 512 image.
const cf::FaceBox kAstronautFace{178, 68, 94, 114, 1.0};

class AstronautFace : public ::testing::TestWithParam<const char*> {};

TEST_P(AstronautFace, ExactlyOneFaceWhereTheLabelIs) {
  cf::CascadeDetector detector(GetParam());
  cf::FileSource source(data("astronaut.png"), false);
  cf::Frame frame;
  ASSERT_TRUE(source.next(frame));
  std::vector<cf::FaceBox> faces;
  detector.detect(frame.image, faces);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_GE(cf::iou(faces[0], kAstronautFace), 0.5) << faces[0].left << "," << faces[0].top << " " << faces[0].width;
  EXPECT_GT(faces[0].confidence, 0.5);
  EXPECT_FALSE(source.next(frame)) << "an image without looping is one frame";
}

INSTANTIATE_TEST_SUITE_P(Detectors, AstronautFace, ::testing::Values("haar", "lbp"));

TEST(Detector, EmptyOrOddFramesAreSkippedNotACrash) {
  cf::CascadeDetector detector("haar");
  std::vector<cf::FaceBox> faces{{1, 1, 1, 1, 1}};
  detector.detect(cv::Mat(), faces);
  EXPECT_TRUE(faces.empty());
  detector.detect(cv::Mat(10, 10, CV_8UC4, cv::Scalar(0)), faces);  // 4 channels: not a camera frame
  EXPECT_TRUE(faces.empty());
  detector.detect(cv::Mat(2, 2, CV_8UC3, cv::Scalar(0)), faces);  // tiny
  EXPECT_TRUE(faces.empty());
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(Detector, BadFilesAreOneLineNamingThePath) {
  const std::string dir = ft::fresh_dir("files");
  EXPECT_EQ(error_of([&] { cf::FileSource(dir + "/absent.png"); }), dir + "/absent.png: no such file");
  const std::string junk_png = ft::write_file(dir, "junk.png", "this is not a png");
  EXPECT_EQ(error_of([&] { cf::FileSource(junk_png, false); }), junk_png + ": not a readable image");
  const std::string junk_avi = ft::write_file(dir, "junk.avi", std::string(4096, 'x'));
  const std::string e = error_of([&] { cf::FileSource(junk_avi, false); });
  EXPECT_EQ(e.rfind(junk_avi + ": ", 0), 0u) << e;
  EXPECT_EQ(error_of([&] { cf::CascadeDetector("haar", dir + "/none.xml"); }),
            dir + "/none.xml: haar cascade not found (apt-get install opencv-data, or set cascade)");
  const std::string junk_xml = ft::write_file(dir, "junk.xml", "<opencv_storage></opencv_storage>");
  EXPECT_EQ(error_of([&] { cf::CascadeDetector("lbp", junk_xml); }), junk_xml + ": not an OpenCV lbp cascade");
  EXPECT_EQ(error_of([&] { cf::CascadeDetector("dnn"); }), "unknown cascade 'dnn' (haar, lbp)");
}

TEST(DetectCommand, PrintsJsonLinesAndASummary) {
  const ft::ProcessResult r = ft::run_facetrack({"detect", data("astronaut.png"), "--detector", "lbp", "--json"}, 60);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("{\"frame\": 0, \"ms\": "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("{\"summary\": {\"detector\": \"lbp\", \"frames\": 1, \"frames_with_face\": 1"),
            std::string::npos) << r.output;
  const ft::ProcessResult bad = ft::run_facetrack({"detect", "/nonexistent/face.png"}, 60);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.output, "facetrack: /nonexistent/face.png: no such file\n");
}

}  // namespace
