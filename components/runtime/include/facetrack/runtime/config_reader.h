// Validated reading of YAML config, with errors that name the file, the key and the rule.
//
// Inputs:  a YAML file, plus optional `--set key.path=value` overrides (the value is YAML).
// A file may start with `extends: other.yaml` (relative to itself): it is that file with this
// one's keys merged over it, maps key by key.
// A config file must be a regular file of at most kMaxConfigBytes, one YAML document, whose tree
// holds at most kMaxConfigValues values with its aliases expanded, at most kMaxConfigDepth deep.
// Outputs: typed values via ConfigNode; a ConfigError whose what() is one line,
//          "<file>:<line>: <key.path>: <rule>", for a missing required key, a wrong type, a value
//          outside its rule, or (from finish()) a key nobody read.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "facetrack/runtime/config_schema.h"

namespace facetrack::config {

// sim.yaml is 10 KiB and 400 values: these bounds are far above any real config, and keep a
// device, a huge file or an alias bomb from hanging the reader or exhausting memory.
constexpr std::size_t kMaxConfigBytes = 1 << 20;
constexpr std::size_t kMaxConfigValues = 100000;
constexpr std::size_t kMaxConfigDepth = 32;  // sim.yaml nests 5 deep

struct Source {
  std::string file;                            // as the user named it
  std::set<std::string> overridden;            // key paths set with --set
  std::map<std::string, std::string> file_of;  // key path -> the file (of an extends chain) it is from
};

class ConfigNode {
 public:
  ConfigNode(YAML::Node node, std::string path, std::shared_ptr<const Source> source);

  // Loads a file and applies "a.b.c=value" overrides. Throws ConfigError.
  static ConfigNode load(const std::string& file, const std::vector<std::string>& overrides);

  bool has(const std::string& key) const;

  double number(const std::string& key, double fallback, const Rule& rule = {});
  long integer(const std::string& key, long fallback, const Rule& rule = {});
  // An integer that must fit N (int, std::uint32_t, std::uint64_t, long): refused, never wrapped.
  template <class N>
  N integral(const std::string& key, N fallback, const Rule& rule = {});
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  // A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& choices);
  std::array<double, 3> vector3(const std::string& key, const std::array<double, 3>& fallback, const Rule& rule = {});
  // A list of rows of `columns` numbers each, e.g. [[0, 1, 2, 3], [4, 5, 6, 7]].
  std::vector<std::vector<double>> rows(const std::string& key, std::size_t columns);

  // A nested map. A missing optional map reads as empty (all defaults).
  ConfigNode child(const std::string& key, bool required = false);

  // Throws for the first key of this map (recursively, of children taken) that was never read.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& rule) const;
  const std::string& path() const { return path_; }
  // The file a key of this map was read from (the top file when it came from --set).
  std::string file_of(const std::string& key) const;

 private:
  std::string key_path(const std::string& key) const;
  std::string where(const YAML::Node& node, const std::string& key_path) const;
  YAML::Node get(const std::string& key) const;
  double to_number(const YAML::Node& n, const std::string& key, bool integral) const;
  void check(const YAML::Node& n, const std::string& key, double value, const Rule& rule) const;

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const Source> source_;
  std::shared_ptr<std::set<std::string>> read_;  // keys of this map that were read
  std::shared_ptr<std::vector<ConfigNode>> children_;
};

// Reads a ConfigNode into a struct through its declaration.
class FieldReader : public Fields {
 public:
  explicit FieldReader(ConfigNode node) : node_(std::move(node)) {}
  void value(const Key& k, ValueRef v) override;
  void section(const char* name, const char* doc, bool required, const std::function<void(Fields&)>& body) override;
  using Fields::section;
  bool reading() const override { return true; }
  bool present(const char* key) const override { return node_.has(key); }
  void fail(const char* key, const std::string& rule) const override { node_.fail(key, rule); }
  std::string file_of(const char* key) const override { return node_.file_of(key); }

 private:
  ConfigNode node_;
};

}  // namespace facetrack::config
