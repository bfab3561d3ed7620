#include "facetrack/runtime/config_reader.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <type_traits>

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

void Fields::fail(const char* key, const std::string& rule) const { throw ConfigError(std::string(key) + ": " + rule); }

void Fields::one_of(const char* name, std::string& v, const std::vector<std::string>& names, const char* doc) {
  std::size_t index = names.size();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == v) index = i;
  // A default that is not a choice is a program error (an empty registry: a library not linked whole).
  if (index == names.size()) throw ConfigError(std::string(name) + ": the default '" + v + "' is not a choice");
  choice(Key{name, "", {}, doc}, index, names);
  v = names[index];
}

// ---- reading ----

void FieldReader::value(const Key& k, ValueRef ref) {
  std::visit(
      [&](auto v) {
        using T = decltype(v);
        if constexpr (std::is_same_v<T, double*>) {
          *v = node_.number(k.name, *v, k.rule);
        } else if constexpr (std::is_same_v<T, bool*>) {
          *v = node_.boolean(k.name, *v);
        } else if constexpr (std::is_same_v<T, std::string*>) {
          *v = node_.string(k.name, *v);
        } else if constexpr (std::is_same_v<T, Eigen::Vector3d*>) {
          const auto a = node_.vector3(k.name, {v->x(), v->y(), v->z()}, k.rule);
          *v = {a[0], a[1], a[2]};
        } else if constexpr (std::is_same_v<T, RowsRef>) {
          const bool given = node_.has(k.name);
          auto rows = node_.rows(k.name, v.columns);  // marks the key read, given or not
          if (given) *v.rows = std::move(rows);
        } else if constexpr (std::is_same_v<T, ChoiceRef>) {
          const auto& names = *v.names;
          const std::string chosen = node_.choice(k.name, names[*v.index], names);
          for (std::size_t i = 0; i < names.size(); ++i)
            if (names[i] == chosen) *v.index = i;
        } else {
          using N = std::remove_pointer_t<T>;
          *v = node_.integral<N>(k.name, *v, k.rule);
        }
      },
      ref);
}

void FieldReader::section(const char* name, const char*, bool required, const std::function<void(Fields&)>& body) {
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

void FieldPrinter::value(const Key& k, ValueRef ref) {
  std::visit(
      [&](auto v) {
        using T = decltype(v);
        if constexpr (std::is_same_v<T, double*>) {
          line(k, exact_number(*v));
        } else if constexpr (std::is_same_v<T, bool*>) {
          line(k, *v ? "true" : "false");
        } else if constexpr (std::is_same_v<T, std::string*>) {
          line(k, quoted(*v));
        } else if constexpr (std::is_same_v<T, Eigen::Vector3d*>) {
          line(k, "[" + exact_number(v->x()) + ", " + exact_number(v->y()) + ", " + exact_number(v->z()) + "]");
        } else if constexpr (std::is_same_v<T, RowsRef>) {
          std::string text = "[";
          for (std::size_t r = 0; r < v.rows->size(); ++r) {
            text += r ? ", [" : "[";
            const auto& row = (*v.rows)[r];
            for (std::size_t c = 0; c < row.size(); ++c) text += (c ? ", " : "") + exact_number(row[c]);
            text += "]";
          }
          line(k, text + "]", "rows of " + std::to_string(v.columns));
        } else if constexpr (std::is_same_v<T, ChoiceRef>) {
          std::string list;
          for (const auto& n : *v.names) list += (list.empty() ? "" : " | ") + n;
          line(k, (*v.names)[*v.index], list);
        } else {
          line(k, std::to_string(*v), "integer");
        }
      },
      ref);
}

void FieldPrinter::section(const char* name, const char* doc, bool, const std::function<void(Fields&)>& body) {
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

void KeyLister::section(const char* name, const char*, bool, const std::function<void(Fields&)>& body) {
  add(name);
  KeyLister sub(keys_, prefix_ + name + ".");
  body(sub);
}

}  // namespace facetrack::config
