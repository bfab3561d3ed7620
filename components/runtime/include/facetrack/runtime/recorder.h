// Writes every sample a component publishes to <run_dir>/<topic>.csv, one row per sample, with the
// columns of the topic table (topics.h). Doubles are printed with 17 significant digits so that
// two runs compare equal exactly when they are. Recording at the writer means nothing is lost to
// a late subscriber.
#pragma once

#include <cinttypes>
#include <cstdio>
#include <string>
#include <type_traits>

#include "facetrack/runtime/topics.h"

namespace facetrack::runtime {

class CsvFile {
 public:
  // An empty run_dir records nothing.
  CsvFile(const std::string& run_dir, const std::string& file_stem);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  std::FILE* get() const { return file_; }

 private:
  std::FILE* file_ = nullptr;
};

template <class Msg>
class CsvRecorder {
 public:
  // Records into <run_dir>/<file_stem>.csv (default: the topic's suffix).
  CsvRecorder(const std::string& run_dir, const std::string& file_stem = Topic<Msg>::spec.suffix)
      : file_(run_dir, file_stem) {}

  void write(const Msg& s) {
    std::FILE* f = file_.get();
    if (f == nullptr) return;
    if (!header_written_) {
      bool first = true;
      Topic<Msg>::fields(s, [&](const char* name, const auto&) {
        std::fprintf(f, first ? "%s" : ",%s", name);
        first = false;
      });
      std::fputc('\n', f);
      header_written_ = true;
    }
    bool first = true;
    Topic<Msg>::fields(s, [&](const char*, const auto& value) {
      if (!first) std::fputc(',', f);
      first = false;
      put(f, value);
    });
    std::fputc('\n', f);
    // Status rows are rare and tell why a run ended: never leave them in a buffer.
    if (Topic<Msg>::spec.kind == TopicKind::Status) std::fflush(f);
  }

 private:
  template <class T>
  static void put(std::FILE* f, const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      std::fprintf(f, "%d", v ? 1 : 0);
    } else if constexpr (std::is_enum_v<T>) {
      std::fprintf(f, "%d", static_cast<int>(v));
    } else if constexpr (std::is_floating_point_v<T>) {
      std::fprintf(f, "%.17g", static_cast<double>(v));
    } else if constexpr (std::is_same_v<T, const char*>) {  // a name: never has a comma
      std::fputs(v, f);
    } else if constexpr (!std::is_arithmetic_v<T>) {  // free text (fixed_string<N> in IDL): quoted
      std::fprintf(f, "\"%s\"", v.c_str());
    } else if constexpr (std::is_signed_v<T>) {
      std::fprintf(f, "%" PRId64, static_cast<std::int64_t>(v));
    } else {
      std::fprintf(f, "%" PRIu64, static_cast<std::uint64_t>(v));
    }
  }

  CsvFile file_;
  bool header_written_ = false;
};

}  // namespace facetrack::runtime
