// Writes every sample a component publishes to <run_dir>/<topic>.csv, one row per sample, doubles
// printed with 17 significant digits so that two runs compare equal exactly when they are.
// Recording at the writer means nothing is lost to a late subscriber.
#pragma once

#include <cstdio>
#include <string>

#include "facetrack.h"

namespace facetrack::runtime {

class CsvRecorder {
 public:
  // An empty run_dir records nothing.
  CsvRecorder(const std::string& run_dir, const std::string& topic_file);
  ~CsvRecorder();
  CsvRecorder(const CsvRecorder&) = delete;
  CsvRecorder& operator=(const CsvRecorder&) = delete;

  void write(const msg::FaceObservation& s);
  void write(const msg::TrackingCommand& s);
  void write(const msg::WheelCommand& s);
  void write(const msg::RobotState& s);
  void write(const msg::PersonState& s);
  void write(const msg::ComponentStatus& s);
  void flush();

 private:
  void header(const char* text);
  std::FILE* file_ = nullptr;
  bool header_written_ = false;
};

}  // namespace facetrack::runtime
