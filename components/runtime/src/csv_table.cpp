#include "facetrack/runtime/csv_table.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

namespace facetrack::runtime {

bool split_csv_line(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  std::string field;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c != '"') {
        field += c;
      } else if (i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else {
        quoted = false;
      }
    } else if (c == '"' && field.empty() && !was_quoted) {
      quoted = was_quoted = true;
    } else if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
      was_quoted = false;
    } else {
      field += c;
    }
  }
  fields.push_back(std::move(field));
  return !quoted;
}

namespace {

double number_of(const std::string& text, bool& ok) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  ok = !text.empty() && end == text.c_str() + text.size() && std::isfinite(x);
  return ok ? x : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

CsvTable CsvTable::read(const std::string& path, const CsvOptions& options) {
  CsvTable t;
  t.path = path;
  if (std::filesystem::is_directory(path)) throw CsvError(path + ": is a folder, not a CSV file");
  std::vector<std::string> files;
  if (options.rotated && std::filesystem::is_regular_file(path + ".1")) files.push_back(path + ".1");
  files.push_back(path);
  std::vector<std::string> fields;
  for (const auto& file : files) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw CsvError(file + ": cannot open");
    std::string line;
    if (!std::getline(in, line) || line.empty()) throw CsvError(file + ": empty: no header line");
    if (!split_csv_line(line, fields)) throw CsvError(file + ":1: the header has an open quote");
    if (t.header.empty()) {
      t.header = fields;
      for (std::size_t i = 0; i < t.header.size(); ++i)
        if (!t.index_.emplace(t.header[i], i).second)
          throw CsvError(file + ":1: column '" + t.header[i] + "' is named twice");
      for (const auto& want : options.required)
        if (t.index_.count(want) == 0)
          throw CsvError(file + ":1: no column '" + want + "' (a file of another version, or not this topic's?)");
      t.numbers_.assign(t.header.size(), {});
      t.text_.assign(t.header.size(), {});
    } else if (fields != t.header) {
      throw CsvError(file + ":1: its header differs from " + files.front() + "'s");
    }
    for (std::size_t n = 2; std::getline(in, line); ++n) {
      const std::string at = file + ":" + std::to_string(n) + ": ";
      const bool closed = split_csv_line(line, fields);
      if (options.strict) {
        // The first bad field is named, as a reader going left to right meets it; a row cut
        // short just after a comma is cut short, not a row with an empty field.
        if (!closed) throw CsvError(at + "a quote left open");
        if (fields.size() < t.header.size() && fields.size() > 1 && fields.back().empty()) fields.pop_back();
        for (std::size_t i = 0; i < fields.size(); ++i) {
          if (i >= t.header.size())
            throw CsvError(at + "more columns than the header's " + std::to_string(t.header.size()));
          bool ok = false;
          number_of(fields[i], ok);
          if (!ok) throw CsvError(at + t.header[i] + ": '" + fields[i] + "' is not a finite number");
        }
      }
      if (!closed || fields.size() != t.header.size()) {
        if (options.strict)
          throw CsvError(at + std::to_string(fields.size()) + " of " + std::to_string(t.header.size()) +
                         " columns (a row cut short?)");
        ++t.skipped;
        continue;
      }
      for (std::size_t i = 0; i < fields.size(); ++i) {
        bool ok = false;
        t.numbers_[i].push_back(number_of(fields[i], ok));
        t.text_[i].push_back(std::move(fields[i]));
      }
      ++t.rows;
    }
  }
  return t;
}

std::size_t CsvTable::column_index(const std::string& column) const {
  const auto it = index_.find(column);
  if (it == index_.end()) throw CsvError(path + ": no column '" + column + "'");
  return it->second;
}

const std::vector<double>& CsvTable::operator[](const std::string& column) const {
  return numbers_[column_index(column)];
}

const std::vector<std::string>& CsvTable::text(const std::string& column) const { return text_[column_index(column)]; }

}  // namespace facetrack::runtime
