// The paper's claims, and its future work, as scenario runs of config/scenarios/*.yaml through the
// facetrack binary: Fig. 4 (walking person, law (11) with true V_h), Fig. 5 (static person,
// Table I quantization, robust law), the estimated V_h against law (22), a lost face, and a
// camera delay. docs/results.md reports the same runs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include "test_support.h"

namespace ft = facetrack::test;

namespace {

const double kRates[3] = {0.4, 1.5, 0.2};  // ρβ of (20), 1/s
const char* kErrors[3] = {"x_e", "y_e", "d_e"};

std::string scenario(const std::string& name) { return ft::config_path("scenarios/" + name + ".yaml"); }

// Fig. 4: with the true V_h the errors decay as (20) while the person walks, and SI stays high.
TEST(Fig4, ErrorsFollowEquation20AndSiStaysAboveItsThreshold) {
  const std::string dir = ft::run_config("run", scenario("fig4"), "fig4");
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  ASSERT_EQ(cmd.rows, 2160u);
  // Fit while each error is well above the floor that holding commands for a frame leaves when
  // the person moves (x_e: 39 to 0.8 px over 0-10 s).
  const double windows[3][2] = {{0.0, 10.0}, {0.0, 5.0}, {0.0, 25.0}};
  for (int j = 0; j < 3; ++j) {
    const double rate = -ft::log_slope(cmd, kErrors[j], windows[j][0], windows[j][1]);
    EXPECT_NEAR(rate, kRates[j], 0.1 * kRates[j]) << kErrors[j];
    RecordProperty(std::string("rate_") + kErrors[j], std::to_string(rate));
  }
  for (std::size_t i = 0; i < cmd.rows; ++i) {
    ASSERT_GT(cmd["si"][i], 30.0) << "row " << i;
    ASSERT_EQ(cmd["mode"][i], 1.0) << "row " << i;
  }
}

// The report draws every plot of a run as a PNG of its size, with the panels it promises (read
// from the gnuplot script it wrote: a panel is a `plot`), the limits of the deployment given with
// --config, and the modes as bands (the lost face run goes through HOLD and SEARCH).
TEST(Report, DrawsEveryPlotOfARunWithItsPanelsLimitsAndModeBands) {
  const std::string dir = ft::run_config("run", scenario("lost_face"), "report_run",
                                         {"duration=12", "components.camera_face_detector.occlusion_duration=3"});
  const std::string out = dir + "/plots";
  const ft::ProcessResult r = ft::run_facetrack({"report", dir, "--out", out, "--config", scenario("lost_face")}, 60);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  struct Plot {
    const char* name;
    int height;  // px; each is 960 wide
    int panels;
  };
  const Plot plots[] = {{"trajectories", 620, 1}, {"errors", 900, 3}, {"errors_log", 900, 3}, {"steady_state", 900, 3},
                        {"commands", 720, 2},     {"wheels", 720, 2}, {"si", 540, 1},         {"lyapunov", 540, 1}};
  const std::string script = ft::read_file(out + "/report.gp");
  std::map<std::string, int> panels;  // output file -> plot commands drawing into it
  std::string current;
  std::istringstream in(script);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("set output '", 0) == 0)
      current = line.substr(line.rfind('/') + 1, line.rfind('.') - line.rfind('/') - 1);
    if (line.rfind("plot ", 0) == 0) ++panels[current];
  }
  for (const Plot& p : plots) {
    SCOPED_TRACE(p.name);
    const std::string png = ft::read_file(out + "/" + p.name + ".png");
    ASSERT_GT(png.size(), 5000u);
    ASSERT_EQ(png.substr(1, 3), "PNG");
    // IHDR: width and height, big-endian, at bytes 16 and 20.
    auto be32 = [&png](std::size_t at) {
      return (static_cast<unsigned char>(png[at]) << 24) | (static_cast<unsigned char>(png[at + 1]) << 16) |
             (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
    };
    EXPECT_EQ(be32(16), 960);
    EXPECT_EQ(be32(20), p.height);
    EXPECT_EQ(panels[p.name], p.panels);
  }
  EXPECT_EQ(panels.size(), std::size(plots)) << "no other output";
  // The controller's limits from --config (lost_face.yaml extends sim.yaml: v_max 0.45 m/s).
  EXPECT_NE(script.find("0.45 with lines dt 2 lc rgb 'red' title '±v\\_max'"), std::string::npos);
  for (const char* mode : {"title 'HOLD'", "title 'SEARCH'"}) EXPECT_NE(script.find(mode), std::string::npos) << mode;
  EXPECT_NE(script.find("set object 1 rect from first "), std::string::npos);
  // Without --config no limit is drawn; a bad config is refused as run refuses it.
  const ft::ProcessResult plain = ft::run_facetrack({"report", dir, "--out", dir + "/plain"}, 60);
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(ft::read_file(dir + "/plain/report.gp").find("v\\_max"), std::string::npos);
  const ft::ProcessResult bad = ft::run_facetrack(
      {"report", dir, "--out", dir + "/bad", "--config", scenario("lost_face"), "--set", "nope=1"}, 60);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_EQ(bad.output.find('\n'), bad.output.size() - 1) << "one line: " << bad.output;
}

