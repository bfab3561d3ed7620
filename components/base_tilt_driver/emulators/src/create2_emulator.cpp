#include "facetrack/emulators/create2_emulator.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include "facetrack/base_tilt_driver/create2.h"

namespace facetrack::emulators {

namespace c2 = base_tilt_driver::create2;

Create2Emulator::Create2Emulator(const std::string& link) : pty_(link, 115200) {
  thread_ = std::thread([this] { run(); });
}

Create2Emulator::~Create2Emulator() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

std::string Create2Emulator::port() const { return pty_.port(); }
int Create2Emulator::oi_mode() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return mode_;
}
bool Create2Emulator::streaming() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return streaming_;
}
bool Create2Emulator::wait_for_drive(int right_mm_s, int left_mm_s, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] {
    return !drives_.empty() && drives_.back().right_mm_s == right_mm_s && drives_.back().left_mm_s == left_mm_s;
  });
}

bool Create2Emulator::wait_for_mode(int mode, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return mode_ == mode; });
}

std::vector<Create2Emulator::Drive> Create2Emulator::drives() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return drives_;
}

std::string Create2Emulator::log_csv() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string out = "received_ns,right_mm_s,left_mm_s\n";
  for (const auto& d : drives_)
    out += std::to_string(d.system_ns) + "," + std::to_string(d.right_mm_s) + "," + std::to_string(d.left_mm_s) + "\n";
  return out;
}

void Create2Emulator::inject_garbage(std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::mt19937 rng(static_cast<unsigned>(n));
  for (std::size_t i = 0; i < n; ++i) pending_garbage_.push_back(static_cast<std::uint8_t>(rng()));
}
void Create2Emulator::corrupt_next_frame() {
  std::lock_guard<std::mutex> lock(mutex_);
  corrupt_ = true;
}
void Create2Emulator::drop_next_frame() {
  std::lock_guard<std::mutex> lock(mutex_);
  drop_ = true;
}
void Create2Emulator::set_bump(bool pressed) {
  std::lock_guard<std::mutex> lock(mutex_);
  bumps_ = static_cast<std::uint8_t>(pressed ? (bumps_ | 0x03) : (bumps_ & ~0x03));
}
void Create2Emulator::set_wheel_drop(bool dropped) {
  std::lock_guard<std::mutex> lock(mutex_);
  bumps_ = static_cast<std::uint8_t>(dropped ? (bumps_ | 0x0C) : (bumps_ & ~0x0C));
  if (dropped && mode_ == 2) {  // Safe mode's own protection
    mode_ = 1;
    right_ = left_ = 0;
  }
}

void Create2Emulator::unplug() {
  pty_.unplug();
  std::lock_guard<std::mutex> lock(mutex_);
  plugged_ = false;
  streaming_ = false;
  cmd_.clear();
}

void Create2Emulator::replug() {
  pty_.replug();
  std::lock_guard<std::mutex> lock(mutex_);
  plugged_ = true;
  mode_ = 0;  // the OI restarts: the host must send Start again
}

void Create2Emulator::on_byte(std::uint8_t b) {
  cmd_.push_back(b);
  const std::uint8_t op = cmd_[0];
  std::size_t need = 1;
  switch (op) {
    case c2::kDriveDirect:
      need = 5;
      break;
    case c2::kPauseResume:
      need = 2;
      break;
    case c2::kStream:
      need = cmd_.size() >= 2 ? 2 + cmd_[1] : 2;
      break;
    case c2::kStart:
    case c2::kSafe:
    case c2::kFull:
    case c2::kStop:
      need = 1;
      break;
    default:
      cmd_.clear();
      return;  // an opcode this emulator does not play: ignored
  }
  if (cmd_.size() < need) return;
  switch (op) {
    case c2::kStart:
      mode_ = 1;
      break;
    case c2::kSafe:
      if (mode_ > 0) mode_ = 2;
      break;
    case c2::kFull:
      if (mode_ > 0) mode_ = 3;
      break;
    case c2::kStop:
      mode_ = 0;
      streaming_ = false;
      right_ = left_ = 0;
      break;
    case c2::kDriveDirect: {
      const int r = static_cast<std::int16_t>((cmd_[1] << 8) | cmd_[2]);
      const int l = static_cast<std::int16_t>((cmd_[3] << 8) | cmd_[4]);
      drives_.push_back(
          {std::chrono::steady_clock::now(),
           std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
               .count(),
           r, l});
      if (mode_ >= 2) {
        right_ = r;
        left_ = l;
      }
      break;
    }
    case c2::kStream:
      stream_ids_.assign(cmd_.begin() + 2, cmd_.end());
      streaming_ = mode_ > 0 && !stream_ids_.empty();
      break;
    case c2::kPauseResume:
      streaming_ = cmd_[1] != 0 && mode_ > 0;
      break;
    default:
      break;
  }
  cmd_.clear();
  changed_.notify_all();
}

void Create2Emulator::send_frame(double dt) {
  // Encoders count the commanded direction (they are not quadrature), in 0.4446 mm counts.
  left_counts_ += left_ * dt / c2::kMmPerCount;
  right_counts_ += right_ * dt / c2::kMmPerCount;
  if (!streaming_ || !plugged_) return;
  std::vector<std::uint8_t> f{c2::kFrameHeader, 0};
  for (std::uint8_t id : stream_ids_) {
    f.push_back(id);
    std::uint16_t v = 0;
    if (id == c2::kPacketLeftCount)
      v = static_cast<std::uint16_t>(static_cast<std::int64_t>(std::floor(left_counts_)) & 0xFFFF);
    if (id == c2::kPacketRightCount)
      v = static_cast<std::uint16_t>(static_cast<std::int64_t>(std::floor(right_counts_)) & 0xFFFF);
    if (id == c2::kPacketOiMode) v = static_cast<std::uint16_t>(mode_);
    if (id == c2::kPacketBumps) v = bumps_;
    if (c2::packet_size(id) == 2) f.push_back(static_cast<std::uint8_t>(v >> 8));
    f.push_back(static_cast<std::uint8_t>(v & 0xFF));
  }
  f[1] = static_cast<std::uint8_t>(f.size() - 2);
  std::uint8_t sum = 0;
  for (auto b : f) sum = static_cast<std::uint8_t>(sum + b);
  f.push_back(static_cast<std::uint8_t>(-sum));
  if (corrupt_) {
    f.back() = static_cast<std::uint8_t>(f.back() + 1);
    corrupt_ = false;
  }
  if (drop_) {
    drop_ = false;
    return;
  }
  f.insert(f.begin(), pending_garbage_.begin(), pending_garbage_.end());
  pending_garbage_.clear();
  pty_.write(f.data(), f.size());
}

void Create2Emulator::run() {
  auto last = std::chrono::steady_clock::now();
  std::uint8_t buf[256];
  while (!stop_.load()) {
    const std::size_t n = pty_.read(buf, sizeof buf, 5);
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < n; ++i) on_byte(buf[i]);
    const auto now = std::chrono::steady_clock::now();
    if (now - last >= std::chrono::milliseconds(15)) {
      send_frame(std::chrono::duration<double>(now - last).count());
      last = now;
    }
  }
}

namespace {
const EmulatorRegistry::Registrar registrar("create2", [](const std::string& link) {
  return std::make_unique<Create2Emulator>(link);
});
}  // namespace

}  // namespace facetrack::emulators
