#include "facetrack/runtime/config_reader.h"

#include <yaml-cpp/eventhandler.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

namespace facetrack::config {
namespace {

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string hex_byte(unsigned v) {
  const char* digits = "0123456789abcdef";
  return {digits[(v >> 4) & 0xf], digits[v & 0xf]};
}

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

// Records which file every key path comes from.
void record_files(const YAML::Node& node, const std::string& prefix, const std::string& file,
                  std::map<std::string, std::string>& file_of) {
  if (!node.IsMap()) return;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string kp = prefix.empty() ? it->first.Scalar() : prefix + "." + it->first.Scalar();
    file_of[kp] = file;
    record_files(it->second, kp, file, file_of);
  }
}

// `over` merged into `base`, maps key by key; anything else replaces.
void merge(YAML::Node base, const YAML::Node& over) {
  for (auto it = over.begin(); it != over.end(); ++it) {
    const std::string key = it->first.Scalar();
    YAML::Node b = base[key];
    if (b.IsDefined() && b.IsMap() && it->second.IsMap())
      merge(b, it->second);
    else
      base[key] = it->second;
  }
}

// Refuses a key given twice in one map: yaml-cpp would keep both, and one would be ignored.
void refuse_duplicates(const YAML::Node& node, const std::string& prefix, const std::string& file) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      refuse_duplicates(node[i], prefix + "[" + std::to_string(i) + "]", file);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = it->first.Scalar();
    const std::string kp = prefix.empty() ? key : prefix + "." + key;
    const int line = it->first.Mark().line + 1;
    auto [at, fresh] = first_line.emplace(key, line);
    if (!fresh)
      throw ConfigError(file + ":" + std::to_string(line) + ": " + kp + ": duplicate key (first given at line " +
                        std::to_string(at->second) + ")");
    refuse_duplicates(it->second, kp, file);
  }
}

// A config file's text: refused when it is not a regular file of at most kMaxConfigBytes of text.
// A device (/dev/zero, /dev/urandom) or a pipe would be read forever, and a huge file would be held
// in memory several times over by the YAML tree.
std::string read_text(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw ConfigError(file + ": is a folder, not a config file");
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw ConfigError(file + ": cannot open config file");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw ConfigError(file + ": not a regular file (a device, a pipe or a socket), not a config file");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxConfigBytes) {
    ::close(fd);
    throw ConfigError(file + ": " + std::to_string(st.st_size) + " bytes, more than a config file may have (" +
                      std::to_string(kMaxConfigBytes) + ")");
  }
  std::string s(kMaxConfigBytes + 1, '\0');  // one more byte: a file that grew since fstat is refused too
  std::size_t got = 0;
  while (got < s.size()) {
    const ssize_t n = ::read(fd, s.data() + got, s.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw ConfigError(file + ": cannot read config file: " + why);
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (got > kMaxConfigBytes)
    throw ConfigError(file + ": more than a config file may have (" + std::to_string(kMaxConfigBytes) + " bytes)");
  s.resize(got);
  int line = 1;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') ++line;
    if ((u < 0x20 && c != '\n' && c != '\r' && c != '\t') || u == 0x7f)
      throw ConfigError(file + ":" + std::to_string(line) + ": not a text file (control byte 0x" + hex_byte(u) + ")");
  }
  return s;
}