// Fig. 5: each error is inside its tolerance no later than 10% after (20) predicts, and stays.
TEST(Fig5, ConvergesNoLaterThanEquation20PredictsAndStays) {
  const std::string dir = ft::run_config("run", scenario("fig5"), "fig5");
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  const double tolerance[3] = {1.0, 1.0, 0.5};  // px
  for (int j = 0; j < 3; ++j) {
    const std::vector<double>& e = cmd[kErrors[j]];
    const double predicted = std::log(std::abs(e.front()) / tolerance[j]) / kRates[j];
    double last_outside = 0.0;
    for (std::size_t i = 0; i < cmd.rows; ++i)
      if (std::abs(e[i]) >= tolerance[j]) last_outside = cmd["stamp_ns"][i] * 1e-9;
    EXPECT_LE(last_outside, 1.1 * predicted) << kErrors[j] << ": (20) predicts " << predicted << " s";
    RecordProperty(std::string("settled_") + kErrors[j], std::to_string(last_outside));
  }
}

// (17) term by term from what was logged: after the law, every term is ≥ 0 on every step.
TEST(Fig5, EveryTermOfEquation17IsNonNegativeOnEveryStep) {
  const std::string dir = ft::run_config("run", scenario("fig5"), "fig5_terms");
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  const ft::Csv wheel = ft::read_csv(dir + "/wheel_command.csv");
  ASSERT_EQ(cmd.rows, wheel.rows);
  const double d = 0.40;
  int fired = 0;
  for (std::size_t i = 0; i < cmd.rows; ++i) {
    const double b[9] = {cmd["b11"][i], cmd["b12"][i], cmd["b13"][i], cmd["b21"][i], cmd["b22"][i],
                         cmd["b23"][i], cmd["b31"][i], cmd["b32"][i], cmd["b33"][i]};
    const double xe[3] = {cmd["x_e"][i], cmd["y_e"][i], cmd["d_e"][i]};
    double g[3];
    for (int k = 0; k < 3; ++k) g[k] = b[k] * xe[0] + b[3 + k] * xe[1] + b[6 + k] * xe[2];
    const double term_l = (g[0] / 2 - g[1] / d) * (wheel["v_left"][i] - wheel["v_left_ideal"][i]);
    const double term_r = (g[0] / 2 + g[1] / d) * (wheel["v_right"][i] - wheel["v_right_ideal"][i]);
    const double term_t = g[2] * (wheel["w_t"][i] - wheel["w_t_ideal"][i]);
    ASSERT_GE(term_l, -1e-9) << "row " << i;
    ASSERT_GE(term_r, -1e-9) << "row " << i;
    ASSERT_GE(term_t, -1e-9) << "row " << i;
    ASSERT_GE(wheel["delta_f_after"][i], -1e-9);
    if (wheel["robust_branches"][i] != 0) ++fired;
  }
  EXPECT_GT(fired, 100) << "the law must actually act in this scenario";
}

