#include "facetrack/runtime/recorder.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>

namespace facetrack::runtime {

namespace {
constexpr std::size_t kFlushBytes = 1 << 16;
}  // namespace

CsvFile::CsvFile(const std::string& run_dir, const std::string& file_stem) {
  if (run_dir.empty()) return;
  path_ = run_dir + "/" + file_stem + ".csv";
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path_ + ": cannot open for writing");
  // Room for a flush's worth and the row after it: appending never allocates in the loop.
  buffer_.reserve(2 * kFlushBytes);
}

CsvFile::~CsvFile() {
  if (fd_ < 0) return;
  flush();
  ::close(fd_);
}

void CsvFile::end_row(bool now) {
  const auto t = std::chrono::steady_clock::now();
  if (now || buffer_.size() >= kFlushBytes || t - last_flush_ >= std::chrono::seconds(1)) flush();
}

void CsvFile::flush() {
  last_flush_ = std::chrono::steady_clock::now();
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // a full disk: the rows are lost, the robot is not stopped for it
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

}  // namespace facetrack::runtime