// Counts the values of a tree as a reader walks it, aliases expanded, up to kMaxConfigValues: an
// alias bomb (each level a list of aliases of the one before) is a few hundred bytes of text and
// 10^9 values once walked. An alias inside its own anchor (`a: &a [*a]`) makes yaml-cpp's tree a
// cycle, which every walk would follow until the stack overflows: the depth is capped too.
// The broken rule, or "" when the tree is within both.
std::string beyond_bounds(const YAML::Node& node, std::size_t& count, std::size_t depth) {
  if (++count > kMaxConfigValues)
    return "more than " + std::to_string(kMaxConfigValues) + " values once its aliases are expanded (an alias bomb?)";
  if (depth > kMaxConfigDepth)
    return "nested more than " + std::to_string(kMaxConfigDepth) + " deep (an alias inside its own anchor?)";
  std::string broken;
  if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end() && broken.empty(); ++it) {
      broken = beyond_bounds(it->first, count, depth + 1);
      if (broken.empty()) broken = beyond_bounds(it->second, count, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (auto it = node.begin(); it != node.end() && broken.empty(); ++it)
      broken = beyond_bounds(*it, count, depth + 1);
  }
  return broken;
}

// Refuses a tree beyond those bounds; in a file (`in_file`), naming the line and the top-level
// key where it went beyond them.
void refuse_alias_bomb(const YAML::Node& root, const std::string& where, bool in_file) {
  std::size_t count = 0;
  if (!root.IsMap() || !in_file) {
    if (const std::string broken = beyond_bounds(root, count, 0); !broken.empty())
      throw ConfigError(where + ": " + broken);
    return;
  }
  for (auto it = root.begin(); it != root.end(); ++it) {
    std::string broken = beyond_bounds(it->first, count, 1);
    if (broken.empty()) broken = beyond_bounds(it->second, count, 1);
    if (!broken.empty())
      throw ConfigError(where + ":" + std::to_string(it->first.Mark().line + 1) + ": " + it->first.Scalar() + ": " +
                        broken);
  }
}

// Where each document of a text starts, as the parser meets them; no node is built, so an alias
// bomb costs nothing here.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// One YAML document of `text`, named `where` in errors: a second document would be dropped.
// Not YAML::LoadAll: on some malformed text (",_\yaml") yaml-cpp 0.7's parser reports a new
// document forever without moving on (the fuzzer found it), so a document counts only where it
// starts further on than the one before.
YAML::Node load_one(const std::string& text, const std::string& where) {
  YAML::Node root;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts docs;
    while (docs.starts.size() < 2) {
      const std::size_t before = docs.starts.size();
      if (!parser.HandleNextDocument(docs)) break;
      if (docs.starts.size() == before) break;
      if (before == 1 && docs.starts[1].pos <= docs.starts[0].pos) {
        docs.starts.pop_back();  // no progress: the parser's loop, not a document
        break;
      }
    }
    if (docs.starts.size() > 1)
      throw ConfigError(where + ":" + std::to_string(docs.starts[1].line + 1) +
                        ": a second YAML document (a config is one document: remove the '---' and what follows)");
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  refuse_alias_bomb(root, where, true);
  return root;
}

YAML::Node load_file(const std::string& file, std::map<std::string, std::string>& file_of, int depth) {
  YAML::Node root = load_one(read_text(file), file);
  refuse_duplicates(root, "", file);
  if (!root.IsMap()) throw ConfigError(file + ":1: the config must be a YAML map");
  const YAML::Node ext = root["extends"];
  if (!ext.IsDefined()) {
    record_files(root, "", file, file_of);
    return root;
  }
  const std::string at = file + ":" + std::to_string(ext.Mark().line + 1) + ": extends";
  if (!ext.IsScalar()) throw ConfigError(at + ": must be a file name");
  if (depth > 8) throw ConfigError(at + ": more than 8 files deep (a cycle?)");
  std::filesystem::path base_path = ext.Scalar();
  if (base_path.is_relative()) base_path = std::filesystem::path(file).parent_path() / base_path;
  // The error_code form: a name the filesystem refuses (too long, say) is a refusal, not a throw
  // of std::filesystem_error out of the reader (the fuzzer found it).
  std::error_code ec;
  const bool regular = std::filesystem::is_regular_file(base_path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw ConfigError(at + ": cannot look at " + base_path.string() + ": " + ec.message());
  if (!regular) throw ConfigError(at + ": file not found: " + base_path.string());
  YAML::Node base = load_file(base_path.string(), file_of, depth + 1);
  root.remove("extends");
  record_files(root, "", file, file_of);
  merge(base, root);
  return base;
}

}  // namespace

