#include "facetrack/base_tilt_driver/serial.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace facetrack::base_tilt_driver {
namespace {

speed_t speed_of(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    case 4000000:
      return B4000000;
    default:
      return B0;
  }
}

}  // namespace

SerialPort::SerialPort(const std::string& path, int baud, const std::string& device) : path_(path), device_(device) {
  const speed_t speed = speed_of(baud);
  if (speed == B0) throw SerialError(path + ": " + device + ": unsupported baud rate " + std::to_string(baud));
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int e = errno;
    if (e == ENOENT) throw SerialError(path + ": " + device + ": no such serial port");
    if (e == EACCES)
      throw SerialError(path + ": " + device + ": permission denied (is the user in the dialout group?)");
    if (e == EBUSY) throw SerialError(path + ": " + device + ": port is busy");
    throw SerialError(path + ": " + device + ": cannot open: " + std::strerror(e));
  }
  // One driver per device: a second process (another deployment's driver) is refused the port
  // instead of interleaving its commands with ours.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw SerialError(path + ": " + device + ": in use by another process (another driver on this device?)");
  }
  termios tio{};
  if (tcgetattr(fd_, &tio) != 0) fail("not a serial port");
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS | PARENB);
  tio.c_cflag = (tio.c_cflag & ~static_cast<tcflag_t>(CSIZE)) | CS8;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (cfsetispeed(&tio, speed) != 0 || cfsetospeed(&tio, speed) != 0 || tcsetattr(fd_, TCSANOW, &tio) != 0)
    fail("cannot configure " + std::to_string(baud) + " baud 8N1");
  tcflush(fd_, TCIOFLUSH);
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

void SerialPort::fail(const std::string& what) const {
  throw SerialError(path_ + ": " + device_ + ": " + what + (errno ? std::string(": ") + std::strerror(errno) : ""));
}

std::size_t SerialPort::read(std::uint8_t* data, std::size_t size, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r < 0 && errno != EINTR) fail("poll failed");
  if (r <= 0) return 0;
  if (p.revents & (POLLERR | POLLNVAL)) fail("device gone");
  const ssize_t n = ::read(fd_, data, size);
  if (n > 0) return static_cast<std::size_t>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  // A hang-up with nothing left to read: the adapter was unplugged (or the pty's other end closed).
  errno = n == 0 ? 0 : errno;
  fail("device gone");
}

void SerialPort::write(const std::uint8_t* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd_, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, 100) <= 0 || (p.revents & (POLLERR | POLLHUP | POLLNVAL))) fail("write timed out");
      continue;
    }
    fail("device gone");
  }
}

}  // namespace facetrack::base_tilt_driver
