// The deployment config loader and validator (deployment.h, config_reader.h): a YAML file, with
// `extends:` to the real config/sim.yaml beside it, and `--set` overrides. The input is the file;
// lines after a line "#--set" are overrides. It loads, or it is refused with one ConfigError line
// that names the file; nothing else ever comes out of it.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "facetrack/app/deployment.h"
#include "facetrack/runtime/config_reader.h"
#include "fuzz.h"

namespace fs = std::filesystem;

namespace {
// A folder of this process's with copies of sim.yaml and its profile, for `extends: sim.yaml`.
const fs::path& folder() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("facetrack-fuzz-config-" + std::to_string(::getpid()));
    fs::create_directories(d);
    const fs::path config = fs::path(FACETRACK_SOURCE_DIR) / "config";
    for (const char* f : {"sim.yaml", "fastdds_loopback.xml"})
      fs::copy_file(config / f, d / f, fs::copy_options::overwrite_existing);
    return d;
  }();
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string yaml = text;
  std::vector<std::string> overrides;
  if (const auto cut = text.find("#--set\n"); cut != std::string::npos) {
    yaml = text.substr(0, cut);
    std::istringstream lines(text.substr(cut + 7));
    for (std::string line; std::getline(lines, line);) overrides.push_back(line);
  }
  const fs::path file = folder() / "input.yaml";
  std::ofstream(file, std::ios::binary | std::ios::trunc) << yaml;
  try {
    const facetrack::app::Deployment d = facetrack::app::load_deployment(file.string(), overrides);
    FUZZ_CHECK(facetrack::runtime::valid_robot_name(d.robot), "a loaded robot name is valid");
    FUZZ_CHECK(d.domain >= 0 && d.domain <= 232, "a loaded domain is in range");
    FUZZ_CHECK(d.duration > 0, "a loaded duration is positive");
    // What it prints reads back the same.
    std::ostringstream shown;
    facetrack::app::print_deployment(shown, d);
    const fs::path again = folder() / "shown.yaml";
    std::ofstream(again, std::ios::binary | std::ios::trunc) << shown.str();
    std::ostringstream reshown;
    facetrack::app::print_deployment(reshown, facetrack::app::load_deployment(again.string(), {}));
    FUZZ_CHECK(reshown.str() == shown.str(), "a printed config reads back the same");
  } catch (const facetrack::config::ConfigError& e) {
    const std::string why = e.what();
    FUZZ_CHECK(!why.empty() && why.find('\n') == std::string::npos, "a refusal is one line");
  }
  return 0;
}
