#include "facetrack/app/cli.h"

#include <unistd.h>

#include <algorithm>
#include <iostream>

namespace facetrack::app {

Options& Options::flag(const char* name, bool& out) {
  options_.push_back({name, &out, nullptr, nullptr, nullptr, ""});
  return *this;
}
Options& Options::value(const char* name, std::string& out) {
  options_.push_back({name, nullptr, &out, nullptr, nullptr, ""});
  return *this;
}
Options& Options::value(const char* name, std::optional<std::string>& out) {
  options_.push_back({name, nullptr, nullptr, &out, nullptr, ""});
  return *this;
}
Options& Options::repeated(const char* name, std::vector<std::string>& out, const std::string& prefix) {
  options_.push_back({name, nullptr, nullptr, nullptr, &out, prefix});
  return *this;
}
Options& Options::positional(const char* what, std::string& out) {
  positional_name_ = what;
  positional_ = &out;
  return *this;
}

bool Options::parse() {
  const std::string see = " (see facetrack " + command_ + " --help)";
  bool have_positional = false;
  for (std::size_t i = 0; i < args_.size(); ++i) {
    const std::string& arg = args_[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << usage_;
      return false;
    }
    const Option* opt = nullptr;
    for (const Option& o : options_)
      if (o.name == arg) opt = &o;
    if (opt != nullptr) {
      if (opt->flag != nullptr) {
        *opt->flag = true;
        continue;
      }
      if (i + 1 >= args_.size()) throw UsageError{arg + " needs a value"};
      const std::string& v = args_[++i];
      if (v.empty()) throw UsageError{arg + ": the value is empty" + see};
      if (opt->value != nullptr) *opt->value = v;
      if (opt->optional != nullptr) *opt->optional = v;
      if (opt->list != nullptr) opt->list->push_back(opt->prefix + v);
    } else if (!arg.empty() && arg[0] == '-') {
      throw UsageError{"unknown option '" + arg + "'" + see};
    } else if (positional_ != nullptr && !have_positional) {
      *positional_ = arg;
      have_positional = true;
    } else {
      throw UsageError{"unexpected argument '" + arg + "'" + see};
    }
  }
  if (positional_ != nullptr && !have_positional) throw UsageError{std::string("missing ") + positional_name_ + see};
  return true;
}

std::vector<std::string> split_list(const std::string& option, const std::string& text) {
  std::vector<std::string> items;
  std::size_t at = 0;
  while (true) {
    const std::size_t comma = text.find(',', at);
    const std::string item = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (item.empty()) throw UsageError{option + ": an empty name in '" + text + "'"};
    if (std::find(items.begin(), items.end(), item) != items.end())
      throw UsageError{option + ": '" + item + "' is named twice"};
    items.push_back(item);
    if (comma == std::string::npos) return items;
    at = comma + 1;
  }
}

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "facetrack";
  buf[n] = '\0';
  return buf;
}

}  // namespace facetrack::app
