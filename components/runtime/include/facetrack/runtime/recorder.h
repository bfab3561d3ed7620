// Writes every sample a component publishes to <run_dir>/<topic>.csv, one row per sample, with the
// columns of the topic table (topics.h). Doubles are printed with 17 significant digits so that
// two runs compare equal exactly when they are. Recording at the writer means nothing is lost to
// a late subscriber.
//
// Rows reach the file whole: they are buffered and written with one write(2) of complete rows,
// at least once a second and whenever 64 KiB are waiting. A process killed with SIGKILL leaves
// complete rows only, and loses at most the last second.
//
// A write that fails (ENOSPC, EIO, EROFS) ends that file's recording: the file is cut back to its
// last whole row, closed, and the failure noted in the process's WriteFailures, which the
// component reports (DEGRADED, naming the file), summary.json lists (incomplete_files) and the
// exit code says (data lost). Control never waits on it.
//
// A process restarted into its run folder appends (RecordOptions::append). A file with a size
// cap rotates when a row would take it past the cap: it becomes <stem>.csv.1 (replacing the older
// one) and a new <stem>.csv starts with the header, so a run that lasts for days keeps the newest
// rows in bounded space.
#pragma once

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "facetrack/runtime/topics.h"

namespace facetrack::runtime {

// Every file of this process whose recording ended on a failed write. Process-wide: a component
// polls count() on its loop (one atomic load) and names the new ones.
class WriteFailures {
 public:
  struct Failure {
    std::string path;
    std::string why;        // strerror
    bool reported = false;  // its component has said so (log, ComponentStatus)
  };
  static void note(const std::string& path, const std::string& why);
  static std::uint64_t count();
  static std::vector<Failure> all();
  // The component that owns failure `index` has reported it.
  static void reported(std::size_t index);
};

struct RecordOptions {
  bool append = false;               // keep what the file holds (a restarted process)
  std::uint64_t max_file_bytes = 0;  // rotate past this; 0: never
};

class CsvFile {
 public:
  // An empty run_dir records nothing. `header` (with its newline) starts every new file.
  CsvFile(const std::string& run_dir, const std::string& file_stem, std::string header,
          const RecordOptions& options = {});
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  bool open() const { return fd_ >= 0; }
  // The row being written: append to it, then end_row().
  std::string& row() { return buffer_; }
  // `now`: writes what is waiting when a second has passed or 64 KiB wait.
  void end_row(bool now = false);
  void flush();

 private:
  bool open_file(bool keep);
  void rotate();
  // Ends the recording: cut back to `whole` bytes (the last whole row), closed, noted.
  void fail(int error, std::uint64_t whole);

  int fd_ = -1;
  std::string path_;
  std::string header_;
  RecordOptions options_;
  std::uint64_t size_ = 0;  // bytes in the file now

  std::string buffer_;  // complete rows, then the row being written
  std::chrono::steady_clock::time_point last_flush_ = std::chrono::steady_clock::now();
};

template <class Msg>
class CsvRecorder {
 public:
  // Records into <run_dir>/<file_stem>.csv (default: the topic's suffix).
  CsvRecorder(const std::string& run_dir, const RecordOptions& options = {},
              const std::string& file_stem = Topic<Msg>::spec.suffix)
      : file_(run_dir, file_stem, header(), options) {}

  void write(const Msg& s) {
    if (!file_.open()) return;
    std::string& row = file_.row();
    bool first = true;
    Topic<Msg>::fields(s, [&](const char*, const auto& value) {
      if (!first) row += ',';
      first = false;
      put(row, value);
    });
    row += '\n';
    // Status rows are rare and tell why a run ended: never leave them in a buffer.
    file_.end_row(Topic<Msg>::spec.kind == TopicKind::Status);
  }
  // Writes what is waiting now.
  void flush() { file_.flush(); }

 private:
  static std::string header() {
    std::string h;
    Topic<Msg>::fields(Msg{}, [&](const char* name, const auto&) {
      if (!h.empty()) h += ',';
      h += name;
    });
    return h + '\n';
  }

  template <class T>
  static void put(std::string& row, const T& v) {
    char text[64];
    if constexpr (std::is_same_v<T, bool>) {
      row += v ? '1' : '0';
      return;
    } else if constexpr (std::is_enum_v<T>) {
      std::snprintf(text, sizeof text, "%d", static_cast<int>(v));
    } else if constexpr (std::is_floating_point_v<T>) {
      std::snprintf(text, sizeof text, "%.17g", static_cast<double>(v));
    } else if constexpr (std::is_same_v<T, const char*>) {  // a name: never has a comma
      row += v;
      return;
    } else if constexpr (!std::is_arithmetic_v<T>) {
      // Free text (fixed_string<N> in IDL), RFC 4180: quoted, a quote doubled, and a line break
      // (which a stranger's sample may carry) a space, so a row stays one line.
      row += '"';
      for (const char* c = v.c_str(); *c != '\0'; ++c) {
        if (*c == '"') row += '"';
        row += (*c == '\n' || *c == '\r') ? ' ' : *c;
      }
      row += '"';
      return;
    } else if constexpr (std::is_signed_v<T>) {
      std::snprintf(text, sizeof text, "%" PRId64, static_cast<std::int64_t>(v));
    } else {
      std::snprintf(text, sizeof text, "%" PRIu64, static_cast<std::uint64_t>(v));
    }
    row += text;
  }

  CsvFile file_;
};

}  // namespace facetrack::runtime
