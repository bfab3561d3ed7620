#include "facetrack/runtime/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <mutex>

namespace facetrack::runtime {

std::shared_ptr<spdlog::logger> component_logger(const std::string& name) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto existing = spdlog::get(name)) return existing;
  auto logger = spdlog::stdout_color_mt(name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  logger->flush_on(spdlog::level::info);
  return logger;
}

}  // namespace facetrack::runtime