Rule positive() {
  return {[](double v) { return v > 0 ? std::string() : "must be > 0"; }, "> 0"};
}
Rule non_negative() {
  return {[](double v) { return v >= 0 ? std::string() : "must be >= 0"; }, ">= 0"};
}
Rule in_range(double lo, double hi) {
  const std::string text = "in [" + format_number(lo) + ", " + format_number(hi) + "]";
  return {[lo, hi, text](double v) { return (v >= lo && v <= hi) ? std::string() : "must be " + text; }, text};
}

ConfigNode::ConfigNode(YAML::Node node, std::string path, std::shared_ptr<const Source> source)
    : node_(std::move(node)),
      path_(std::move(path)),
      source_(std::move(source)),
      read_(std::make_shared<std::set<std::string>>()),
      children_(std::make_shared<std::vector<ConfigNode>>()) {}

ConfigNode ConfigNode::load(const std::string& file, const std::vector<std::string>& overrides) {
  auto source = std::make_shared<Source>();
  source->file = file;
  YAML::Node root = load_file(file, source->file_of, 0);

  for (const std::string& ov : overrides) {
    const auto eq = ov.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError("--set " + ov + ": expected key.path=value");
    const std::string key = ov.substr(0, eq);
    if (eq + 1 == ov.size())
      throw ConfigError("--set " + key + ": empty value (give a YAML value, e.g. null for the default)");
    YAML::Node value;
    try {
      value = YAML::Load(ov.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw ConfigError("--set " + key + ": value is not valid YAML: " + e.msg);
    }
    refuse_alias_bomb(value, "--set " + key, false);
    // Walk the path with fresh handles: yaml-cpp nodes are references, so assigning to a reused
    // handle would overwrite the node it points at instead of moving down.
    // getline drops a trailing empty part ("camera." would set camera itself): look at the text.
    if (key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos)
      throw ConfigError("--set " + key + ": empty key in path");
    std::vector<std::string> parts;
    std::stringstream ss(key);
    for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
    std::vector<YAML::Node> chain{root};
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node next = chain.back()[parts[i]];
      if (next.IsDefined() && !next.IsMap() && !next.IsNull())
        throw ConfigError("--set " + key + ": " + parts[i] + " is not a map");
      if (!next.IsDefined() || next.IsNull()) {
        chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
        next = chain.back()[parts[i]];
      }
      chain.push_back(next);
    }
    chain.back()[parts.back()] = value;
    source->overridden.insert(key);
  }
  return ConfigNode(root, "", source);
}

std::string ConfigNode::key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

std::string ConfigNode::file_of(const std::string& key) const {
  const std::string kp = key_path(key);
  if (source_->overridden.count(kp)) return source_->file;
  auto it = source_->file_of.find(kp);
  return it == source_->file_of.end() ? source_->file : it->second;
}

std::string ConfigNode::where(const YAML::Node& node, const std::string& kp) const {
  if (source_->overridden.count(kp)) return "--set " + kp;
  auto it = source_->file_of.find(kp);
  const std::string& file = it == source_->file_of.end() ? source_->file : it->second;
  const YAML::Mark mark = node.Mark();
  if (mark.line >= 0) return file + ":" + std::to_string(mark.line + 1) + ": " + kp;
  return file + ": " + kp;
}

void ConfigNode::fail(const std::string& key, const std::string& rule) const {
  const std::string kp = key.empty() ? path_ : key_path(key);
  // A key that is absent has no line of its own: name the file only.
  const YAML::Node n = key.empty() ? node_ : get(key);
  throw ConfigError(where(n, kp) + ": " + rule);
}

