// The cascade detectors and file sources on the real images scripts/fetch-data brings (never
// committed): astronaut.png from python3-skimage. Bad files get one line naming the path.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

#include "facetrack/camera_face_detector/blazeface.h"
#include "facetrack/camera_face_detector/cascade.h"
#include "facetrack/camera_face_detector/pipeline.h"
#include "facetrack/camera_face_detector/search.h"
#include "facetrack/camera_face_detector/tracker.h"
#include "test_support.h"

namespace cf = facetrack::camera_face_detector;
namespace ft = facetrack::test;
using facetrack::test::error_of;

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

// The faces `detector` finds in astronaut.png, read as a one-frame image source.
std::vector<cf::FaceBox> astronaut_faces(cf::FaceDetector& detector) {
  cf::FileSource source(data("astronaut.png"), false);
  cf::Frame frame;
  std::vector<cf::FaceBox> faces;
  if (!source.next(frame)) {
    ADD_FAILURE() << "astronaut.png gave no frame";
    return faces;
  }
  detector.detect(frame.image, faces);
  EXPECT_FALSE(source.next(frame)) << "an image without looping is one frame";
  return faces;
}

TEST_P(AstronautFace, ExactlyOneFaceWhereTheLabelIs) {
  cf::CascadeDetector detector(GetParam());
  const std::vector<cf::FaceBox> faces = astronaut_faces(detector);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_GE(cf::iou(faces[0], kAstronautFace), 0.5) << faces[0].left << "," << faces[0].top << " " << faces[0].width;
  EXPECT_GT(faces[0].confidence, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Detectors, AstronautFace, ::testing::Values("haar", "lbp"));

TEST(BlazeFace, TheAstronautsFaceWithTheFrontModel) {
  cf::BlazeFaceDetector detector({data("face_detection_front_128x128_barracuda.onnx")});
  EXPECT_EQ(detector.input_size(), 128) << "read from the model";
  const std::vector<cf::FaceBox> faces = astronaut_faces(detector);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_GE(cf::iou(faces[0], kAstronautFace), 0.5);
  cf::BlazeFaceDetector back({data("face_detection_back_256x256_barracuda.onnx")});
  EXPECT_EQ(back.input_size(), 256);
}

cf::DetectorConfig blazeface();

// The astronaut's photo scaled by `scale` into a dim, noisy w x h frame at (x, y); the label
// moves with it.
cv::Mat astronaut_in_frame(int w, int h, double scale, int x, int y, cf::FaceBox& label) {
  const cv::Mat photo = cv::imread(data("astronaut.png"));
  cv::Mat frame(h, w, CV_8UC3, cv::Scalar(70, 90, 60)), small;
  cv::resize(photo, small, cv::Size(), scale, scale, cv::INTER_AREA);
  small.copyTo(frame(cv::Rect(x, y, small.cols, small.rows)));
  frame.convertTo(frame, -1, 0.5, 0.0);
  cv::Mat noise(frame.size(), CV_8UC3);
  cv::randu(noise, 0, 8);
  frame += noise;
  label = {x + kAstronautFace.left * scale, y + kAstronautFace.top * scale, kAstronautFace.width * scale,
           kAstronautFace.height * scale, 1.0};
  return frame;
}

// A small face in a large, non-square, dim frame: found by the tiles, and its box fits (a
// whole-frame box of it in the back model's input is off by up to 1.7 times; the second look on
// a crop is not). Swept over face sizes and places, seeded.
TEST(FaceSearch, ASmallFaceInALargeNonSquareFrameGetsABoxThatFits) {
  const cf::Detectors d = cf::DetectorRegistry::instance().make(blazeface());
  std::mt19937 rng(3);
  for (const double face : {40.0, 60.0, 120.0}) {
    const double scale = face / kAstronautFace.width;
    const int x = std::uniform_int_distribution<int>(0, 1920 - static_cast<int>(512 * scale))(rng);
    const int y = std::uniform_int_distribution<int>(0, 1080 - static_cast<int>(512 * scale))(rng);
    cf::FaceBox label;
    const cv::Mat frame = astronaut_in_frame(1920, 1080, scale, x, y, label);
    std::vector<cf::FaceBox> faces;
    d.full->detect(frame, faces);
    ASSERT_EQ(faces.size(), 1u) << face << " px at " << x << "," << y;
    EXPECT_GE(cf::iou(faces[0], label), 0.65)
        << face << " px: " << faces[0].left << "," << faces[0].top << " " << faces[0].width << "x" << faces[0].height;
    EXPECT_NEAR(faces[0].width / label.width, 1.0, 0.2) << face << " px";
  }
}

// A head rolled by up to 45 degrees either way: found (the upright models take about 30), with
// its roll read from the eyes.
TEST(FaceSearch, ARolledHeadIsFoundAndItsRollMeasured) {
  const cf::Detectors d = cf::DetectorRegistry::instance().make(blazeface());
  const cv::Mat photo = cv::imread(data("astronaut.png"));
  const cv::Point2f centre(static_cast<float>(kAstronautFace.left + kAstronautFace.width / 2),
                           static_cast<float>(kAstronautFace.top + kAstronautFace.height / 2));
  const double upright = [&] {
    std::vector<cf::FaceBox> faces;
    d.full->detect(photo, faces);
    return faces.empty() ? 0.0 : cf::roll_of(faces[0]);
  }();
  for (const double deg : {-45.0, -30.0, 30.0, 45.0}) {
    cv::Mat turned;
    cv::warpAffine(photo, turned, cv::getRotationMatrix2D(centre, deg, 1.0), photo.size(), cv::INTER_LINEAR,
                   cv::BORDER_REPLICATE);
    std::vector<cf::FaceBox> faces;
    d.full->detect(turned, faces);
    ASSERT_EQ(faces.size(), 1u) << deg << " degrees";
    const cf::FaceBox& f = faces[0];
    EXPECT_NEAR(f.left + f.width / 2, centre.x, 12.0) << deg;
    EXPECT_NEAR(f.top + f.height / 2, centre.y, 12.0) << deg;
    // OpenCV turns counter-clockwise for a positive angle; roll_of is clockwise on screen.
    EXPECT_NEAR((cf::roll_of(f) - upright) * 180.0 / M_PI, -deg, 8.0);
  }
}

TEST(BlazeFace, AFileThatIsNotTheModelIsRefusedNamingWhatWasExpected) {
  const std::string dir = ft::fresh_dir("model");
  EXPECT_EQ(error_of([&] { cf::BlazeFaceDetector({dir + "/none.onnx"}); }),
            dir + "/none.onnx: BlazeFace model not found (scripts/fetch-data fetches it)");
  const std::string junk = ft::write_file(dir, "junk.onnx", "not a model");
  EXPECT_EQ(error_of([&] { cf::BlazeFaceDetector({junk}); }), junk + ": not a loadable ONNX model");
}

// A valid ONNX model of the wrong shape: one Relu from a 1x128x128x3 input to one output. Written
// as protobuf bytes (ModelProto: ir_version 1, graph 7, opset_import 8).
std::string relu_onnx() {
  const auto varint = [](std::uint64_t v) {
    std::string out;
    do {
      out += static_cast<char>((v & 0x7F) | (v > 0x7F ? 0x80 : 0));
      v >>= 7;
    } while (v != 0);
    return out;
  };
  const auto field = [&](int number, const std::string& bytes) {  // length-delimited
    return varint(static_cast<std::uint64_t>(number) << 3 | 2) + varint(bytes.size()) + bytes;
  };
  const auto integer = [&](int number, std::uint64_t v) {
    return varint(static_cast<std::uint64_t>(number) << 3) + varint(v);
  };
  const auto value_info = [&](const std::string& name) {
    std::string shape;
    for (int d : {1, 128, 128, 3}) shape += field(1, integer(1, static_cast<std::uint64_t>(d)));
    const std::string tensor = integer(1, 1) + field(2, shape);  // elem_type FLOAT
    return field(1, name) + field(2, field(1, tensor));
  };
  const std::string node = field(1, "x") + field(2, "y") + field(3, "relu") + field(4, "Relu");
  const std::string graph = field(1, node) + field(2, "g") + field(11, value_info("x")) + field(12, value_info("y"));
  return integer(1, 7) + field(7, graph) + field(8, field(1, "") + integer(2, 11));
}

TEST(BlazeFace, AModelOfTheWrongShapeIsRefusedNamingWhatWasExpected) {
  const std::string dir = ft::fresh_dir("model_shape");
  const std::string path = ft::write_file(dir, "relu.onnx", relu_onnx());
  EXPECT_EQ(error_of([&] { cf::BlazeFaceDetector({path}); }),
            path +
                ": expected BlazeFace: a square RGB input (128 or 256) and outputs 1x512x1, 1x384x1, "
                "1x512x16, 1x384x16 (896 anchors); this model has 1 output(s)");
}

// The camera's own detectors, as the registry makes them: the whole-frame search over both models
// for full frames and second looks, the front model for crops. calls() counts the front model's
// network runs.
struct Detectors {
  cf::Detectors made = cf::DetectorRegistry::instance().make(blazeface());
  cf::FaceDetector& full = *made.full;
  cf::FaceDetector& roi = *made.roi;
  cf::BlazeFaceDetector& front = dynamic_cast<cf::FaceSearch&>(full).front();
  int calls() const { return static_cast<int>(front.calls()); }
};

// The astronaut walking toward the camera and sideways in a 320 x 240 frame: her face grows from
// 33 to 52 px over 200 frames (6.7 s at 30 fps). Returns the frame and the true scale.
cv::Mat approaching_astronaut(const cv::Mat& photo, int k, double& scale) {
  scale = 0.35 * (1 + 0.003 * k);
  const double dx = 25.0 * std::sin(k / 30.0);
  const cv::Mat m = (cv::Mat_<double>(2, 3) << scale, 0, 160 - 225 * scale + dx, 0, scale, 120 - 125 * scale);
  cv::Mat frame;
  cv::warpAffine(photo, frame, m, cv::Size(320, 240));
  return frame;
}

TEST(Tracker, FlowCarriesTheFaceBetweenDetectionsAndFollowsItsSize) {
  Detectors d;
  cf::FaceTracker tracker({}, d.full, d.roi);
  const cv::Mat photo = cv::imread(data("astronaut.png"));
  ASSERT_FALSE(photo.empty());
  std::vector<double> width(200), scales(200);
  int by_flow = 0;
  for (int k = 0; k < 200; ++k) {
    const cv::Mat frame = approaching_astronaut(photo, k, scales[static_cast<std::size_t>(k)]);
    const double scale = scales[static_cast<std::size_t>(k)];
    const int calls = d.calls();
    const cf::TrackResult r = tracker.update(frame, k / 30.0);
    ASSERT_LE(d.calls() - calls, 1) << "frame " << k << ": the network ran twice";
    // Frame 0 picks the face, and frame 1's second look starts the track.
    ASSERT_EQ(r.measured, k > 0) << "frame " << k;
    if (k == 0) continue;
    if (r.by == cf::Measured::Flow) ++by_flow;
    const cf::FaceBox truth{178 * scale + 160 - 225 * scale + 25.0 * std::sin(k / 30.0), 68 * scale + 120 - 125 * scale,
                            94 * scale, 114 * scale, 1.0};
    EXPECT_GE(cf::iou(r.box, truth), 0.6) << "frame " << k;
    width[static_cast<std::size_t>(k)] = r.box.width;
  }
  // Frame 0 searches the whole frame and frame 1 looks again at the face it picked, on a crop; at
  // the periodic search (frame 150, which keeps flow's box) frame 151 measures the face again on a
  // crop. The network runs on 4 of 200.
  EXPECT_EQ(d.calls(), 4);
  EXPECT_EQ(by_flow, 197);
  // On flow alone (frames 30 to 149, once the box filter has settled) the box grows as the face
  // does: by 33% here.
  EXPECT_NEAR((width[149] / width[30]) / (scales[149] / scales[30]), 1.0, 0.03);
}

TEST(Tracker, WithoutFlowTheDetectorSearchesAroundTheFaceOnEveryFrame) {
  Detectors d;
  cf::TrackerConfig config;
  config.flow = false;
  config.redetect_every = 15;
  cf::FaceTracker tracker(config, d.full, d.roi);
  const cv::Mat photo = cv::imread(data("astronaut.png"));
  for (int k = 0; k < 60; ++k) {
    double scale = 0.0;
    const cf::TrackResult r = tracker.update(approaching_astronaut(photo, k, scale), k / 30.0);
    ASSERT_EQ(r.measured, k > 0) << "frame " << k << " (frame 0 picks, frame 1 starts the track)";
    if (k == 0) continue;
    EXPECT_EQ(r.by, cf::Measured::Detector);
    EXPECT_EQ(r.full_frame, k % 15 == 0) << "frame " << k;
  }
  EXPECT_EQ(d.calls(), 60);
}

// The player's face, labelled by hand in the 548 x 342 photo. Full-frame Haar also reports a
// large box over his hair and the crowd: the tracker must not take it.
const cf::FaceBox kMessiFace{219, 92, 38, 42, 1.0};

TEST(Tracker, LocksOntoThePlayerAndStaysThroughSmallShifts) {
  Detectors d;
  cf::FaceTracker tracker({}, d.full, d.roi);
  const cv::Mat photo = cv::imread(data("messi5.jpg"));
  ASSERT_FALSE(photo.empty());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> shift(-4.0, 4.0);
  std::int32_t id = -1;
  for (int k = 0; k < 100; ++k) {
    const double dx = k == 0 ? 0 : shift(rng), dy = k == 0 ? 0 : shift(rng);
    cv::Mat moved;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
    cv::warpAffine(photo, moved, m, photo.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    const cf::TrackResult r = tracker.update(moved, k / 30.0);
    ASSERT_EQ(r.tracking, k > 0) << "frame " << k << " (frame 0 picks, frame 1 starts the track)";
    if (k == 0) continue;
    if (k == 1) id = r.track_id;
    ASSERT_EQ(r.track_id, id) << "frame " << k << ": the tracker changed person";
    cf::FaceBox label = kMessiFace;
    label.left += dx;
    label.top += dy;
    EXPECT_GE(cf::iou(r.box, label), 0.5) << "frame " << k;
  }
}

TEST(Tracker, FollowsMegamindThroughTheClip) {
  Detectors d;
  cf::FaceTracker tracker({}, d.full, d.roi);
  cf::FileSource clip(data("Megamind.avi"), false);
  cf::Frame frame;
  int frames = 0, measured = 0, switches = 0;
  std::int32_t last = -1;
  while (clip.next(frame)) {
    const int calls = d.calls();
    const cf::TrackResult r = tracker.update(frame.image, frames / 23.98);
    ASSERT_LE(d.calls() - calls, 1) << "frame " << frames << ": the network ran twice";
    ++frames;
    if (r.measured) ++measured;
    if (r.tracking && last >= 0 && r.track_id != last) ++switches;
    if (r.tracking) last = r.track_id;
  }
  EXPECT_EQ(frames, 270);
  EXPECT_GE(measured, 0.95 * frames) << measured << " of " << frames;
  EXPECT_LE(switches, 2);
  RecordProperty("megamind_measured", std::to_string(measured));
  RecordProperty("megamind_switches", std::to_string(switches));
  RecordProperty("megamind_network_calls", std::to_string(d.calls()));
  EXPECT_LT(d.calls(), frames / 10) << "flow carries the face on most frames";
}

cf::DetectorConfig blazeface() {
  cf::DetectorConfig c;
  c.data_dir = data("").substr(0, data("").size() - 1);
  return c;
}

// A camera that is missing (or busy): no face, a one-line error naming the device, retried.
TEST(Camera, AMissingCameraMeansNoFaceAndAnError) {
  cf::CaptureSource camera("camera", "/dev/video99", cf::CameraModel{}, 30.0, blazeface());
  EXPECT_EQ(camera.error(), "camera /dev/video99: cannot open (missing, or busy in another program)");
  for (int k = 0; k < 3; ++k) {
    const cf::FaceMeasurement m = camera.observe(static_cast<std::int64_t>(k) * 1500000000LL, {});
    EXPECT_FALSE(m.detected);
  }
  EXPECT_FALSE(camera.error().empty());
}

// The whole loop with the camera missing: the camera participant is DEGRADED with the device
// named in ComponentStatus, it publishes "no face", and nothing moves.
TEST(Camera, AMissingCameraDegradesTheParticipantAndTheRobotStaysStill) {
  const std::string dir =
      ft::run_config("run", ft::source_dir() + "/config/sim.yaml", "camera_missing",
                     {"clock=realtime", "duration=5", "components.camera_face_detector.source=camera",
                      "components.camera_face_detector.input=/dev/video99"});
  // Each retry to open the device takes OpenCV's probing of its backends: under ASan and a loaded
  // machine, 16 frames came in 2.5 s (30 fps without).
  const ft::Csv obs = ft::read_csv(dir + "/face_observation.csv");
  ASSERT_GT(obs.rows, 20u);
  for (double d : obs["detected"]) ASSERT_EQ(d, 0.0);
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  ASSERT_GT(cmd.rows, 20u);
  for (const char* c : {"v", "w", "w_t"})
    for (double x : cmd[c]) ASSERT_EQ(x, 0.0) << c;
  const ft::Csv wheels = ft::read_csv(dir + "/wheel_command.csv");
  for (const char* c : {"left_steps", "right_steps", "tilt_steps"})
    for (double x : wheels[c]) ASSERT_EQ(x, 0.0) << c;
  const std::string status = ft::read_file(dir + "/component_status_camera_face_detector.csv");
  EXPECT_NE(status.find(",4,"), std::string::npos) << "COMPONENT_DEGRADED (4) while the camera is missing\n" << status;
  EXPECT_NE(status.find("\"camera /dev/video99: cannot open (missing, or busy in another program)\""),
            std::string::npos)
      << status;
}

// Frames the pipeline cannot use are skipped and counted, never a crash.
TEST(Camera, OddFramesAreSkippedAndCounted) {
  cf::FramePipeline pipeline(blazeface(), cf::CameraModel{});  // 320 x 240
  EXPECT_FALSE(pipeline.process(cv::Mat(), 0.0).detected);
  EXPECT_FALSE(pipeline.process(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), 0.1).detected);   // wrong size
  EXPECT_FALSE(pipeline.process(cv::Mat(240, 320, CV_16UC3, cv::Scalar(0)), 0.3).detected);  // 16 bit
  EXPECT_FALSE(pipeline.process(cv::Mat(240, 320, CV_8UC2, cv::Scalar(0)), 0.3).detected);   // 2 channels
  EXPECT_FALSE(pipeline.process(cv::Mat(0, 320, CV_8UC1), 0.3).detected);                    // empty grey
  EXPECT_EQ(pipeline.skipped(), 5u);
  EXPECT_EQ(pipeline.skip_reason(), "empty frame");
  pipeline.process(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), 0.35);
  EXPECT_EQ(pipeline.skip_reason(), "640x480 frame; the camera is 320x240");
  pipeline.process(cv::Mat(240, 320, CV_16UC3, cv::Scalar(0)), 0.36);
  EXPECT_EQ(pipeline.skip_reason(), "3-channel frame of 16-bit samples; the camera takes 8-bit grey, BGR or BGRA");
  EXPECT_EQ(pipeline.skipped(), 7u);
  cv::Mat astronaut = cv::imread(data("astronaut.png"));
  cv::resize(astronaut, astronaut, cv::Size(320, 240));
  // A new face takes two frames: one picks it, the next one's second look starts the track.
  EXPECT_FALSE(pipeline.process(astronaut, 0.4).detected);
  const cf::FaceMeasurement m = pipeline.process(astronaut, 0.43);
  EXPECT_TRUE(m.detected) << "a usable frame after odd ones is processed";
  EXPECT_EQ(pipeline.skipped(), 7u);
  // A camera that delivers grey or BGRA frames: converted, and the face is still found.
  cv::Mat grey, bgra;
  cv::cvtColor(astronaut, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(astronaut, bgra, cv::COLOR_BGR2BGRA);
  for (const cv::Mat* f : {&grey, &bgra}) {
    cf::FramePipeline fresh(blazeface(), cf::CameraModel{});
    fresh.process(*f, 0.5);
    const cf::FaceMeasurement c = fresh.process(*f, 0.53);
    EXPECT_TRUE(c.detected) << f->channels() << " channels";
    EXPECT_EQ(fresh.skipped(), 0u);
    EXPECT_NEAR(c.x_i.x(), m.x_i.x(), 10.0) << f->channels() << " channels";
  }
  // X_i with the paper's signs: the astronaut's face is left of centre and above it.
  EXPECT_LT(m.x_i.x(), 0.0);
  EXPECT_GT(m.x_i.y(), 0.0);
  EXPECT_NEAR(m.x_i.z(), m.width, 1e-9);
}

// The cat the render scenario holds beside the face (Render.ACatBesideTheFaceIsNeverTracked), seen
// alone from the robot's start: BlazeFace's cheap pass takes it for a face, and the second look
// the tracker takes before a new track refuses it, as the whole search does.
TEST(FaceSearch, TheRenderScenariosCatIsACandidateButNotAFace) {
  cf::PersonConfig person;
  person.start = {0.2, 1.6, 1.5};
  cf::RenderConfig render;
  render.background = data("messi5.jpg");
  render.background_crop = {0, 230, 200, 112};
  render.face = data("astronaut.png");
  render.companion = data("cat.jpg");
  render.companion_width = 0.8;
  render.companion_offset = 0.5;
  render.face_hidden_from = 0.0;
  render.face_hidden_until = 100.0;
  cf::RenderSource source(cf::CameraModel{}, {}, person, render, blazeface());
  const cf::Detectors d = cf::DetectorRegistry::instance().make(blazeface());
  int candidates = 0;
  for (const double turn : {-0.1, 0.0, 0.1}) {  // the robot turned a little either way
    facetrack::model::RobotPose pose{};
    pose.theta = turn;
    source.render(1.0, pose);
    std::vector<cf::FaceBox> faces;
    d.full->coarse(*source.frame(), faces, true);
    for (const cf::FaceBox& f : faces) {
      ++candidates;
      cf::FaceBox confirmed;
      EXPECT_FALSE(d.full->confirm(*source.frame(), f, confirmed))
          << "turn " << turn << ": a cat confirmed at " << f.left << "," << f.top << " (" << confirmed.confidence
          << ")";
    }
    d.full->detect(*source.frame(), faces);
    EXPECT_TRUE(faces.empty()) << "turn " << turn;
  }
  EXPECT_GE(candidates, 1) << "the cat was never a candidate: the test would show nothing";
}

// The render source's sensor effects, each against the clean frame of the same pose.
TEST(Render, SensorEffectsDimBlurAndAddNoise) {
  const auto frame_with = [&](double brightness, double blur, double noise) {
    cf::RenderConfig rc;
    rc.background = data("messi5.jpg");
    rc.face = data("astronaut.png");
    rc.brightness = brightness, rc.blur = blur, rc.noise = noise;
    cf::RenderSource source(cf::CameraModel{}, {}, cf::PersonConfig{}, rc, blazeface());
    cv::setRNGSeed(3);
    source.render(0.0, {});
    cv::Mat grey;
    cv::cvtColor(*source.frame(), grey, cv::COLOR_BGR2GRAY);
    return grey;
  };
  const cv::Mat clean = frame_with(1.0, 0.0, 0.0);
  EXPECT_NEAR(cv::mean(frame_with(0.5, 0.0, 0.0))[0] / cv::mean(clean)[0], 0.5, 0.01);
  const auto sharpness = [](const cv::Mat& m) {
    cv::Mat lap;
    cv::Laplacian(m, lap, CV_32F);
    cv::Scalar mean, std;
    cv::meanStdDev(lap, mean, std);
    return std[0];
  };
  EXPECT_LT(sharpness(frame_with(1.0, 1.5, 0.0)), 0.5 * sharpness(clean));
  cv::Mat diff;
  cv::Mat(frame_with(1.0, 0.0, 8.0)).convertTo(diff, CV_32F);
  cv::Mat c32;
  clean.convertTo(c32, CV_32F);
  cv::Scalar mean, std;
  cv::meanStdDev(diff - c32, mean, std);
  EXPECT_NEAR(mean[0], 0.0, 0.5);
  // Independent noise per channel, seen through the grey weights (0.299, 0.587, 0.114).
  EXPECT_NEAR(std[0], 8.0 * std::sqrt(0.299 * 0.299 + 0.587 * 0.587 + 0.114 * 0.114), 0.3);
}

TEST(Detector, EmptyOrOddFramesAreSkippedNotACrash) {
  cf::CascadeDetector detector("haar");
  std::vector<cf::FaceBox> faces{{1, 1, 1, 1, 1}};
  detector.detect(cv::Mat(), faces);
  EXPECT_TRUE(faces.empty());
  detector.detect(cv::Mat(10, 10, CV_8UC4, cv::Scalar(0)), faces);  // 4 channels: not a camera frame
  EXPECT_TRUE(faces.empty());
  detector.detect(cv::Mat(2, 2, CV_8UC3, cv::Scalar(0)), faces);  // tiny
  EXPECT_TRUE(faces.empty());
  // The whole-frame search too, and its second look.
  const cf::Detectors search = cf::DetectorRegistry::instance().make(blazeface());
  for (const cv::Mat& odd : {cv::Mat(), cv::Mat(10, 10, CV_8UC4, cv::Scalar(0)), cv::Mat(2, 2, CV_8UC3, cv::Scalar(0)),
                             cv::Mat(1, 3000, CV_8UC3, cv::Scalar(0))}) {
    faces.assign(1, cf::FaceBox{1, 1, 1, 1, 1});
    search.full->detect(odd, faces);
    EXPECT_TRUE(faces.empty()) << odd.cols << "x" << odd.rows;
    cf::FaceBox f;
    EXPECT_FALSE(search.full->confirm(odd, cf::FaceBox{0, 0, 1, 1, 1}, f));
  }
}

TEST(Detector, BadFilesAreOneLineNamingThePath) {
  const std::string dir = ft::fresh_dir("files");
  EXPECT_EQ(error_of([&] { cf::FileSource(dir + "/absent.png"); }), dir + "/absent.png: no such file");
  const std::string junk_png = ft::write_file(dir, "junk.png", "this is not a png");
  EXPECT_EQ(error_of([&] { cf::FileSource(junk_png, false); }), junk_png + ": not a readable image");
  const std::string huge = dir + "/huge.png";
  ASSERT_TRUE(cv::imwrite(huge, cv::Mat(4, 8193, CV_8UC3, cv::Scalar(0))));
  EXPECT_EQ(error_of([&] { cf::FileSource(huge, false); }),
            huge + ": 8193x4 px, larger than 8192 px on a side (scale it down first)");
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
            std::string::npos)
      << r.output;
  const ft::ProcessResult tracked =
      ft::run_facetrack({"detect", data("Megamind.avi"), "--detector", "blazeface", "--track", "--json"}, 120);
  EXPECT_EQ(tracked.exit_code, 0);
  EXPECT_NE(tracked.output.find("\"track_id\": 1, \"faces\": [{"), std::string::npos);
  EXPECT_NE(tracked.output.find("\"frames\": 270"), std::string::npos)
      << tracked.output.substr(tracked.output.size() - 300);
  // The player's face in messi5 is 38 px of 548: the front model alone misses it, the back one
  // (tried when the front one finds nothing, as in the camera participant) finds it.
  const ft::ProcessResult small =
      ft::run_facetrack({"detect", data("messi5.jpg"), "--detector", "blazeface", "--json"}, 60);
  EXPECT_EQ(small.exit_code, 0) << small.output;
  EXPECT_NE(small.output.find("\"frames\": 1, \"frames_with_face\": 1"), std::string::npos) << small.output;
  const ft::ProcessResult front =
      ft::run_facetrack({"detect", data("messi5.jpg"), "--model", data("face_detection_front_128x128_barracuda.onnx"),
                         "--detector", "blazeface", "--json"},
                        60);
  EXPECT_NE(front.output.find("\"frames\": 1, \"frames_with_face\": 0"), std::string::npos) << front.output;
  const ft::ProcessResult bad = ft::run_facetrack({"detect", "/nonexistent/face.png"}, 60);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.output, "facetrack: /nonexistent/face.png: no such file\n");
}

}  // namespace
