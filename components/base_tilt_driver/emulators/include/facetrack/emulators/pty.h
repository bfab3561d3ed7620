// The device side of an emulated serial link: a pseudo-terminal master in raw mode, optionally
// reached through a symlink that survives unplug()/replug() (as a udev name would).
#pragma once

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>

namespace facetrack::emulators {

// The link path cannot be the port: it is another emulator's link, or a file or folder that is
// not a link (replacing it would delete someone's data).
class LinkRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Pty {
 public:
  // `baud`: the device's line speed. The pty shares its termios with the driver's end, so a
  // driver set to another speed is seen, and every byte either way is lost, as on a real UART.
  Pty(const std::string& link, int baud);
  ~Pty();
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;

  std::string port() const;  // the link, or the slave's /dev/pts path
  // Waits up to timeout_ms for bytes from the driver; 0 when there are none, nobody has the port
  // open yet, or the link is unplugged.
  std::size_t read(std::uint8_t* data, std::size_t size, int timeout_ms);
  // Best effort, like a real link: bytes nobody reads are lost.
  void write(const std::uint8_t* data, std::size_t size);
  void unplug();  // the master closes: the driver's end sees a hang-up
  void replug();  // a new pty behind the same link

 private:
  void open_locked();
  bool speed_matches_locked() const;
  mutable std::mutex mutex_;  // the fd is closed and reopened under it, never while in use
  std::string link_;
  std::string slave_;
  int master_ = -1;
  int baud_;
};

}  // namespace facetrack::emulators
