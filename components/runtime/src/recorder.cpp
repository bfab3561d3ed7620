#include "facetrack/runtime/recorder.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace facetrack::runtime {

namespace {
constexpr std::size_t kFlushBytes = 1 << 16;

std::mutex& failures_mutex() {
  static std::mutex m;
  return m;
}
std::vector<WriteFailures::Failure>& failures() {
  static std::vector<WriteFailures::Failure> f;
  return f;
}
std::atomic<std::uint64_t> failure_count{0};
}  // namespace

void WriteFailures::note(const std::string& path, const std::string& why) {
  std::lock_guard<std::mutex> lock(failures_mutex());
  failures().push_back({path, why, false});
  failure_count.store(failures().size());
}

std::uint64_t WriteFailures::count() { return failure_count.load(std::memory_order_relaxed); }

void WriteFailures::reported(std::size_t index) {
  std::lock_guard<std::mutex> lock(failures_mutex());
  if (index < failures().size()) failures()[index].reported = true;
}

std::vector<WriteFailures::Failure> WriteFailures::all() {
  std::lock_guard<std::mutex> lock(failures_mutex());
  return failures();
}

CsvFile::CsvFile(const std::string& run_dir, const std::string& file_stem, std::string header,
                 const RecordOptions& options)
    : header_(std::move(header)), options_(options) {
  if (run_dir.empty()) return;
  path_ = run_dir + "/" + file_stem + ".csv";
  if (!open_file(options_.append)) throw std::runtime_error(path_ + ": cannot open for writing");
  // Room for a flush's worth and the row after it: appending never allocates in the loop.
  buffer_.reserve(2 * kFlushBytes);
}

bool CsvFile::open_file(bool keep) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (keep ? O_APPEND : O_TRUNC), 0644);
  if (fd_ < 0) return false;
  struct stat st {};
  size_ = ::fstat(fd_, &st) == 0 ? static_cast<std::uint64_t>(st.st_size) : 0;
  if (size_ > 0) return true;  // a restarted process goes on after its predecessor's rows
  errno = 0;                   // a short write sets none: the disk is full
  if (::write(fd_, header_.data(), header_.size()) == static_cast<ssize_t>(header_.size()))
    size_ = header_.size();
  else
    fail(errno != 0 ? errno : ENOSPC, 0);
  return true;
}

void CsvFile::fail(int error, std::uint64_t whole) {
  // A half-written row would read as a bad one: the file ends at its last whole row instead.
  if (::ftruncate(fd_, static_cast<off_t>(whole)) != 0) {
    // A file that cannot even be cut is left as it is; it is named incomplete all the same.
  }
  ::close(fd_);
  fd_ = -1;
  size_ = whole;
  buffer_.clear();
  WriteFailures::note(path_, std::generic_category().message(error));  // strerror is not thread-safe
}

void CsvFile::rotate() {
  // Never throws (it runs from publish() and from the destructor): a folder that cannot take the
  // new file (a full disk, no descriptors) ends the recording, never the component.
  ::close(fd_);
  fd_ = -1;
  if (::rename(path_.c_str(), (path_ + ".1").c_str()) != 0 || !open_file(false)) {
    fd_ = -1;
    WriteFailures::note(path_, "cannot rotate: " + std::generic_category().message(errno));
  }
}

CsvFile::~CsvFile() {
  if (fd_ < 0) return;
  flush();
  if (fd_ >= 0) ::close(fd_);  // a rotation in that flush may have ended the recording
}

void CsvFile::end_row(bool now) {
  if (fd_ < 0) {
    buffer_.clear();  // recording has ended (rotate): the rows go nowhere
    return;
  }
  const auto t = std::chrono::steady_clock::now();
  if (now || buffer_.size() >= kFlushBytes || t - last_flush_ >= std::chrono::seconds(1)) flush();
}

void CsvFile::flush() {
  last_flush_ = std::chrono::steady_clock::now();
  if (buffer_.empty() || fd_ < 0) return;
  if (options_.max_file_bytes > 0 && size_ > header_.size() && size_ + buffer_.size() > options_.max_file_bytes)
    rotate();
  if (fd_ < 0) {
    buffer_.clear();
    return;
  }
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // A full disk, an I/O error, a read-only filesystem: this file's recording ends here; the
      // robot is not stopped for it.
      const int error = n < 0 ? errno : ENOSPC;
      const std::size_t last_row = done == 0 ? std::string::npos : buffer_.rfind('\n', done - 1);
      fail(error, size_ + (last_row == std::string::npos ? 0 : last_row + 1));
      return;
    }
    done += static_cast<std::size_t>(n);
  }
  size_ += done;
  buffer_.clear();
}

}  // namespace facetrack::runtime
