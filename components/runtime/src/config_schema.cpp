#include "facetrack/runtime/config_schema.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace facetrack::config {

std::string exact_number(double v) {
  char buf[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  // YAML reads "1e-05" as a number, but a bare "inf" or "nan" never reaches here: values are finite.
  return s;
}

void Fields::fail(const char* key, const std::string& rule) const {
  throw ConfigError(std::string(key) + ": " + rule);
}

void Fields::one_of(const char* name, std::string& v, const std::vector<std::string>& names,
                    const char* doc) {
  std::size_t index = 0;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == v) index = i;
  choice(Key{name, "", {}, doc}, index, names);
  v = names[index];
}

// ---- reading ----

void FieldReader::value(const Key& k, double& v) { v = node_.number(k.name, v, k.rule); }
void FieldReader::value(const Key& k, int& v) {
  v = static_cast<int>(node_.integer(k.name, v, k.rule));
}
void FieldReader::value(const Key& k, std::uint32_t& v) {
  v = static_cast<std::uint32_t>(node_.integer(k.name, static_cast<long>(v), k.rule));
}
void FieldReader::value(const Key& k, std::uint64_t& v) {
  v = static_cast<std::uint64_t>(node_.integer(k.name, static_cast<long>(v), k.rule));
}
void FieldReader::value(const Key& k, bool& v) { v = node_.boolean(k.name, v); }
void FieldReader::value(const Key& k, std::string& v) { v = node_.string(k.name, v); }
void FieldReader::value(const Key& k, Eigen::Vector3d& v) {
  const auto a = node_.vector3(k.name, {v.x(), v.y(), v.z()}, k.rule);
  v = {a[0], a[1], a[2]};
}
void FieldReader::rows(const Key& k, std::vector<std::vector<double>>& v, std::size_t columns) {
  if (node_.has(k.name)) v = node_.rows(k.name, columns);
  else node_.rows(k.name, columns);  // marks it read
}
void FieldReader::choice(const Key& k, std::size_t& index, const std::vector<std::string>& names) {
  const std::string v = node_.choice(k.name, names[index], names);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == v) index = i;
}
void FieldReader::section(const char* name, const char*, bool required,
                          const std::function<void(Fields&)>& body) {
  FieldReader sub(node_.child(name, required));
  body(sub);
}

// ---- printing ----

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

void FieldPrinter::line(const Key& k, const std::string& text, const std::string& extra_rule) {
  std::string comment;
  auto add = [&comment](const std::string& part) {
    if (part.empty()) return;
    comment += (comment.empty() ? "" : "; ") + part;
  };
  add(k.unit);
  add(k.rule ? k.rule.text() : std::string());
  add(extra_rule);
  add(k.doc);
  std::string l = std::string(static_cast<std::size_t>(indent_), ' ') + k.name + ": " + text;
  if (!comment.empty()) {
    if (l.size() < 40) l.resize(40, ' ');
    l += "  # " + comment;
  }
  out_ << l << "\n";
}

void FieldPrinter::value(const Key& k, double& v) { line(k, exact_number(v)); }
void FieldPrinter::value(const Key& k, int& v) { line(k, std::to_string(v), "integer"); }
void FieldPrinter::value(const Key& k, std::uint32_t& v) { line(k, std::to_string(v), "integer"); }
void FieldPrinter::value(const Key& k, std::uint64_t& v) { line(k, std::to_string(v), "integer"); }
void FieldPrinter::value(const Key& k, bool& v) { line(k, v ? "true" : "false"); }
void FieldPrinter::value(const Key& k, std::string& v) { line(k, quoted(v)); }
void FieldPrinter::value(const Key& k, Eigen::Vector3d& v) {
  line(k, "[" + exact_number(v.x()) + ", " + exact_number(v.y()) + ", " + exact_number(v.z()) + "]");
}
void FieldPrinter::rows(const Key& k, std::vector<std::vector<double>>& v, std::size_t columns) {
  std::string text = "[";
  for (std::size_t r = 0; r < v.size(); ++r) {
    text += r ? ", [" : "[";
    for (std::size_t c = 0; c < v[r].size(); ++c) text += (c ? ", " : "") + exact_number(v[r][c]);
    text += "]";
  }
  line(k, text + "]", "rows of " + std::to_string(columns));
}
void FieldPrinter::choice(const Key& k, std::size_t& index, const std::vector<std::string>& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : " | ") + n;
  line(k, names[index], list);
}
void FieldPrinter::section(const char* name, const char* doc, bool,
                           const std::function<void(Fields&)>& body) {
  std::string l = std::string(static_cast<std::size_t>(indent_), ' ') + name + ":";
  if (doc != nullptr && *doc != '\0') {
    if (l.size() < 40) l.resize(40, ' ');
    l += "  # " + std::string(doc);
  }
  out_ << l << "\n";
  FieldPrinter sub(out_, indent_ + 2);
  body(sub);
}

// ---- listing ----

void KeyLister::section(const char* name, const char*, bool,
                        const std::function<void(Fields&)>& body) {
  add(name);
  KeyLister sub(keys_, prefix_ + name + ".");
  body(sub);
}

}  // namespace facetrack::config