// The same set-up with plain rounding: the tilt error is left where rounding zeroes the command.
TEST(Fig5Rounding, LeavesTheSteadyErrorTheRobustLawRemoves) {
  const std::string dir = ft::run_config("run", scenario("fig5_rounding"), "fig5_rounding");
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  const double y_final = std::abs(cmd["y_e"].back());
  // Rounding zeroes w_t below ε_t / 2 = 0.014 rad/s, i.e. for |y_e| < 0.014 · f_y / ρ_2β_2 ≈ 2.9 px.
  EXPECT_GT(y_final, 1.0);
  EXPECT_LT(y_final, 3.0);
  RecordProperty("final_abs_y_e", std::to_string(y_final));
  RecordProperty("final_abs_d_e", std::to_string(std::abs(cmd["d_e"].back())));
}

// Walking person: law (11) with the estimated V_h against (22) with V_h = 0 (and the truth).
TEST(Walking, EstimatedVelocityAtLeastHalvesTheErrorOfLaw22) {
  auto rms_of = [](const std::string& source) {
    const std::string dir = ft::run_config("run", scenario("walking"), "walking_" + source,
                                           {"components.tracking_controller.velocity_source=" + source});
    const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
    return std::make_pair(ft::rms(cmd, "x_e", 10.0, 72.0), ft::rms(cmd, "d_e", 10.0, 72.0));
  };
  const auto zero = rms_of("zero"), estimate = rms_of("estimate"), truth = rms_of("truth");
  EXPECT_LE(estimate.first, 0.5 * zero.first);
  EXPECT_LE(estimate.second, 0.5 * zero.second);
  EXPECT_LT(truth.first, estimate.first) << "the truth is the bound the estimate approaches";
  RecordProperty("rms_x_e_zero_estimate_truth",
                 std::to_string(zero.first) + " " + std::to_string(estimate.first) + " " + std::to_string(truth.first));
  RecordProperty("rms_d_e_zero_estimate_truth", std::to_string(zero.second) + " " + std::to_string(estimate.second) +
                                                    " " + std::to_string(truth.second));
}

// No command changes by more than accel · T between frames.
void expect_no_jumps(const ft::Csv& cmd) {
  const double accel[3] = {1.0, 3.0, 3.0}, period = 1.0 / 30.0;
  const char* u[3] = {"v", "w", "w_t"};
  for (int j = 0; j < 3; ++j)
    for (std::size_t i = 1; i < cmd.rows; ++i)
      ASSERT_LE(std::abs(cmd[u[j]][i] - cmd[u[j]][i - 1]), accel[j] * period + 1e-9) << u[j] << " row " << i;
}

TEST(LostFace, ShortGapIsCoastedAndReacquiredWithoutAJump) {
  const std::string dir = ft::run_config("run", scenario("lost_face"), "lost_short");
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  for (std::size_t i = 0; i < cmd.rows; ++i) {
    const double t = cmd["stamp_ns"][i] * 1e-9;
    const bool hidden = t >= 3.0 - 1e-9 && t < 3.5 - 1e-9;
    ASSERT_EQ(cmd["mode"][i], hidden ? 3.0 : 1.0) << "t = " << t << " (3 = HOLD, 1 = TRACKING)";
  }
  expect_no_jumps(cmd);
  EXPECT_LT(std::abs(cmd["x_e"].back()), 1.0);
  EXPECT_LT(std::abs(cmd["d_e"].back()), 1.0);
}

