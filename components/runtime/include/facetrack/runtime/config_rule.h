// What every config rule and error is: a ConfigError is one line, "<file>:<line>: <key>: <rule>";
// a Rule checks a number and says what it requires. No YAML here, so a component's header can
// declare its keys (config_schema.h) without depending on the reader.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace facetrack::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A rule on a number: empty when the value passes, else the rule's text ("must be > 0"). Its
// text() is what config show and the docs print.
class Rule {
 public:
  Rule() = default;
  Rule(std::function<std::string(double)> check, std::string text) : check_(std::move(check)), text_(std::move(text)) {}
  explicit operator bool() const { return static_cast<bool>(check_); }
  std::string operator()(double v) const { return check_ ? check_(v) : std::string(); }
  const std::string& text() const { return text_; }

 private:
  std::function<std::string(double)> check_;
  std::string text_;
};
Rule positive();
Rule non_negative();
Rule in_range(double lo, double hi);  // inclusive

}  // namespace facetrack::config