YAML::Node ConfigNode::get(const std::string& key) const {
  if (!node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  for (auto it = node_.begin(); it != node_.end(); ++it)
    if (it->first.Scalar() == key) return it->second;
  return YAML::Node(YAML::NodeType::Undefined);
}

bool ConfigNode::has(const std::string& key) const {
  YAML::Node n = get(key);
  return n.IsDefined() && !n.IsNull();
}

double ConfigNode::to_number(const YAML::Node& n, const std::string& key, bool integral) const {
  const std::string kind = integral ? "an integer" : "a number";
  if (!n.IsScalar()) throw ConfigError(where(n, key) + ": must be " + kind + ", got " + scalar_text(n));
  const std::string& text = n.Scalar();
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value) || (integral && value != std::floor(value)))
    throw ConfigError(where(n, key) + ": must be " + kind + ", got '" + text + "'");
  return value;
}

void ConfigNode::check(const YAML::Node& n, const std::string& key, double value, const Rule& rule) const {
  if (!rule) return;
  const std::string broken = rule(value);
  if (!broken.empty()) throw ConfigError(where(n, key) + ": " + broken + ", got " + format_number(value));
}

double ConfigNode::number(const std::string& key, double fallback, const Rule& rule) {
  read_->insert(key);
  YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  const double v = to_number(n, key_path(key), false);
  check(n, key_path(key), v, rule);
  return v;
}

long ConfigNode::integer(const std::string& key, long fallback, const Rule& rule) {
  return integral<long>(key, fallback, rule);
}

template <class N>
N ConfigNode::integral(const std::string& key, N fallback, const Rule& rule) {
  read_->insert(key);
  YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  const std::string kp = key_path(key);
  const double v = to_number(n, kp, true);
  // Range-checked before narrowing: 4294967616 is no uint32 (it would wrap to 320), 1e23 no
  // uint64 (it would saturate). Digits are read exactly; "1e3" through the double.
  const std::string& text = n.Scalar();
  const bool digits = text.find_first_not_of("+-0123456789") == std::string::npos;
  using Limits = std::numeric_limits<N>;
  bool fits = false;
  N out{};
  if (digits && text.find('-') != std::string::npos) {
    errno = 0;
    const long long x = std::strtoll(text.c_str(), nullptr, 10);
    fits = errno == 0 && (Limits::is_signed ? x >= static_cast<long long>(Limits::min()) : x >= 0) &&
           (x < 0 || static_cast<unsigned long long>(x) <= static_cast<unsigned long long>(Limits::max()));
    out = static_cast<N>(x);
  } else if (digits) {
    errno = 0;
    const unsigned long long x = std::strtoull(text.c_str(), nullptr, 10);
    fits = errno == 0 && x <= static_cast<unsigned long long>(Limits::max());
    out = static_cast<N>(x);
  } else {
    // Below 2^63 (2^64 unsigned) in magnitude, as a double can say exactly.
    const double top = Limits::is_signed ? 9223372036854775808.0 : 18446744073709551616.0;
    fits = v < top && v <= static_cast<double>(Limits::max()) && v >= static_cast<double>(Limits::min());
    if (fits) out = static_cast<N>(v);
  }
  if (!fits)
    throw ConfigError(where(n, kp) + ": must be an integer in [" + std::to_string(Limits::min()) + ", " +
                      std::to_string(Limits::max()) + "], got '" + text + "'");
  check(n, kp, v, rule);
  return out;
}

template int ConfigNode::integral<int>(const std::string&, int, const Rule&);
template std::uint32_t ConfigNode::integral<std::uint32_t>(const std::string&, std::uint32_t, const Rule&);
template std::uint64_t ConfigNode::integral<std::uint64_t>(const std::string&, std::uint64_t, const Rule&);
template long ConfigNode::integral<long>(const std::string&, long, const Rule&);