TEST(LostFace, LongGapSearchesThenStopsWithZeroSpeeds) {
  const std::string dir = ft::run_config("run", scenario("lost_face"), "lost_long",
                                         {"components.camera_face_detector.occlusion_duration=30"});
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  bool searched = false;
  for (std::size_t i = 0; i < cmd.rows; ++i) {
    const double t = cmd["stamp_ns"][i] * 1e-9;
    if (cmd["mode"][i] == 4.0) searched = true;
    if (t > 3.0 + 1.0 + 8.0 + 0.05) {
      ASSERT_EQ(cmd["mode"][i], 5.0) << "t = " << t << " (5 = STOPPED)";
    }
  }
  EXPECT_TRUE(searched);
  expect_no_jumps(cmd);
  EXPECT_EQ(cmd["v"].back(), 0.0);
  EXPECT_EQ(cmd["w"].back(), 0.0);
  EXPECT_EQ(cmd["w_t"].back(), 0.0);
  const ft::Csv state = ft::read_csv(dir + "/robot_state.csv");
  EXPECT_EQ(state["v"].back(), 0.0);
  EXPECT_EQ(state["w"].back(), 0.0);
  EXPECT_EQ(state["w_t"].back(), 0.0);
}

// The tilt is driven toward the singular surface (9) and back: the PID fallback takes over and
// hands back, every command stays finite and inside the limits, and no switch jumps.
TEST(Singularity, FallbackTakesOverAndHandsBackWithinTheLimits) {
  const std::string dir = ft::run_config("run", scenario("singularity"), "singularity");
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  bool to_pid = false, back = false;
  for (std::size_t i = 1; i < cmd.rows; ++i) {
    if (cmd["mode"][i - 1] == 1.0 && cmd["mode"][i] == 2.0) to_pid = true;
    if (to_pid && cmd["mode"][i - 1] == 2.0 && cmd["mode"][i] == 1.0) back = true;
    if (cmd["mode"][i] == 2.0) {
      ASSERT_LT(cmd["si"][i], 150.0 + 40.0) << "row " << i;
    }
    if (cmd["mode"][i] == 1.0 && cmd["mode"][i - 1] == 2.0) {
      ASSERT_GE(cmd["si"][i], 190.0) << "row " << i;
    }
    const double v = cmd["v"][i], w = cmd["w"][i], wt = cmd["w_t"][i];
    ASSERT_TRUE(std::isfinite(v) && std::isfinite(w) && std::isfinite(wt));
    ASSERT_LE(std::abs(v), 0.45 + 1e-9);
    ASSERT_LE(std::abs(w), 1.5 + 1e-9);
    ASSERT_LE(std::abs(wt), 0.9 + 1e-9);
    ASSERT_LE(std::abs(v) + 0.2 * std::abs(w), 0.49 + 1e-9) << "a wheel over its limit, row " << i;
  }
  EXPECT_TRUE(to_pid) << "SI never fell under the threshold";
  EXPECT_TRUE(back) << "the fallback never handed back";
  EXPECT_EQ(cmd["mode"].back(), 1.0);
  expect_no_jumps(cmd);
  const ft::Csv state = ft::read_csv(dir + "/robot_state.csv");
  for (double phi : state["phi"]) ASSERT_LE(phi, 1.2 + 1e-9) << "the tilt passed its limit";
}

// Image in the loop: the real detector and tracker (BlazeFace) on rendered frames of a real face.
// The static person's acceptance: within 30 s, |x_e| and |y_e| < 3 px and |d_e| < 2 px, with the
// face found in at least 95% of the frames. Returns the observations.
ft::Csv expect_static_person_reached(const std::string& dir) {
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  EXPECT_EQ(cmd.rows, 900u);
  // The first error the controller sees (a new face takes a frame to confirm, and a late camera
  // more) is far from the goal: the robot had to move.
  double first = 0.0;
  for (double x : cmd["x_e"])
    if (x != 0.0) {
      first = x;
      break;
    }
  EXPECT_GE(std::abs(first), 30.0);
  EXPECT_LT(std::abs(cmd["x_e"].back()), 3.0);
  EXPECT_LT(std::abs(cmd["y_e"].back()), 3.0);
  EXPECT_LT(std::abs(cmd["d_e"].back()), 2.0);
  const ft::Csv obs = ft::read_csv(dir + "/face_observation.csv");
  double found = 0;
  for (double d : obs["detected"]) found += d;
  EXPECT_GE(found, 0.95 * static_cast<double>(obs.rows));
  return obs;
}

