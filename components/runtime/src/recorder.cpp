#include "facetrack/runtime/recorder.h"

#include <stdexcept>

namespace facetrack::runtime {

CsvFile::CsvFile(const std::string& run_dir, const std::string& file_stem) {
  if (run_dir.empty()) return;
  const std::string path = run_dir + "/" + file_stem + ".csv";
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot open for writing");
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
}

CsvFile::~CsvFile() {
  if (file_ != nullptr) std::fclose(file_);
}

}  // namespace facetrack::runtime
