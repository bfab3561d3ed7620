// A detector and a base backend that live in this test and register themselves through the
// registries, as a real one does from its own file: the config accepts them by name, the
// deployment takes the device's limits, and the driver core runs on the injected backend.
#include <gtest/gtest.h>

#include <algorithm>

#include <vector>

#include "dds_support.h"
#include "facetrack/app/deployment.h"
#include "facetrack/base_tilt_driver/driver.h"
#include "facetrack/camera_face_detector/pipeline.h"
#include "facetrack/emulators/emulator.h"

namespace bd = facetrack::base_tilt_driver;
namespace cf = facetrack::camera_face_detector;
namespace fa = facetrack::app;
namespace ft = facetrack::test;

namespace {

// Finds one face, always at the same place.
class FixedDetector : public cf::FaceDetector {
 public:
  void detect(const cv::Mat&, std::vector<cf::FaceBox>& faces) override {
    faces.assign(1, cf::FaceBox{100, 80, 40, 40, 0.9});
  }
  std::string name() const override { return "fixed"; }
};

const cf::DetectorRegistry::Registrar fixed_detector("fixed_test", "a test's fixed box", [](const cf::DetectorConfig&) {
  cf::Detectors d;
  d.full = std::make_unique<FixedDetector>();
  d.roi = d.full.get();
  return d;
});

// A base that records what it is told; its device allows 0.3 m/s in steps of 5 mm/s.
struct Recorded {
  std::vector<std::pair<double, double>> writes;
  int configured = 0, deactivated = 0;
};
Recorded recorded;

class RecordingBase : public bd::BaseBackend {
 public:
  void configure() override { ++recorded.configured; }
  void deactivate() override { ++recorded.deactivated; }
  bool read(std::int64_t, bd::BaseReading&) override { return true; }
  bool write(std::int64_t, double l, double r) override {
    recorded.writes.emplace_back(l, r);
    return true;
  }
  std::string describe() const override { return "recording base"; }
};

class RecordingOptions : public bd::BackendOptions<bd::BaseBackend> {
 public:
  void declare(facetrack::config::Fields& f) override {
    f.field("speed_limit", limit_, "m/s", facetrack::config::positive(), "the test device's limit");
  }
  bd::DeviceLimits limits() const override { return {limit_, 0.005}; }
  std::unique_ptr<bd::BaseBackend> open(const bd::BackendContext&) const override {
    return std::make_unique<RecordingBase>();
  }

 private:
  double limit_ = 0.3;
};

const bd::BaseRegistry::Registrar recording_base("recording_test", "a test's recording base",
                                                 [] { return std::make_shared<RecordingOptions>(); });

// An emulator that only names its port.
class NamedEmulator : public facetrack::emulators::Emulator {
 public:
  explicit NamedEmulator(std::string link) : link_(std::move(link)) {}
  std::string port() const override { return link_; }