TEST(Render, StaticPersonIsReachedThroughRenderedFrames) {
  expect_static_person_reached(ft::run_config("run", scenario("render"), "render_static"));
}

// The same through a dim, blurred, noisy camera that delivers each frame 100 ms late.
TEST(Render, StaticPersonIsReachedThroughADimBlurredNoisyLateCamera) {
  const std::string dir = ft::run_config(
      "run", scenario("render"), "render_effects",
      {"components.camera_face_detector.render.noise=6", "components.camera_face_detector.render.blur=1.2",
       "components.camera_face_detector.render.brightness=0.45", "components.camera_face_detector.delay=0.1"});
  const ft::Csv obs = expect_static_person_reached(dir);
  ASSERT_GT(obs.rows, 10u);
  // Delivered 3 frames after capture: each observation is stamped with its capture time.
  EXPECT_EQ(obs["stamp_ns"][10], 7 * 33333333.0);
}

// A cat photo beside the face (0.8 m wide, 0.5 m to the person's right), and the face hidden from
// 5 to 15 s: BlazeFace's cheap pass takes that cat for a face candidate
// (FaceSearch.TheRenderScenariosCatIsACandidateButNotAFace), but a new track needs a second look
// that a cat does not pass, so the robot never tracks it. It finds the person again when the face
// comes back.
TEST(Render, ACatBesideTheFaceIsNeverTracked) {
  const std::string r = "components.camera_face_detector.render.";
  const std::string dir =
      ft::run_config("run", scenario("render"), "render_cat",
                     {r + "companion=cat.jpg", r + "companion_width=0.8", r + "companion_offset=0.5",
                      r + "face_hidden_from=5", r + "face_hidden_until=15"});
  const ft::Csv obs = ft::read_csv(dir + "/face_observation.csv");
  ASSERT_EQ(obs.rows, 900u);
  int hidden = 0;
  std::set<double> tracks_before, tracks_after;
  for (std::size_t i = 0; i < obs.rows; ++i) {
    const double t = obs["stamp_ns"][i] * 1e-9;
    const bool detected = obs["detected"][i] != 0.0;
    if (t < 5.0 && detected) tracks_before.insert(obs["track_id"][i]);
    if (t >= 15.0 && detected) tracks_after.insert(obs["track_id"][i]);
    // The last track may coast on flow for its stickiness (0.15 s) after the face goes.
    if (t < 5.2 || t >= 15.0) continue;
    ++hidden;
    ASSERT_FALSE(detected) << "t " << t << " s: a face while only the cat is in view";
  }
  EXPECT_GT(hidden, 250);
  EXPECT_EQ(tracks_before.size(), 1u);
  EXPECT_EQ(tracks_after.size(), 1u);
  EXPECT_EQ(tracks_before.count(*tracks_after.begin()), 0u) << "the person comes back as a new track";
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  EXPECT_LT(std::abs(cmd["x_e"].back()), 3.0);
  EXPECT_LT(std::abs(cmd["d_e"].back()), 2.0);
}

