// Helpers for tests that run the facetrack binary and read its run folder.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "facetrack/runtime/csv_table.h"

namespace facetrack::test {

// Built with AddressSanitizer or ThreadSanitizer (scripts/test --sanitizers): everything runs
// several times slower, so a real-time bound that a test states for the plain build is scaled by
// kTimingSlack there. The plain build, which CI runs first, holds the bound itself.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr double kTimingSlack = 4.0;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr double kTimingSlack = 4.0;
#else
constexpr double kTimingSlack = 1.0;
#endif
#else
constexpr double kTimingSlack = 1.0;
#endif

struct ProcessResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs FACETRACK_BIN with `args`, killed after `timeout_s`.
ProcessResult run_facetrack(const std::vector<std::string>& args, int timeout_s = 120);
// The same, started through `wrapper` (e.g. xvfb-run -a).
ProcessResult run_facetrack_under(const std::vector<std::string>& wrapper, const std::vector<std::string>& args,
                                  int timeout_s = 120);

// The repository's folders.
std::string source_dir();
std::string config_path(const std::string& name);  // config/<name>

// A fresh empty folder under the test's temp dir.
std::string fresh_dir(const std::string& name);

// Writes `text` to a file in a fresh folder and returns its path.
std::string write_file(const std::string& dir, const std::string& name, const std::string& text);
std::string read_file(const std::string& path);
// 1-based number of the first line of `text` that starts with `marker`; -1 when none does.
int line_of(const std::string& text, const std::string& marker);
// What `f` throws (its what()), or "no error".
std::string error_of(const std::function<void()>& f);

// sim.yaml with line replacements (whole lines matching `from` at their start are replaced).
std::string sim_config_with(const std::vector<std::pair<std::string, std::string>>& replacements);

// A CSV file as columns, by header name: the run folder's own reader (runtime/csv_table.h), so
// the tests read the files as the runner and `report` do. Rows cut short are skipped.
using Csv = runtime::CsvTable;
Csv read_csv(const std::string& path);
// A CSV file's rows as text, without its header line.
std::vector<std::string> csv_lines(const std::string& path);

// A DDS domain id no other running test process holds: the first free one of 1..232, held (an
// exclusive lock under /tmp/facetrack-test-domains) until this process exits. `slot` asks for
// further ids in the same process: test_domain(0) != test_domain(1).
int test_domain(int slot = 0);

// "domain=<test_domain()>", for a --set.
std::string domain_setting();

// Runs `command` (run or launch) on `config` into a fresh run folder named `name`, on this test's
// domain, with extra --set overrides; expects exit 0 and returns the run folder.
std::string run_config(const std::string& command, const std::string& config, const std::string& name,
                       const std::vector<std::string>& extra = {});

// The least-squares slope of log|column| against time (s) over [from, to], from a
// tracking_command.csv; -slope is the decay rate.
double log_slope(const Csv& cmd, const std::string& column, double from, double to);

// Root mean square of a column over rows with time in [from, to].
double rms(const Csv& cmd, const std::string& column, double from, double to);

// A field as text that compares equal exactly when the values do: integers as written (64-bit
// ones come as JSON strings), other numbers by their double, text without its quotes.
std::string canonical(std::string field);
// A CSV row, and a JSON array of numbers and strings (what the outside Node readers print), each
// field canonical() and joined with '|': a logged row and a decoded message compare as text.
std::string canonical_csv_row(const std::string& row);
std::string canonical_json_row(const std::string& json);

// tests/outside/<name>, installed into `dir` with npm ci from its lockfile (and its scripts
// copied): `dir`, or "" when npm failed (dir/npm.log says why).
std::string node_package(const std::string& name, const std::string& dir);

// A deployment config in `dir` (secure.yaml): sim.yaml on `domain`, with dds.secure `secure`
// and dds.keystore `keystore` ("" for none).
std::string secure_config(const std::string& dir, int domain, const std::string& keystore, const std::string& secure);
// A keystore for that deployment in fresh_dir(name), made as the README says: init, add, permissions.
std::string make_keystore(const std::string& name, int domain);

}  // namespace facetrack::test
