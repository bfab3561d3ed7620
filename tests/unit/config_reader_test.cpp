// The config reader on its own: rules, types, unknown keys and --set paths.
#include <gtest/gtest.h>

#include <fstream>

#include "facetrack/runtime/config_reader.h"
#include "test_support.h"

namespace fc = facetrack::config;

namespace {

using facetrack::test::error_of;

fc::ConfigNode load(const std::string& text, const std::vector<std::string>& overrides = {}) {
  const std::string dir = facetrack::test::fresh_dir("yaml");
  return fc::ConfigNode::load(facetrack::test::write_file(dir, "c.yaml", text), overrides);
}

TEST(ConfigReader, ReadsTypedValuesWithDefaults) {
  fc::ConfigNode n = load("a: 1.5\nb: 3\nc: true\nd: text\ne: [1, 2, 3]\nm:\n  k: 2\n");
  EXPECT_EQ(n.number("a", 0), 1.5);
  EXPECT_EQ(n.integer("b", 0), 3);
  EXPECT_TRUE(n.boolean("c", false));
  EXPECT_EQ(n.string("d", ""), "text");
  EXPECT_EQ(n.vector3("e", {0, 0, 0}), (std::array<double, 3>{1, 2, 3}));
  EXPECT_EQ(n.child("m").number("k", 0), 2);
  EXPECT_EQ(n.number("absent", 7.0), 7.0);
  EXPECT_NO_THROW(n.finish());
}

TEST(ConfigReader, UnknownKeysAreFoundAtAnyDepth) {
  fc::ConfigNode n = load("a: 1\nm:\n  k: 2\n  typo: 3\n");
  n.number("a", 0);
  n.child("m").number("k", 0);
  const std::string e = error_of([&] { n.finish(); });
  EXPECT_NE(e.find("c.yaml:4: m.typo: unknown key"), std::string::npos) << e;
}

TEST(ConfigReader, SetCreatesAndReplacesNestedValues) {
  fc::ConfigNode n = load("m:\n  k: 2\n", {"m.k=5", "m.new.deep=[1,2,3]"});
  fc::ConfigNode m = n.child("m");
  EXPECT_EQ(m.number("k", 0), 5);
  EXPECT_EQ(m.child("new").vector3("deep", {0, 0, 0}), (std::array<double, 3>{1, 2, 3}));
  const std::string e = error_of([&] { m.child("new").number("deep", 0); });
  EXPECT_EQ(e, "--set m.new.deep: must be a number, got a list");
}

TEST(ConfigReader, SetThroughAScalarIsRefused) {
  const std::string e = error_of([&] { load("a: 1\n", {"a.b=2"}); });
  EXPECT_EQ(e, "--set a.b: a is not a map");
}

TEST(ConfigReader, BooleansMustBeBooleans) {
  fc::ConfigNode n = load("flag: yes please\n");
  const std::string e = error_of([&] { n.boolean("flag", false); });
  EXPECT_NE(e.find("c.yaml:1: flag: must be true or false, got 'yes please'"), std::string::npos) << e;
}

}  // namespace