// --record-video writes the overlay (boxes, error vector, SI, mode, commands) frame by frame.
TEST(Render, RecordVideoWritesEveryFrameWithTheOverlay) {
  const std::string dir = ft::fresh_dir("rec");
  const ft::ProcessResult r =
      ft::run_facetrack({"run", scenario("render"), "--run-dir", dir + "/run", "--set", ft::domain_setting(), "--set",
                         "duration=3", "--record-video", dir + "/overlay.avi"},
                        120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string video = ft::read_file(dir + "/overlay.avi");
  EXPECT_GT(video.size(), 10000u);
  EXPECT_EQ(video.substr(0, 4), "RIFF");
  EXPECT_NE(video.find("MJPG"), std::string::npos);
  const ft::ProcessResult noview = ft::run_facetrack(
      {"run", scenario("render"), "--run-dir", dir + "/run2", "--set", ft::domain_setting(), "--view"}, 60);
  if (std::getenv("DISPLAY") == nullptr) {
    EXPECT_EQ(noview.exit_code, 1);
    EXPECT_NE(noview.output.find("--view needs a display (DISPLAY is not set)"), std::string::npos) << noview.output;
  }
}

// --view on a virtual X display (Xvfb, installed by scripts/setup), in real time: the main thread
// shows the frames as they come (a slow window drops frames; it never slows the loop).
TEST(Render, ViewShowsTheFramesInAWindow) {
  const std::string dir = ft::fresh_dir("view");
  const ft::ProcessResult r =
      ft::run_facetrack_under({"xvfb-run", "-a", "-s", "-screen 0 640x480x24 -nolisten tcp"},
                              {"run", scenario("render"), "--run-dir", dir + "/run", "--set", ft::domain_setting(),
                               "--set", "clock=realtime", "--set", "duration=3", "--view"},
                              120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("view: showing the frames in the window 'facetrack render'"), std::string::npos) << r.output;
  const std::size_t shown_at = r.output.find(" frames shown");
  ASSERT_NE(shown_at, std::string::npos) << r.output;
  const std::size_t start = r.output.rfind("view: ", shown_at) + 6;
  const int shown = std::stoi(r.output.substr(start, shown_at - start));
  EXPECT_GE(shown, 20) << "of 90 frames in 3 s";
  EXPECT_LE(shown, 91);
  EXPECT_EQ(r.output.find("QObject"), std::string::npos) << "the GUI is driven from the main thread only\n" << r.output;
}

TEST(Render, TheWalkingPersonsFaceStaysInViewAndIsDetected) {
  const std::string dir = ft::run_config("run", scenario("render"), "render_circle",
                                         {"components.camera_face_detector.person.motion=circle", "duration=72",
                                          "components.tracking_controller.velocity_source=estimate"});
  const ft::Csv obs = ft::read_csv(dir + "/face_observation.csv");
  ASSERT_EQ(obs.rows, 2160u);
  double found = 0;
  for (double d : obs["detected"]) found += d;
  EXPECT_GE(found, 0.95 * static_cast<double>(obs.rows)) << found << " of " << obs.rows;
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  RecordProperty("rms_x_e", std::to_string(ft::rms(cmd, "x_e", 10.0, 72.0)));
  RecordProperty("rms_y_e", std::to_string(ft::rms(cmd, "y_e", 10.0, 72.0)));
  RecordProperty("rms_d_e", std::to_string(ft::rms(cmd, "d_e", 10.0, 72.0)));
}

// 100 ms from capture to delivery: the static person is still reached without oscillation.
double worst_overshoot(const ft::Csv& cmd) {
  double worst = 0.0;
  for (int j = 0; j < 3; ++j) {
    const std::vector<double>& e = cmd[kErrors[j]];
    for (double v : e) worst = std::max(worst, -v / e.front());  // past zero, as a fraction of e(0)
  }
  return worst;
}

TEST(Latency, StaticPersonConvergesWithOvershootUnderTenPercent) {
  const std::string with = ft::run_config("run", scenario("latency"), "latency_interp");
  const std::string without = ft::run_config("run", scenario("latency"), "latency_latest",
                                             {"components.tracking_controller.interpolate_capture_time=false"});
  const ft::Csv a = ft::read_csv(with + "/tracking_command.csv");
  const ft::Csv b = ft::read_csv(without + "/tracking_command.csv");
  EXPECT_LT(worst_overshoot(a), 0.10);
  for (const char* e : kErrors) EXPECT_LT(std::abs(a[e].back()), 1.0) << e;
  RecordProperty("overshoot_interpolated", std::to_string(worst_overshoot(a)));
  RecordProperty("overshoot_latest_pose", std::to_string(worst_overshoot(b)));
  // The frames really arrive late: frame k is stamped with capture time t_(k-3).
  EXPECT_EQ(a["stamp_ns"][10], 7 * 33333333.0);
}

}  // namespace
