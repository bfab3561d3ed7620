// What every config rule and error is: a ConfigError is one line, "<file>:<line>: <key>: <rule>";
// a Rule checks a number and says what it requires. No YAML here, so a component's header can
// declare its keys (config_schema.h) without depending on the reader.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace facetrack::config {

// `text` made one line: a newline, tab or other control byte from the file (a multi-line scalar
// quoted back, say) is written as an escape, and a very long value is cut.
inline std::string one_line(const std::string& text) {
  static const char* const hex = "0123456789abcdef";
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u == '\n') {
      out += "\\n";
    } else if (u == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  constexpr std::size_t kLongest = 1000;
  if (out.size() > kLongest) out = out.substr(0, kLongest) + "...";
  return out;
}

// Always one line (one_line): the promise every refusal of a config keeps.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& what) : std::runtime_error(one_line(what)) {}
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