bool ConfigNode::boolean(const std::string& key, bool fallback) {
  read_->insert(key);
  YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (n.IsScalar()) {
    const std::string& t = n.Scalar();
    if (t == "true") return true;
    if (t == "false") return false;
  }
  throw ConfigError(where(n, key_path(key)) + ": must be true or false, got " + scalar_text(n));
}

std::string ConfigNode::string(const std::string& key, const std::string& fallback) {
  read_->insert(key);
  YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (!n.IsScalar()) throw ConfigError(where(n, key_path(key)) + ": must be a string, got " + scalar_text(n));
  return n.Scalar();
}

std::string ConfigNode::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& choices) {
  const std::string v = string(key, fallback);
  for (const auto& c : choices)
    if (c == v) return v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  throw ConfigError(where(get(key), key_path(key)) + ": must be one of " + list + ", got '" + v + "'");
}

std::array<double, 3> ConfigNode::vector3(const std::string& key, const std::array<double, 3>& fallback,
                                          const Rule& rule) {
  read_->insert(key);
  YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (!n.IsSequence() || n.size() != 3)
    throw ConfigError(where(n, key_path(key)) + ": must be a list of 3 numbers, got " +
                      (n.IsSequence() ? "a list of " + std::to_string(n.size()) : scalar_text(n)));
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string kp = key_path(key) + "[" + std::to_string(i) + "]";
    out[i] = to_number(n[i], kp, false);
    check(n[i], kp, out[i], rule);
  }
  return out;
}

std::vector<std::vector<double>> ConfigNode::rows(const std::string& key, std::size_t columns) {
  read_->insert(key);
  YAML::Node n = get(key);
  std::vector<std::vector<double>> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  const std::string rule = "must be a list of rows of " + std::to_string(columns) + " numbers";
  if (!n.IsSequence()) throw ConfigError(where(n, key_path(key)) + ": " + rule + ", got " + scalar_text(n));
  for (std::size_t r = 0; r < n.size(); ++r) {
    const std::string kp = key_path(key) + "[" + std::to_string(r) + "]";
    if (!n[r].IsSequence() || n[r].size() != columns) throw ConfigError(where(n[r], kp) + ": " + rule);
    std::vector<double> row;
    for (std::size_t c = 0; c < columns; ++c) row.push_back(to_number(n[r][c], kp, false));
    out.push_back(row);
  }
  return out;
}

ConfigNode ConfigNode::child(const std::string& key, bool required) {
  // The same map twice is the same ConfigNode, with one record of the keys read in it.
  for (const ConfigNode& c : *children_)
    if (c.path_ == key_path(key)) return c;
  read_->insert(key);
  YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (required) fail(key, "required key is missing");
    ConfigNode empty(YAML::Node(YAML::NodeType::Map), key_path(key), source_);
    children_->push_back(empty);
    return empty;
  }
  if (!n.IsMap()) throw ConfigError(where(n, key_path(key)) + ": must be a map, got " + scalar_text(n));
  ConfigNode c(n, key_path(key), source_);
  children_->push_back(c);
  return c;
}

void ConfigNode::finish() const {
  if (node_.IsMap()) {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (!read_->count(key)) {
        const std::string kp = key_path(key);
        auto f = source_->file_of.find(kp);
        const std::string& file = f == source_->file_of.end() ? source_->file : f->second;
        // A key merged in by extends is a new node without a line; its value keeps the line.
        const int line = it->first.Mark().line >= 0 ? it->first.Mark().line : it->second.Mark().line;
        std::string at = file + ":" + std::to_string(line + 1) + ": " + kp;
        // A key that only --set gave, perhaps with new maps on its way: name the --set.
        for (const std::string& o : source_->overridden)
          if (o == kp || o.rfind(kp + ".", 0) == 0) at = "--set " + o;
        throw ConfigError(at + ": unknown key");
      }
    }
  }
  for (const auto& c : *children_) c.finish();
}

}  // namespace facetrack::config
