// A config struct's keys, declared once. Each component writes one `declare(Fields&, Config&)`
// beside its config struct, listing every key with its default (the struct's own member
// initialiser), unit, rule and a one-line description. Running that one declaration with
//   - a FieldReader (config_reader.h) reads and validates YAML into the struct (errors "<file>:<line>: <key>: <rule>"),
//   - a FieldPrinter prints the struct as YAML, each key with its unit and rule as a comment, so
//     that reading the printout back gives the same struct (`facetrack config show`),
//   - a KeyLister lists every key path (the test that config/sim.yaml documents them all).
//
// Inputs:  a ConfigNode (reading), or a struct (printing, listing).
// Outputs: the struct, YAML text, or key paths.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "facetrack/runtime/config_rule.h"

namespace facetrack::config {

// What a key is: its name, its unit ("" for none), its rule, and a one-line description.
struct Key {
  const char* name;
  const char* unit;
  Rule rule;
  const char* doc;
};

// A list of rows of `columns` numbers each, and one of `names` (its position in `index`).
struct RowsRef {
  std::vector<std::vector<double>>* rows;
  std::size_t columns;
};
struct ChoiceRef {
  std::size_t* index;
  const std::vector<std::string>* names;
};
// A key's value, of one of the types a config holds.
using ValueRef = std::variant<double*, int*, std::uint32_t*, std::uint64_t*, bool*, std::string*, Eigen::Vector3d*,
                              RowsRef, ChoiceRef>;

class Fields {
 public:
  virtual ~Fields() = default;

  // One key of a plain type. The current value is the default.
  virtual void value(const Key& k, ValueRef v) = 0;
  // A list of rows of `columns` numbers each; empty by default.
  void rows(const Key& k, std::vector<std::vector<double>>& v, std::size_t columns) { value(k, RowsRef{&v, columns}); }
  // One of `names`; `index` is the position of the current value in it.
  void choice(const Key& k, std::size_t& index, const std::vector<std::string>& names) {
    value(k, ChoiceRef{&index, &names});
  }
  // A nested map. `required`: the key must be present in the file.
  virtual void section(const char* name, const char* doc, bool required, const std::function<void(Fields&)>& body) = 0;

  // True while reading YAML: cross-key rules and derived defaults run only then.
  virtual bool reading() const { return false; }
  // Whether the file (or --set) gives `key` in this map (reading only).
  virtual bool present(const char* /*key*/) const { return false; }
  // Refuses the value of `key` with `rule` (reading only: one line, file, line and key).
  virtual void fail(const char* key, const std::string& rule) const;
  // The file `key` comes from, for paths relative to it (reading only).
  virtual std::string file_of(const char* /*key*/) const { return {}; }

  // Sugar: a key of any supported type.
  template <class T>
  void field(const char* name, T& v, const char* unit, Rule rule, const char* doc) {
    value(Key{name, unit, std::move(rule), doc}, ValueRef(&v));
  }
  // An enum read as one of its names: `options` pairs each name with its value.
  template <class E>
  void option(const char* name, E& v, const std::vector<std::pair<std::string, E>>& options, const char* doc) {
    std::vector<std::string> names;
    std::size_t index = 0;
    for (std::size_t i = 0; i < options.size(); ++i) {
      names.push_back(options[i].first);
      if (options[i].second == v) index = i;
    }
    choice(Key{name, "", {}, doc}, index, names);
    v = options[index].second;
  }
  // A string that must be one of `names`.
  void one_of(const char* name, std::string& v, const std::vector<std::string>& names, const char* doc);
  // A nested config struct with its own declare().
  template <class T>
  void section(const char* name, T& sub, const char* doc, bool required = false) {
    section(name, doc, required, [&sub](Fields& f) { declare(f, sub); });
  }
};

// Prints a struct as YAML through its declaration: `key: value  # unit; rule; description`.
class FieldPrinter : public Fields {
 public:
  explicit FieldPrinter(std::ostream& out, int indent = 0) : out_(out), indent_(indent) {}
  void value(const Key& k, ValueRef v) override;
  void section(const char* name, const char* doc, bool required, const std::function<void(Fields&)>& body) override;

 private:
  void line(const Key& k, const std::string& text, const std::string& extra_rule = "");
  std::ostream& out_;
  int indent_;
};

// Lists every key path ("components.quantizer_robust_law.mode"), sections included.
class KeyLister : public Fields {
 public:
  explicit KeyLister(std::vector<std::string>& keys, std::string prefix = "")
      : keys_(keys), prefix_(std::move(prefix)) {}
  void value(const Key& k, ValueRef) override { add(k.name); }
  void section(const char* name, const char* doc, bool required, const std::function<void(Fields&)>& body) override;

 private:
  void add(const char* name) { keys_.push_back(prefix_ + name); }
  std::vector<std::string>& keys_;
  std::string prefix_;
};

// The shortest decimal text that reads back as exactly `v`.
std::string exact_number(double v);

}  // namespace facetrack::config
