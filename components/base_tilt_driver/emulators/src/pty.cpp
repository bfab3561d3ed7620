#include "facetrack/emulators/pty.h"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace facetrack::emulators {

Pty::Pty(const std::string& link, int baud) : link_(link), baud_(baud) {
  std::lock_guard<std::mutex> lock(mutex_);
  open_locked();
}

Pty::~Pty() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (master_ >= 0) ::close(master_);
  // Only our own link: another emulator may have been given the same path since.
  std::error_code ec;
  if (!link_.empty() && std::filesystem::read_symlink(link_, ec) == slave_) std::filesystem::remove(link_, ec);
}

void Pty::open_locked() {
  int slave = -1;
  char name[256];
  if (openpty(&master_, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
  termios tio{};
  tcgetattr(slave, &tio);
  cfmakeraw(&tio);
  tcsetattr(slave, TCSANOW, &tio);
  ::close(slave);  // the driver opens it; until then the master reports a hang-up
  fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  // A process this one starts (a test's launch) must not hold the device open: unplug() closes
  // the only master, so the driver's end sees the hang-up.
  fcntl(master_, F_SETFD, FD_CLOEXEC);
  const std::string previous = slave_;
  slave_ = name;
  if (!link_.empty()) {
    std::error_code ec;
    // Only a link is ever replaced: a file or a folder at that path is someone's data.
    const auto status = std::filesystem::symlink_status(link_, ec);
    if (!ec && std::filesystem::exists(status) && !std::filesystem::is_symlink(status)) {
      ::close(master_);
      master_ = -1;
      throw LinkRefused(link_ + ": is a " +
                        (std::filesystem::is_directory(status) ? std::string("folder") : std::string("file")) +
                        ", not a link: the emulator replaces only a link; give another --link");
    }
    const std::filesystem::path target = std::filesystem::read_symlink(link_, ec);
    // A link to a live pty that is not ours (a replug replaces our own) belongs to another
    // emulator: taking it over would cut that one's device away from its driver.
    if (!ec && target != previous && std::filesystem::exists(target)) {
      ::close(master_);
      master_ = -1;
      throw LinkRefused(link_ + ": already the port of another emulator (" + target.string() +
                        "); stop that one first, or give another --link");
    }
    std::filesystem::remove(link_, ec);
    std::filesystem::create_symlink(slave_, link_);
  }
}

bool Pty::speed_matches_locked() const {
  termios tio{};
  if (master_ < 0 || tcgetattr(master_, &tio) != 0) return true;
  const speed_t s = cfgetospeed(&tio);
  const speed_t want = baud_ == 115200 ? B115200 : baud_ == 57600 ? B57600 : baud_ == 1000000 ? B1000000 : s;
  return s == want;
}

std::string Pty::port() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return link_.empty() ? slave_ : link_;
}

std::size_t Pty::read(std::uint8_t* data, std::size_t size, int timeout_ms) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (master_ >= 0) {
      pollfd p{master_, POLLIN, 0};
      ::poll(&p, 1, timeout_ms);
      if (p.revents & POLLIN) {
        const ssize_t n = ::read(master_, data, size);
        return n > 0 && speed_matches_locked() ? static_cast<std::size_t>(n) : 0;
      }
      if (!(p.revents & POLLHUP)) return 0;
    }
  }
  // Unplugged, or nobody has the port open yet (poll answers at once): wait without spinning.
  std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
  return 0;
}

void Pty::write(const std::uint8_t* data, std::size_t size) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (master_ < 0 || !speed_matches_locked()) return;
  const ssize_t n = ::write(master_, data, size);
  (void)n;
}

void Pty::unplug() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (master_ >= 0) ::close(master_);
  master_ = -1;
}

void Pty::replug() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (master_ >= 0) ::close(master_);
  open_locked();
}

}  // namespace facetrack::emulators
