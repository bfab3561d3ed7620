#include "facetrack/runtime/heartbeat.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>

namespace facetrack::runtime {

namespace {
constexpr std::size_t kPageBytes = 4096;
static_assert(HeartbeatPage::kMaxSlots * sizeof(std::atomic<std::int64_t>) <= kPageBytes);
static_assert(std::atomic<std::int64_t>::is_always_lock_free, "a lock in shared memory would not be shared");

std::atomic<std::int64_t>* map(int fd) {
  void* p = ::mmap(nullptr, kPageBytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  return p == MAP_FAILED ? nullptr : static_cast<std::atomic<std::int64_t>*>(p);
}
}  // namespace

std::int64_t monotonic_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

HeartbeatPage::HeartbeatPage(std::vector<std::string> names) : names_(std::move(names)) {
  if (names_.size() > kMaxSlots) throw std::runtime_error("heartbeat: more than 16 components in one process");
  fd_ = ::memfd_create("facetrack-heartbeat", MFD_CLOEXEC);
  if (fd_ < 0 || ::ftruncate(fd_, kPageBytes) != 0 || (slots_ = map(fd_)) == nullptr) {
    const std::string why = std::strerror(errno);
    if (fd_ >= 0) ::close(fd_);
    throw std::runtime_error("heartbeat page: " + why);
  }
  clear();
}

HeartbeatPage::~HeartbeatPage() {
  if (slots_ != nullptr) ::munmap(slots_, kPageBytes);
  if (fd_ >= 0) ::close(fd_);
}

std::string HeartbeatPage::env_value() const {
  std::string v = std::to_string(fd_) + ":";
  for (std::size_t i = 0; i < names_.size(); ++i) v += (i ? "," : "") + names_[i];
  return v;
}

std::int64_t HeartbeatPage::beat(std::size_t i) const { return slots_[i].load(std::memory_order_relaxed); }

void HeartbeatPage::clear() {
  for (std::size_t i = 0; i < kMaxSlots; ++i) slots_[i].store(0, std::memory_order_relaxed);
}

std::atomic<std::int64_t>* heartbeat_slot(const std::string& component) {
  // Mapped once per process, whichever component asks first.
  static std::once_flag once;
  static std::atomic<std::int64_t>* slots = nullptr;
  static std::vector<std::string> names;
  std::call_once(once, [] {
    const char* env = std::getenv(HeartbeatPage::kEnv);
    if (env == nullptr) return;
    const std::string v = env;
    const auto colon = v.find(':');
    if (colon == std::string::npos) return;
    const int fd = std::atoi(v.substr(0, colon).c_str());
    for (std::size_t at = colon + 1; at <= v.size();) {
      const auto comma = v.find(',', at);
      names.push_back(v.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
    if (names.size() > HeartbeatPage::kMaxSlots) return;
    slots = map(fd);
    ::close(fd);  // the mapping stays; the fd must not leak into what this process starts
  });
  if (slots == nullptr) return nullptr;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == component) return &slots[i];
  return nullptr;
}

}  // namespace facetrack::runtime