 private:
  std::string link_;
};

const facetrack::emulators::EmulatorRegistry::Registrar named_emulator("recording_test", [](const std::string& link) {
  return std::make_unique<NamedEmulator>(link);
});

TEST(EmulatorRegistry, ATestEmulatorIsFoundByNameBesideTheRealOnes) {
  const auto& registry = facetrack::emulators::EmulatorRegistry::instance();
  EXPECT_EQ(registry.names(), (std::vector<std::string>{"create2", "dynamixel", "recording_test"}));
  const auto emulator = registry.make("recording_test", "/tmp/x");
  ASSERT_NE(emulator, nullptr);
  EXPECT_EQ(emulator->port(), "/tmp/x");
  EXPECT_EQ(registry.make("absent", "/tmp/x"), nullptr);
}

TEST(DetectorRegistry, ATestDetectorIsChosenByNameAndRunsInThePipeline) {
  const auto config = ft::config_from_yaml<cf::DetectorConfig>("kind: fixed_test\n");
  EXPECT_EQ(config.kind, "fixed_test");
  cf::FramePipeline pipeline(config, cf::CameraModel{});
  const cv::Mat frame(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_FALSE(pipeline.process(frame, 0.0).detected) << "the first frame picks the face";
  const cf::FaceMeasurement m = pipeline.process(frame, 0.033);
  ASSERT_TRUE(m.detected) << "the second confirms it (a detector without a second look believes its pick)";
  EXPECT_NEAR(m.width, 40.0, 1.0);
  const std::string e = ft::error_of([] { ft::config_from_yaml<cf::DetectorConfig>("kind: nope\n"); });
  EXPECT_NE(e.find("kind: must be one of blazeface, fixed_test, haar, lbp, got 'nope'"), std::string::npos) << e;
}

TEST(BaseRegistry, ATestBaseIsConfiguredByNameAndItsLimitsBindTheDriver) {
  fa::Deployment d = fa::load_deployment(
      ft::config_path("sim.yaml"),
      {"clock=realtime", "components.base_tilt_driver.base=recording_test",
       "components.base_tilt_driver.recording_test.speed_limit=0.25", "components.quantizer_robust_law.wheel_step=null",
       "components.tracking_controller.limits.v_max=0.2"});
  EXPECT_EQ(d.quantizer.wheel_step, 0.005) << "the device's step";
  EXPECT_EQ(d.driver.max_wheel_speed, 0.25) << "the device's limit, below the quantizer's 0.5";

  recorded = Recorded{};
  auto base = d.driver.open_base();
  auto tilt = d.driver.open_tilt();
  bd::DriverCore core(d.driver, *base, *tilt);
  EXPECT_EQ(recorded.configured, 1);
  EXPECT_EQ(core.command(0, {0.9, -0.9, 0.0}), bd::CommandOutcome::Beyond) << "beyond the device: refused";
  EXPECT_EQ(core.command(100000000, {0.25, -0.25, 0.0}), bd::CommandOutcome::Applied);
  ASSERT_EQ(recorded.writes.size(), 2u);
  EXPECT_EQ(recorded.writes[0], std::make_pair(0.0, 0.0));
  EXPECT_EQ(recorded.writes[1], std::make_pair(0.25, -0.25));
  core.shutdown(1);
  EXPECT_EQ(recorded.writes.back(), std::make_pair(0.0, 0.0));
  EXPECT_EQ(recorded.deactivated, 1);
}

}  // namespace

// The topic table's list of pipeline components (whose DDS permissions `facetrack keystore`
// writes) is the component registry's, and a component that reads a topic the table does not
// give it is refused at construction: the permissions could never drift from the code.
TEST(ComponentRegistry, IsThePipelineTheTopicTableGrants) {
  std::vector<std::string> registered = facetrack::app::component_names();
  std::vector<std::string> granted = facetrack::runtime::pipeline_components();
  std::sort(registered.begin(), registered.end());
  std::sort(granted.begin(), granted.end());
  EXPECT_EQ(registered, granted);
  for (const auto& name : granted) EXPECT_FALSE(facetrack::runtime::topics_read_by(name).empty()) << name;
}

namespace {
// A driver that also reads observations, which the table does not give it.
class NosyDriver : public facetrack::runtime::Component {
 public:
  explicit NosyDriver(const facetrack::runtime::RunContext& ctx) : Component("base_tilt_driver", ctx) {
    input<facetrack::msg::FaceObservation>();
  }
  void run() override {}
};
}  // namespace

TEST(ComponentRegistry, AComponentReadingATopicTheTableDoesNotGiveItIsRefused) {
  const auto ctx =
      facetrack::test::test_context(facetrack::test::test_domain(), facetrack::runtime::ClockMode::Lockstep, 1);
  EXPECT_EQ(facetrack::test::error_of([&] { NosyDriver nosy(ctx); }),
            "base_tilt_driver reads face_observation, which the topic table (topics.h) does not give it: its DDS "
            "permissions would refuse it");
}
