// The deployment's config: one declaration per component reads, prints and lists its keys;
// config/sim.yaml documents every key; printing and reading back gives the same config; and the
// shared facts are derived once, with the driver never allowing more than the device or the
// quantizer.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <random>
#include <sstream>

#include "facetrack/app/deployment.h"
#include "facetrack/runtime/config_schema.h"
#include "test_support.h"

namespace fa = facetrack::app;
namespace fc = facetrack::config;
namespace ft = facetrack::test;

namespace {

std::string printed(const fa::Deployment& d) {
  std::ostringstream out;
  fa::print_deployment(out, d);
  return out.str();
}

// A ConfigSite that says every key is absent and refuses with "<section>.<key>: <rule>".
fa::ConfigSite no_file() {
  fa::ConfigSite site;
  site.present = [](const std::string&, const char*) { return false; };
  site.fail = [](const std::string& section, const char* key, const std::string& rule) {
    throw fc::ConfigError(section + "." + key + ": " + rule);
  };
  return site;
}

TEST(ConfigSchema, SimYamlDocumentsEveryKey) {
  fa::Deployment d;
  std::vector<std::string> keys;
  fc::KeyLister lister(keys);
  fa::declare(lister, d);
  ASSERT_GT(keys.size(), 100u);
  const YAML::Node sim = YAML::LoadFile(ft::config_path("sim.yaml"));
  std::vector<std::string> missing;
  for (const std::string& key : keys) {
    YAML::Node n = YAML::Clone(sim);
    std::stringstream parts(key);
    bool found = true;
    for (std::string part; found && std::getline(parts, part, '.');) {
      const YAML::Node next = n[part];
      found = next.IsDefined();
      n.reset(next);
    }
    if (!found) missing.push_back(key);
  }
  EXPECT_TRUE(missing.empty()) << "config/sim.yaml does not document: " << ::testing::PrintToString(missing);
}

TEST(ConfigSchema, PrintingAndReadingBackGivesTheSameConfig) {
  const fa::Deployment d = fa::load_deployment(ft::config_path("sim.yaml"), {});
  const std::string once = printed(d);
  const std::string file = ft::write_file(ft::fresh_dir("show"), "shown.yaml", once);
  EXPECT_EQ(printed(fa::load_deployment(file, {})), once);
}

// The shortest decimal that reads back exactly, over a seeded sweep of magnitudes.
TEST(ConfigSchema, NumbersPrintExactly) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-12, 12);
  for (int i = 0; i < 10000; ++i) {
    const double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    ASSERT_EQ(std::stod(fc::exact_number(v)), v) << fc::exact_number(v);
  }
  EXPECT_EQ(fc::exact_number(0.1), "0.1");
  EXPECT_EQ(fc::exact_number(294.0), "294");
}

TEST(SharedFacts, AreCopiedToEveryComponentThatNeedsThem) {
  fa::Deployment d;
  d.geometry.wheel_base = 0.3;
  d.geometry.robot.camera_offset = 0.07;
  d.camera.intrinsics.fx = 500.0;
  d.controller.desired = {5.0, -3.0, 50.0};
  d.controller.limits.tilt_min = -0.4;
  d.controller.limits.tilt_max = 0.8;
  d.controller.limits.v_max = 0.4;
  d.camera_component.rate = 25.0;
  fa::derive_shared_facts(d, no_file());
  EXPECT_EQ(d.controller.limits.wheel_base, 0.3);
  EXPECT_EQ(d.quantizer.wheel_base, 0.3);
  EXPECT_EQ(d.driver.context.wheel_base, 0.3);
  EXPECT_EQ(d.controller.model.camera_offset, 0.07);
  EXPECT_EQ(d.controller.model.intrinsics.fx, 500.0);
  EXPECT_EQ(d.camera_component.camera.intrinsics.fx, 500.0);
  EXPECT_EQ(d.camera_component.desired, d.controller.desired) << "the overlay draws the controller's X_f";
  EXPECT_EQ(d.driver.context.tilt_min, -0.4);
  EXPECT_EQ(d.driver.context.tilt_max, 0.8);
  EXPECT_DOUBLE_EQ(d.controller.period, 1.0 / 25.0);
  EXPECT_DOUBLE_EQ(d.controller.limits.wheel_speed_max, d.quantizer.wheel_speed_max - d.quantizer.wheel_step);
}

TEST(SharedFacts, TheDriverNeverAllowsMoreThanTheDeviceOrTheQuantizer) {
  fa::Deployment d;
  d.controller.limits.v_max = 0.4;
  d.quantizer.tilt_rate_max = 1.0;     // the sim tilt allows 2 rad/s
  d.quantizer.wheel_speed_max = 0.45;  // the sim base allows 0.5 m/s
  d.controller.limits.w_t_max = 0.9;
  fa::derive_shared_facts(d, no_file());
  EXPECT_EQ(d.driver.max_tilt_rate, 1.0);
  EXPECT_EQ(d.driver.max_wheel_speed, 0.45);
}

// The driver refuses what the device cannot do, so the quantizer never sends it: its limits come
// down to the device's.
TEST(SharedFacts, TheQuantizerNeverSendsMoreThanTheDeviceTakes) {
  fa::Deployment d;
  d.quantizer.wheel_speed_max = 0.6;  // the sim base allows 0.5 m/s
  d.quantizer.tilt_rate_max = 2.5;    // the sim tilt 2 rad/s
  d.controller.limits.v_max = 0.4;
  d.controller.limits.w_t_max = 0.9;
  fa::derive_shared_facts(d, no_file());
  EXPECT_EQ(d.quantizer.wheel_speed_max, 0.5);
  EXPECT_EQ(d.quantizer.tilt_rate_max, 2.0);
  EXPECT_EQ(d.driver.max_wheel_speed, 0.5);
}

TEST(SharedFacts, ARealDeviceSetsTheStepAndADifferentHandSetOneIsRefused) {
  fa::Deployment d = fa::load_deployment(ft::config_path("sim.yaml"), {});
  d.clock = facetrack::runtime::ClockMode::Realtime;
  d.driver.base = "create2";
  d.driver.tilt = "dynamixel";
  fa::derive_shared_facts(d, no_file());
  EXPECT_EQ(d.quantizer.wheel_step, 0.001) << "Drive Direct's 1 mm/s";
  EXPECT_NEAR(d.quantizer.tilt_step, 0.229 * 2 * M_PI / 60, 1e-12) << "Goal Velocity's 0.229 rpm";

  fa::ConfigSite given = no_file();
  given.present = [](const std::string&, const char* key) { return std::string(key) == "wheel_step"; };
  fa::Deployment e = fa::load_deployment(ft::config_path("sim.yaml"), {});
  e.clock = facetrack::runtime::ClockMode::Realtime;
  e.driver.base = "create2";
  EXPECT_EQ(ft::error_of([&] { fa::derive_shared_facts(e, given); }),
            "components.quantizer_robust_law.wheel_step: is set by the create2 base (0.001 m/s); remove it");
}

TEST(SharedFacts, RealHardwareRefusesLockstep) {
  fa::Deployment d;
  d.clock = facetrack::runtime::ClockMode::Lockstep;
  d.driver.tilt = "dynamixel";
  d.controller.limits.v_max = 0.4;
  EXPECT_EQ(ft::error_of([&] { fa::derive_shared_facts(d, no_file()); }),
            "components.base_tilt_driver.tilt: real hardware runs in real time: set clock: realtime");
}

}  // namespace
