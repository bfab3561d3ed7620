// One serial layer for every device backend: POSIX termios in raw mode, 8N1, no flow control.
//
// Inputs:  a device path and a baud rate.
// Outputs: bytes read with a timeout and bytes written in full; SerialError with one line naming
//          the port (absent, permission denied, unsupported baud, device gone).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace facetrack::base_tilt_driver {

class SerialError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SerialPort {
 public:
  // Opens and configures the port. `device` names the device in errors ("Create 2 base").
  SerialPort(const std::string& path, int baud, const std::string& device);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Up to `size` bytes, waiting at most `timeout_ms` for the first; 0 on timeout. Throws
  // SerialError when the device has gone (unplugged).
  std::size_t read(std::uint8_t* data, std::size_t size, int timeout_ms);
  // Everything, handling partial writes; throws SerialError when the device has gone.
  void write(const std::uint8_t* data, std::size_t size);
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(const std::string& what) const;
  std::string path_, device_;
  int fd_ = -1;
};

}  // namespace facetrack::base_tilt_driver
