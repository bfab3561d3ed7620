// facetrack keystore: the certificates, keys and signed documents of a secure deployment
// (runtime/security.h has the layout).
//   keystore init DIR                 two CAs: identity and permissions
//   keystore add DIR [NAME...]        a certificate and key per component and for the tools
//   keystore permissions DIR CONFIG   governance and each identity's permissions, signed
#include <sys/stat.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "facetrack/app/cli.h"
#include "facetrack/app/deployment.h"
#include "facetrack/app/keystore.h"
#include "facetrack/runtime/config_reader.h"
#include "facetrack/runtime/security.h"
#include "facetrack/runtime/topics.h"

namespace facetrack::app {

namespace fs = std::filesystem;
namespace sec = runtime::security;

namespace {

const char* kUsage =
    "usage: facetrack keystore init DIR [--days N]\n"
    "       facetrack keystore add DIR [NAME...] [--days N]\n"
    "       facetrack keystore permissions DIR CONFIG [--set key.path=value]... [--days N]\n"
    "\n"
    "Makes the keystore of a secure deployment (dds.secure: on, dds.keystore: DIR):\n"
    "  init         an identity CA and a separate permissions CA (P-256, valid 10 years)\n"
    "  add          a certificate and private key (mode 0600) for each NAME: a component, or\n"
    "               'tools' for topics, echo, hz, status and record, or 'bridge'; no NAME: all\n"
    "               of them\n"
    "  permissions  governance.p7s (no unauthenticated participant; discovery, liveliness and\n"
    "               payloads encrypted) and, for each identity, permissions.p7s: a component may\n"
    "               publish the topics it owns and read what it needs, the tools and the\n"
    "               bridge only read\n"
    "  --days N     how long certificates and permissions are valid (default 365)\n"
    "Never commit a keystore: .gitignore leaves out keystore/ and *.key.pem.\n";

std::vector<std::string> identities() {
  std::vector<std::string> names = runtime::pipeline_components();
  names.push_back(kToolsIdentity);
  names.push_back(kBridgeIdentity);
  return names;
}

int days_of(const std::string& text) {
  try {
    std::size_t used = 0;
    const int days = std::stoi(text, &used);
    if (used == text.size() && days >= 1 && days <= 36500) return days;
  } catch (...) {
  }
  throw UsageError{"keystore: --days: must be a whole number of days from 1 to 36500, got '" + text + "'"};
}

void make_private_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw sec::SecurityError(dir.string() + ": cannot create: " + ec.message());
  ::chmod(dir.c_str(), 0700);
}

void write_text(const std::string& file, const std::string& text) {
  std::ofstream out(file, std::ios::trunc);
  out << text;
  if (!out.flush()) throw sec::SecurityError(file + ": cannot write");
}

std::string xml_time(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  return text;
}

int init(const std::string& dir, int days) {
  const sec::Files f = sec::files_of(dir, "");
  if (fs::exists(f.identity_ca) || fs::exists(f.permissions_ca))
    throw UsageError{"keystore init: " + dir + " holds a keystore already; remove it first"};
  make_private_dir(fs::path(f.identity_ca_key).parent_path());
  make_private_dir(fs::path(dir) / "enclaves");
  sec::make_ca("facetrack identity CA", std::max(days, 3650), f.identity_ca, f.identity_ca_key);
  sec::make_ca("facetrack permissions CA", std::max(days, 3650), f.permissions_ca, f.permissions_ca_key);
  std::cout << "keystore: " << dir << ": identity CA and permissions CA made\n";
  return 0;
}

int add(const std::string& dir, std::vector<std::string> names, int days) {
  if (names.empty()) names = identities();
  const auto known = identities();
  for (const auto& n : names)
    if (std::find(known.begin(), known.end(), n) == known.end())
      throw UsageError{"keystore add: unknown identity '" + n + "' (" + [&known] {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        return list;
      }() + ")"};
  const sec::Files ca = sec::files_of(dir, "");
  if (!fs::is_regular_file(ca.identity_ca_key))
    throw UsageError{"keystore add: " + dir + ": no identity CA (facetrack keystore init " + dir + ")"};
  // Every name is checked before any is issued: a refusal leaves the keystore as it was.
  for (const auto& n : names) {
    const sec::Files f = sec::files_of(dir, n);
    std::error_code ec;
    if (fs::exists(f.certificate, ec) || fs::exists(f.private_key, ec))
      throw UsageError{"keystore add: " + f.enclave + " exists already; remove it to issue a new one"};
  }
  for (const auto& n : names) {
    const sec::Files f = sec::files_of(dir, n);
    make_private_dir(f.enclave);
    sec::issue_certificate(ca.identity_ca, ca.identity_ca_key, sec::subject_of(n).substr(3), -60,
                           std::int64_t{days} * 86400, f.certificate, f.private_key);
    std::cout << "keystore: " << f.enclave << ": " << sec::subject_of(n) << "\n";
  }
  return 0;
}

int permissions(const std::string& dir, const Deployment& d, int days) {
  const sec::Files ca = sec::files_of(dir, "");
  if (!fs::is_regular_file(ca.permissions_ca_key))
    throw UsageError{"keystore permissions: " + dir + ": no permissions CA (facetrack keystore init " + dir + ")"};
  const std::string governance = governance_xml(d.domain);
  write_text(fs::path(ca.governance).replace_extension(".xml").string(), governance);
  sec::sign_document(ca.permissions_ca, ca.permissions_ca_key, governance, ca.governance);
  const std::time_t now = std::time(nullptr);
  int written = 0;
  for (const auto& n : identities()) {
    const sec::Files f = sec::files_of(dir, n);
    if (!fs::is_directory(f.enclave)) continue;
    const std::string text = permissions_xml(n, d.robot, d.domain, xml_time(now - 60), xml_time(now + days * 86400L));
    write_text(fs::path(f.permissions).replace_extension(".xml").string(), text);
    sec::sign_document(ca.permissions_ca, ca.permissions_ca_key, text, f.permissions);
    ++written;
  }
  if (written == 0)
    throw UsageError{"keystore permissions: " + dir + ": no identity yet (facetrack keystore add " + dir + ")"};
  std::cout << "keystore: " << dir << ": governance for domain " << d.domain << ", permissions for " << written
            << " identities of robot " << d.robot << "\n";
  return 0;
}

}  // namespace

