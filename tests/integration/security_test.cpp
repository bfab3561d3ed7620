// DDS Security: only facetrack's own participants command the base and see its data, the
// traffic on the wire is encrypted, and a keystore that is wrong is refused with one line.
// Every keystore here is made by `facetrack keystore`, as the README shows.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dds_support.h"
#include "facetrack/app/keystore.h"
#include "facetrack/runtime/security.h"
#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;
namespace rt = facetrack::runtime;
namespace sec = facetrack::runtime::security;
namespace msg = facetrack::msg;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int mode_of(const std::string& path) {
  struct stat st {};
  ::stat(path.c_str(), &st);
  return static_cast<int>(st.st_mode & 0777);
}

}  // namespace

// What `facetrack keystore` writes: two CAs, a certificate per identity with its key readable
// by its owner only, and signed documents that verify against the permissions CA and grant each
// component what the topic table gives it.
TEST(Keystore, MakesTwoCAsPrivateKeysAndSignedPermissionsFromTheTopicTable) {
  const int domain = ft::test_domain();
  const std::string ks = ft::make_keystore("keystore", domain);
  const auto ca = sec::files_of(ks, "");
  EXPECT_NE(file_text(ca.identity_ca), file_text(ca.permissions_ca));
  EXPECT_EQ(mode_of(ca.identity_ca_key), 0600);
  EXPECT_EQ(mode_of(ca.permissions_ca_key), 0600);
  for (const std::string identity :
       {"camera_face_detector", "tracking_controller", "quantizer_robust_law", "base_tilt_driver", "tools", "bridge"}) {
    SCOPED_TRACE(identity);
    const auto f = sec::files_of(ks, identity);
    EXPECT_EQ(mode_of(f.private_key), 0600);
    EXPECT_TRUE(sec::check(ks, identity, sec::Mode::Strict).empty());
    const std::string grants = sec::verified_text(f.permissions, f.permissions_ca);
    EXPECT_NE(grants.find("<subject_name>CN=facetrack." + identity + "</subject_name>"), std::string::npos);
    EXPECT_NE(grants.find("<id>" + std::to_string(domain) + "</id>"), std::string::npos);
  }
  const std::string driver = sec::verified_text(sec::files_of(ks, "base_tilt_driver").permissions, ca.permissions_ca);
  const auto publish = driver.substr(driver.find("<publish>"), driver.find("</publish>") - driver.find("<publish>"));
  const auto subscribe =
      driver.substr(driver.find("<subscribe>"), driver.find("</subscribe>") - driver.find("<subscribe>"));
  EXPECT_NE(publish.find("facetrack/sim_robot/robot_state"), std::string::npos) << driver;
  EXPECT_NE(publish.find("facetrack/sim_robot/component_status"), std::string::npos) << driver;
  EXPECT_EQ(publish.find("wheel_command"), std::string::npos) << driver;
  EXPECT_NE(subscribe.find("facetrack/sim_robot/wheel_command"), std::string::npos) << driver;
  EXPECT_EQ(subscribe.find("face_observation"), std::string::npos) << driver;
  // Its tap for a live viewer writes robot_state in the viewer's partition, and nothing else there.
  const auto view_publish =
      driver.substr(driver.rfind("<publish>"), driver.rfind("</publish>") - driver.rfind("<publish>"));
  EXPECT_NE(view_publish.find("<partition>facetrack.view</partition>"), std::string::npos) << driver;
  EXPECT_NE(view_publish.find("facetrack/sim_robot/robot_state"), std::string::npos) << driver;
  EXPECT_EQ(view_publish.find("component_status"), std::string::npos) << driver;
  const std::string tools = sec::verified_text(sec::files_of(ks, "tools").permissions, ca.permissions_ca);
  EXPECT_EQ(tools.find("<publish>"), std::string::npos) << tools;
  EXPECT_NE(tools.find("facetrack/sim_robot/wheel_command"), std::string::npos) << tools;
  const std::string bridge = sec::verified_text(sec::files_of(ks, "bridge").permissions, ca.permissions_ca);
  EXPECT_EQ(bridge.find("<publish>"), std::string::npos) << bridge;
  EXPECT_NE(bridge.find("<partition>facetrack.view</partition>"), std::string::npos) << "reads the taps\n" << bridge;
  const std::string governance = sec::verified_text(ca.governance, ca.permissions_ca);
  EXPECT_NE(governance.find("<allow_unauthenticated_participants>false"), std::string::npos);
  for (const char* kind : {"discovery_protection_kind", "liveliness_protection_kind", "data_protection_kind"})
    EXPECT_NE(governance.find(std::string("<") + kind + ">ENCRYPT"), std::string::npos) << kind;

  // A second init or add never replaces what is there.
  const ft::ProcessResult again = ft::run_facetrack({"keystore", "init", ks});
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_EQ(again.output, "facetrack: keystore init: " + ks + " holds a keystore already; remove it first\n");
  const ft::ProcessResult unknown = ft::run_facetrack({"keystore", "add", ks, "stranger"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("keystore add: unknown identity 'stranger'"), std::string::npos) << unknown.output;
}

// The secure simulation converges as the plain one does, to the same figures: one process per
// component (launch), and all in one process.
TEST(SecureLoop, ConvergesLikeThePlainOne) {
  const int domain = ft::test_domain();
  const std::string ks = ft::make_keystore("loop_keystore", domain);
  const std::string dir = ft::fresh_dir("loop");
  const std::string secure = ft::secure_config(dir, domain, ks, "strict");
  const auto summary = [](const std::string& run) {
    std::string s = file_text(run + "/summary.json");
    s.erase(0, s.find("\"frames\""));
    return s.substr(0, s.find("\"wall_time_s\""));
  };
  const std::string plain = ft::run_config("launch", secure, "plain", {"duration=5", "dds.secure=off"});
  const std::string launched = ft::run_config("launch", secure, "secure_launch", {"duration=5"});
  const std::string composed = ft::run_config("run", secure, "secure_run", {"duration=5"});
  EXPECT_EQ(summary(launched), summary(plain));
  EXPECT_EQ(summary(composed), summary(plain));
  EXPECT_EQ(ft::csv_lines(launched + "/wheel_command.csv"), ft::csv_lines(plain + "/wheel_command.csv"));
  const ft::Csv cmd = ft::read_csv(launched + "/tracking_command.csv");
  ASSERT_GT(cmd.rows, 100u);
  EXPECT_LT(std::abs(cmd["x_e"][cmd.rows - 1]), 0.25 * std::abs(cmd["x_e"][0]));
}

namespace {

// Who publishes WheelCommand at 100 Hz to a driver running alone (facetrack run --only
// base_tilt_driver, real time).
enum class Rogue {
  Plain,        // no certificate at all
  ForgedGrant,  // a certificate from the identity CA, and permissions that grant wheel_command,
                // signed by a permissions CA of its own
  Allowed,      // the control: both plain, the rogue moves the robot
};
struct RogueCase {
  const char* name;
  Rogue rogue;
};
void PrintTo(const RogueCase& c, std::ostream* os) { *os << c.name; }
class Rogues : public ::testing::TestWithParam<RogueCase> {};

// A keystore beside `real` for identity "rogue": the real identity CA's certificate, and its own
// permissions CA, governance and grant (publish wheel_command, read the robot's state).
std::string forged_keystore(const std::string& real, int domain) {
  const std::string dir = ft::fresh_dir("forged") + "/keystore";
  const auto r = sec::files_of(real, "");
  const auto f = sec::files_of(dir, "rogue");
  fs::create_directories(fs::path(f.permissions_ca_key).parent_path());
  fs::create_directories(f.enclave);
  fs::copy_file(r.identity_ca, f.identity_ca);
  sec::make_ca("rogue permissions CA", 30, f.permissions_ca, f.permissions_ca_key);
  sec::sign_document(f.permissions_ca, f.permissions_ca_key, facetrack::app::governance_xml(domain), f.governance);
  sec::issue_certificate(r.identity_ca, r.identity_ca_key, "facetrack.rogue", -60, 86400, f.certificate, f.private_key);
  std::string grant = facetrack::app::permissions_xml("quantizer_robust_law", "sim_robot", domain,
                                                      "2020-01-01T00:00:00", "2040-01-01T00:00:00");
  const std::string from = "CN=facetrack.quantizer_robust_law";
  grant.replace(grant.find(from), from.size(), sec::subject_of("rogue"));
  const std::string reads = "<topic>facetrack/sim_robot/tracking_command</topic>";
  grant.replace(grant.find(reads), reads.size(), "<topic>facetrack/sim_robot/robot_state</topic>");
  sec::sign_document(f.permissions_ca, f.permissions_ca_key, grant, f.permissions);
  return dir;
}

}  // namespace

// The driver is watched by the tools identity: its RobotState speeds and its ComponentStatus
// samples_in say whether anything reached it. The rogue's commands are valid and non-zero, and it
// reads robot_state: against the plain driver it moves the robot and sees its state.
TEST_P(Rogues, NeitherMoveTheSecureDriverNorSeeItsData) {
  const RogueCase& c = GetParam();
  const bool secure = c.rogue != Rogue::Allowed;
  const int domain = ft::test_domain();
  const std::string ks = ft::make_keystore("rogue_keystore", domain);
  const std::string dir = ft::fresh_dir("rogue_run");
  const std::string config = ft::secure_config(dir, domain, ks, secure ? "on" : "off");
  ft::Spawned driver({"run", config, "--only", "base_tilt_driver", "--run-dir", dir + "/run", "--set", "clock=realtime",
                      "--set", "duration=60"});

  rt::RunContext watch = ft::test_context(domain, rt::ClockMode::Realtime, 0);
  watch.dds.robot = "sim_robot";
  if (secure) {
    watch.dds.keystore = ks;
    watch.dds.identity = facetrack::app::kToolsIdentity;
  }
  rt::Participant tools(watch.dds, "watch", false);
  ft::Probe<msg::ComponentStatus> status(tools);
  ft::Probe<msg::RobotState> states(tools);
  ASSERT_TRUE(status.wait([](const auto& s) { return !s.empty() && s.back().state() == msg::COMPONENT_RUNNING; }));

  rt::RunContext rogue_ctx = ft::test_context(domain, rt::ClockMode::Realtime, 0);
  rogue_ctx.dds.robot = "sim_robot";
  if (c.rogue == Rogue::ForgedGrant) {
    rogue_ctx.dds.keystore = forged_keystore(ks, domain);
    rogue_ctx.dds.identity = "rogue";
  }
  rt::Participant rogue(rogue_ctx.dds, "rogue", false);
  ft::Probe<msg::RobotState> stolen(rogue);
  rt::Writer<msg::WheelCommand> writer(rogue);
  // The control matches within seconds; the others are given as long before they are judged.
  const bool matched = writer.wait_for_readers(1, std::chrono::seconds(secure ? 3 : 20));
  EXPECT_EQ(matched, !secure);
  const std::size_t states_before = states.samples.size();
  const std::int64_t started_ns = rt::system_now_ns();
  for (std::uint32_t seq = 0; seq < 150; ++seq) {
    msg::WheelCommand cmd;
    cmd.seq(seq);
    cmd.stamp_ns(rt::system_now_ns());
    cmd.v_left(0.2);
    cmd.v_right(0.3);
    cmd.w_t(0.1);
    writer.write(cmd);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // the rogue's 100 Hz, not a wait
  }
  const std::int64_t ended_ns = rt::system_now_ns();
  // A status the driver published after the last command, and RobotStates past it.
  ASSERT_TRUE(status.wait([&](const auto& s) { return !s.empty() && s.back().stamp_ns() > ended_ns; }));
  ASSERT_TRUE(states.wait([&](const auto& s) { return s.size() > states_before && s.back().stamp_ns() > ended_ns; }));
  double fastest = 0.0;
  {
    std::lock_guard<std::mutex> lock(states.m);
    for (const auto& s : states.samples)
      if (s.stamp_ns() >= started_ns) fastest = std::max({fastest, std::abs(s.v_left()), std::abs(s.v_right())});
  }
  std::uint64_t reached = 0;
  std::string last_error;
  {
    std::lock_guard<std::mutex> lock(status.m);  // the listener thread still pushes
    reached = status.samples.back().samples_in();
    last_error = status.samples.back().last_error();
  }
  kill(driver.pid(), SIGTERM);
  EXPECT_EQ(driver.finish(), 0) << driver.output();
  std::lock_guard<std::mutex> lock(stolen.m);
  if (secure) {
    EXPECT_EQ(fastest, 0.0) << "the driver moved on the rogue's commands";
    EXPECT_EQ(reached, 0u);
    EXPECT_TRUE(stolen.samples.empty()) << stolen.samples.size() << " RobotStates reached the rogue";
    if (c.rogue == Rogue::Plain) {
      // Refused at authentication, and said so: in the driver's ComponentStatus and its log. (A
      // forged grant passes authentication and fails the permissions check, which Fast DDS 2.9
      // reports only in its own error line, through no listener.)
      EXPECT_EQ(last_error.rfind("DDS Security refused participant ", 0), 0u) << last_error;
      EXPECT_NE(driver.output().find("[warning] DDS Security refused participant "), std::string::npos)
          << driver.output();
    }
  } else {
    EXPECT_GT(fastest, 0.1);
    EXPECT_GT(reached, 50u);
    EXPECT_FALSE(stolen.samples.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, Rogues,
                         ::testing::Values(RogueCase{"no_certificate", Rogue::Plain},
                                           RogueCase{"identity_with_a_forged_grant", Rogue::ForgedGrant},
                                           RogueCase{"control_plain_driver", Rogue::Allowed}),
                         [](const auto& p) { return std::string(p.param.name); });

// A rogue with a certificate from the identity CA and permissions from the permissions CA that
// grant it only the status topic: Fast DDS refuses its WheelCommand writer and its RobotState
// reader where it stands, so it has nothing to send and sees nothing.
TEST(RogueIdentity, WithAnIdentityButNoGrantCannotWriteCommandsNorReadState) {
  const int domain = ft::test_domain();
  const std::string ks = ft::make_keystore("nogrant_keystore", domain);
  const auto r = sec::files_of(ks, "rogue");
  fs::create_directories(r.enclave);
  sec::issue_certificate(r.identity_ca, r.identity_ca_key, "facetrack.rogue", -60, 86400, r.certificate, r.private_key);
  std::string grant =
      facetrack::app::permissions_xml("tools", "sim_robot", domain, "2020-01-01T00:00:00", "2040-01-01T00:00:00");
  grant.replace(grant.find("CN=facetrack.tools"), std::string("CN=facetrack.tools").size(), sec::subject_of("rogue"));
  for (const char* topic : {"face_observation", "tracking_command", "wheel_command", "robot_state", "person_state"}) {
    const std::string line = std::string("<topic>facetrack/sim_robot/") + topic + "</topic>";
    grant.erase(grant.find(line), line.size());
  }
  // And no read of the live viewer's taps: that rule names the same topics in their partition.
  // (Fast DDS 2.9 checks a topic and a partition each against any rule of the grant, so a topic
  // granted in one partition would be granted in the default one too.)
  const auto view = grant.rfind("<subscribe>");
  ASSERT_NE(grant.find("<partitions>", view), std::string::npos) << grant;
  grant.erase(view, grant.find("</subscribe>", view) + std::string("</subscribe>").size() - view);
  sec::sign_document(r.permissions_ca, r.permissions_ca_key, grant, r.permissions);
  EXPECT_TRUE(sec::check(ks, "rogue", sec::Mode::Strict).empty());
  rt::RunContext ctx = ft::test_context(domain, rt::ClockMode::Realtime, 0);
  ctx.dds.robot = "sim_robot";
  ctx.dds.keystore = ks;
  ctx.dds.identity = "rogue";
  rt::Participant rogue(ctx.dds, "rogue", false);
  EXPECT_EQ(ft::error_of([&] { rt::Writer<msg::WheelCommand> w(rogue); }),
            "cannot create writer for facetrack/sim_robot/wheel_command");
  EXPECT_NE(ft::error_of([&] { rt::Reader<msg::RobotState> reader(rogue, [](const msg::RobotState&) {}); }),
            "no error");
  // What it is granted still works: the grant was read, not refused whole.
  EXPECT_EQ(ft::error_of([&] { rt::Reader<msg::ComponentStatus> reader(rogue, [](const msg::ComponentStatus&) {}); }),
            "no error");
}

// A tshark capture on lo of a lockstep run on UDP only: the samples' values are in the plain run's
// packets and not in the secure run's. The pattern of a FaceObservation is its three doubles x_i,
// y_i and d_x, which lie side by side in its CDR; the run folder logs them with every digit.
// (The topic names do show in both: DDS Security's handshake carries each participant's signed
// permissions document in the clear, and discovery's own announcements name no data.)
TEST(Tshark, SeesNoPlaintextOfASecureRun) {
  const int domain = ft::test_domain();
  const std::string ks = ft::make_keystore("capture_keystore", domain);
  const std::string dir = ft::fresh_dir("capture");
  const std::string config = ft::secure_config(dir, domain, ks, "on");
  const int base = 7400 + 250 * domain;
  // How many of the run's observations are in its capture, and how many it logged.
  const auto found_in_capture = [&](const std::string& name, const std::string& secure) {
    const std::string pcap = dir + "/" + name + ".pcapng";
    ft::Spawned capture(
        "/usr/bin/tshark",
        {"-i", "lo", "-f", "udp portrange " + std::to_string(base) + "-" + std::to_string(base + 249), "-w", pcap});
    EXPECT_TRUE(capture.read_until("Capturing on")) << capture.output();
    const std::string run =
        ft::run_config("launch", config, name, {"duration=3", "dds.shared_memory=false", "dds.secure=" + secure});
    ::kill(capture.pid(), SIGINT);
    EXPECT_EQ(capture.finish(), 0) << capture.output();
    const std::string bytes = file_text(pcap);
    const ft::Csv obs = ft::read_csv(run + "/face_observation.csv");
    std::size_t found = 0;
    for (std::size_t i = 0; i < obs.rows; ++i) {
      const double values[3] = {obs["x_i"][i], obs["y_i"][i], obs["d_x"][i]};
      found += bytes.find(std::string(reinterpret_cast<const char*>(values), sizeof values)) != std::string::npos;
    }
    EXPECT_GT(bytes.size(), 20000u) << name << ": the run sent little";
    return std::make_pair(found, obs.rows);
  };
  const auto [plain_found, plain_logged] = found_in_capture("plain", "off");
  const auto [secure_found, secure_logged] = found_in_capture("secure", "on");
  ASSERT_EQ(plain_logged, 90u);
  ASSERT_EQ(secure_logged, 90u);
  EXPECT_GE(plain_found * 100, plain_logged * 95) << "the plain capture holds " << plain_found << " of them";
  EXPECT_EQ(secure_found, 0u) << "the secure capture holds plain FaceObservations";
  RecordProperty("plain_observations_on_the_wire", std::to_string(plain_found));
}

namespace {

// A keystore that is wrong, and the one line `facetrack run` says of it.
struct BadKeystore {
  const char* name;
  std::function<void(const std::string& keystore)> spoil;
  std::string secure;  // the dds.secure of the run
  std::string file;    // relative to the keystore: the file the line names
  std::string why;
  int exit_code = 2;
};
void PrintTo(const BadKeystore& c, std::ostream* os) { *os << c.name; }
class BadKeystores : public ::testing::TestWithParam<BadKeystore> {};

const std::string kDriverCert = "enclaves/base_tilt_driver/cert.pem";
const std::string kDriverKey = "enclaves/base_tilt_driver/key.pem";

void replace_driver_certificate(const std::string& ks, const std::string& ca_cert, const std::string& ca_key,
                                std::int64_t from_s, std::int64_t to_s) {
  fs::remove(ks + "/" + kDriverCert);
  fs::remove(ks + "/" + kDriverKey);
  sec::issue_certificate(ca_cert, ca_key, "facetrack.base_tilt_driver", from_s, to_s, ks + "/" + kDriverCert,
                         ks + "/" + kDriverKey);
}

}  // namespace

TEST_P(BadKeystores, GetOneLineNamingTheFileAndExit2) {
  const BadKeystore& c = GetParam();
  const int domain = ft::test_domain();
  const std::string ks = ft::make_keystore("bad_keystore", domain);
  c.spoil(ks);
  const std::string dir = ft::fresh_dir("bad_run");
  const std::string config = ft::secure_config(dir, domain, ks, c.secure);
  const ft::ProcessResult r = ft::run_facetrack({"run", config, "--run-dir", dir + "/run", "--set", "duration=0.5"});
  EXPECT_EQ(r.exit_code, c.exit_code) << r.output;
  const std::string first = r.output.substr(0, r.output.find('\n') + 1);
  EXPECT_EQ(first.rfind("facetrack: " + std::string(c.exit_code == 0 ? "warning: " : "") + ks + "/" + c.file + ": ", 0),
            0u)
      << r.output;
  EXPECT_NE(first.find(c.why), std::string::npos) << r.output;
  if (c.exit_code == 2) {
    EXPECT_EQ(first, r.output) << "more than one line";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, BadKeystores,
    ::testing::Values(
        BadKeystore{"expired_certificate",
                    [](const std::string& ks) {
                      const auto ca = sec::files_of(ks, "");
                      replace_driver_certificate(ks, ca.identity_ca, ca.identity_ca_key, -2 * 86400, -86400);
                    },
                    "on", kDriverCert, "the certificate expired on "},
        BadKeystore{"certificate_of_another_ca",
                    [](const std::string& ks) {
                      const std::string other = ft::fresh_dir("other_ca");
                      sec::make_ca("another CA", 30, other + "/ca.pem", other + "/ca.key.pem");
                      replace_driver_certificate(ks, other + "/ca.pem", other + "/ca.key.pem", -60, 86400);
                    },
                    "on", kDriverCert, "not signed by the CA"},
        BadKeystore{"tampered_permissions",
                    [](const std::string& ks) {
                      const std::string file = ks + "/enclaves/base_tilt_driver/permissions.p7s";
                      std::string text = file_text(file);
                      text.replace(text.find("<default>DENY</default>"), 23, "<default>ALLOW</default>");
                      std::ofstream(file, std::ios::trunc) << text;
                    },
                    "on", "enclaves/base_tilt_driver/permissions.p7s", "its signature does not verify"},
        BadKeystore{"key_readable_by_others_strict",
                    [](const std::string& ks) { ::chmod((ks + "/" + kDriverKey).c_str(), 0644); }, "strict", kDriverKey,
                    "readable by others (mode 0644); chmod 600 it (refused: secure is strict)"},
        BadKeystore{"permissions_for_another_domain",
                    [](const std::string& ks) {
                      // Made anew, as the README says, for a config of another domain.
                      const std::string dir = ft::fresh_dir("other_domain");
                      const std::string other = ft::secure_config(dir, 231, "", "off");
                      const ft::ProcessResult r = ft::run_facetrack({"keystore", "permissions", ks, other});
                      EXPECT_EQ(r.exit_code, 0) << r.output;
                    },
                    "on", "governance.p7s", "made for domain 231, not domain "},
        BadKeystore{"permissions_for_another_robot",
                    [](const std::string& ks) {
                      const std::string dir = ft::fresh_dir("other_robot");
                      const std::string other = ft::write_file(
                          dir, "other.yaml",
                          file_text(ft::secure_config(dir, ft::test_domain(), "", "off")) + "robot: other_robot\n");
                      const ft::ProcessResult r = ft::run_facetrack({"keystore", "permissions", ks, other});
                      EXPECT_EQ(r.exit_code, 0) << r.output;
                    },
                    "on", "enclaves/base_tilt_driver/permissions.p7s",
                    "grants robot 'other_robot' its topics, not robot 'sim_robot'"},
        BadKeystore{"key_readable_by_others_warns",
                    [](const std::string& ks) { ::chmod((ks + "/" + kDriverKey).c_str(), 0644); }, "on", kDriverKey,
                    "readable by others (mode 0644); chmod 600 it", 0}),
    [](const auto& p) { return std::string(p.param.name); });

// A keystore path that is not there: the config names the key, the tools name their option.
TEST(MissingKeystore, AMissingKeystoreIsNamedWhereItWasGiven) {
  const std::string dir = ft::fresh_dir("missing_keystore");
  const std::string config = ft::secure_config(dir, ft::test_domain(), dir + "/nowhere", "on");
  const ft::ProcessResult run = ft::run_facetrack({"run", config});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.output, "facetrack: " + config + ":5: dds.keystore: no such keystore: " + dir +
                            "/nowhere (facetrack keystore init makes one)\n");
  for (const char* tool : {"topics", "echo", "status"}) {
    SCOPED_TRACE(tool);
    std::vector<std::string> args{tool, "--keystore", dir + "/nowhere"};
    if (std::string(tool) == "echo") args.insert(args.begin() + 1, "wheel_command");
    const ft::ProcessResult r = ft::run_facetrack(args);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "facetrack: --keystore " + dir + "/nowhere: no such keystore (facetrack keystore init " + dir +
                            "/nowhere makes one)\n");
  }
}