std::string governance_xml(int domain) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
       "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-Security/20170801/"
       "omg_shared_ca_governance.xsd\">\n"
       "  <domain_access_rules>\n"
       "    <domain_rule>\n"
       "      <domains><id>"
    << domain
    << "</id></domains>\n"
       "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
       "      <topic_access_rules>\n"
       "        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
       "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n"
       "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return x.str();
}

std::string permissions_xml(const std::string& identity, const std::string& robot, int domain,
                            const std::string& not_before, const std::string& not_after) {
  // *_view: the same topics in the live viewer's partition (view_tap.h): a component's taps write
  // there, and the read-only identities may read there.
  std::vector<std::string> publish, subscribe, publish_view, subscribe_view;
  const bool tools = identity == kToolsIdentity || identity == kBridgeIdentity;  // read-only
  for (const auto& t : runtime::topic_table()) {
    const std::string name = runtime::topic_name(robot, t.suffix);
    if (tools) {
      subscribe.push_back(name);
      if (t.view == runtime::ViewPath::Tap) subscribe_view.push_back(name);
      continue;
    }
    if (t.publisher == identity && t.view == runtime::ViewPath::Tap) publish_view.push_back(name);
    if (t.publisher == identity || t.kind == runtime::TopicKind::Status) publish.push_back(name);
    const auto& reads = runtime::topics_read_by(identity);
    if (std::find(reads.begin(), reads.end(), t.suffix) != reads.end()) subscribe.push_back(name);
  }
  const auto topics = [](const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += "            <topic>" + n + "</topic>\n";
    return out;
  };
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
       "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-Security/20170801/"
       "omg_shared_ca_permissions.xsd\">\n"
       "  <permissions>\n"
       "    <grant name=\"facetrack."
    << identity << "\">\n      <subject_name>" << runtime::security::subject_of(identity)
    << "</subject_name>\n"
       "      <validity><not_before>"
    << not_before << "</not_before><not_after>" << not_after
    << "</not_after></validity>\n"
       "      <allow_rule>\n"
       "        <domains><id>"
    << domain << "</id></domains>\n";
  // With no <partitions>, a rule covers the default partition only (DDS Security 1.1, 9.4.1.3).
  const auto rule = [&x, &topics](const char* what, const std::vector<std::string>& names, const char* partition) {
    if (names.empty()) return;
    x << "        <" << what << ">\n          <topics>\n" << topics(names) << "          </topics>\n";
    if (partition != nullptr) x << "          <partitions><partition>" << partition << "</partition></partitions>\n";
    x << "        </" << what << ">\n";
  };
  rule("publish", publish, nullptr);
  rule("publish", publish_view, runtime::kViewPartition);
  rule("subscribe", subscribe, nullptr);
  rule("subscribe", subscribe_view, runtime::kViewPartition);
  x << "      </allow_rule>\n"
       "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return x.str();
}

int keystore_main(const std::vector<std::string>& args) {
  std::vector<std::string> positional;
  std::vector<std::string> overrides;
  int days = 365;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "--days" || a == "--set") {
      if (i + 1 >= args.size()) throw UsageError{"keystore: " + a + ": missing value"};
      if (a == "--days")
        days = days_of(args[++i]);
      else
        overrides.push_back(args[++i]);
      continue;
    }
    if (a.rfind("--", 0) == 0) throw UsageError{"keystore: unknown option '" + a + "' (see facetrack keystore --help)"};
    positional.push_back(a);
  }
  if (positional.empty()) throw UsageError{"keystore: missing subcommand: init, add or permissions"};
  const std::string sub = positional[0];
  if (positional.size() < 2) throw UsageError{"keystore " + sub + ": missing DIR"};
  const std::string dir = positional[1];
  try {
    if (sub == "init") {
      if (positional.size() > 2) throw UsageError{"keystore init: unexpected argument '" + positional[2] + "'"};
      return init(dir, days);
    }
    if (sub == "add") return add(dir, {positional.begin() + 2, positional.end()}, days);
    if (sub == "permissions") {
      if (positional.size() != 3) throw UsageError{"keystore permissions: needs DIR and CONFIG"};
      Deployment d;
      try {
        d = load_deployment(positional[2], overrides);
      } catch (const config::ConfigError& e) {
        std::cerr << "facetrack: " << e.what() << "\n";
        return 2;
      }
      return permissions(dir, d, days);
    }
  } catch (const sec::SecurityError& e) {
    std::cerr << "facetrack: keystore " << sub << ": " << e.what() << "\n";
    return 2;
  } catch (const fs::filesystem_error& e) {  // a folder it may not read or write, say
    std::cerr << "facetrack: keystore " << sub << ": " << e.what() << "\n";
    return 2;
  }
  throw UsageError{"keystore: unknown subcommand '" + sub + "' (init, add or permissions)"};
}

}  // namespace facetrack::app
