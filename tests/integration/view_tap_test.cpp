// A live viewer's tap (runtime/view_tap.h): what an Output of a pipeline topic hands a viewer, and
// what it must never do to the pipeline.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "dds_support.h"
#include "facetrack/runtime/ports.h"
#include "facetrack/runtime/view_tap.h"

namespace rt = facetrack::runtime;
namespace msg = facetrack::msg;

namespace {

using facetrack::test::Inbox;
using facetrack::test::Probe;
using facetrack::test::test_context;
using facetrack::test::test_domain;

msg::FaceObservation numbered(std::uint32_t seq) {
  msg::FaceObservation o;
  o.seq(seq);
  o.stamp_ns(1000 + seq);
  o.detected(true);
  o.x_i(0.5 * seq);
  return o;
}

// 200 observations at 200 Hz through an Output whose tap runs at 20 Hz: the viewer's reader (in
// the tap's partition) gets at most 20 a second, each one as it was published, in order, and the
// newest last; the pipeline's reader gets them all from the one writer it matches (never the tap).
// (That `facetrack topics` lists no tap as a writer: Tools.WatchALaunchedRealTimeRun.)
TEST(ViewTap, AViewerGetsTheNewestSampleAtTheTapsRateAndThePipelineNeverSeesTheTap) {
  const rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Realtime, 0);
  rt::Participant camera(ctx.dds, "camera_face_detector", false);
  rt::Participant watcher(ctx.dds, "bridge", false);
  Inbox<msg::FaceObservation> viewed;
  rt::Reader<msg::FaceObservation> viewer(
      watcher, [&viewed](const msg::FaceObservation& s) { viewed.push(s); }, rt::ReaderRole::View);
  Probe<msg::FaceObservation> pipeline(watcher);
  rt::Output<msg::FaceObservation> out(camera, "", {}, nullptr, 20.0);
  ASSERT_TRUE(out.wait_for_viewers(1, std::chrono::seconds(10)));
  // The pipeline reader has matched once a sample written for it arrives. (Not written inside the
  // wait: in one process the delivery is synchronous, into the inbox the wait holds.)
  bool matched = false;
  for (int attempt = 0; attempt < 10 && !matched; ++attempt) {
    out.publish(numbered(0));
    matched = pipeline.wait([](const auto& got) { return !got.empty(); }, std::chrono::seconds(1));
  }
  ASSERT_TRUE(matched);

  constexpr std::uint32_t kCount = 200;
  const auto start = std::chrono::steady_clock::now();
  for (std::uint32_t seq = 1; seq <= kCount; ++seq) {
    out.publish(numbered(seq));
    std::this_thread::sleep_until(start + std::chrono::milliseconds(5 * seq));  // pacing, not waiting
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(viewed.wait([](const auto& got) { return !got.empty() && got.back().seq() == kCount; }))
      << "the newest sample reaches the viewer";
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::lock_guard<std::mutex> lock(viewed.m);
  const auto& got = viewed.samples;
  EXPECT_LE(got.size(), static_cast<std::size_t>(after * 20.0) + 3) << "at most 20 Hz over " << after << " s";
  EXPECT_GE(got.size(), static_cast<std::size_t>(seconds * 20.0 * 0.5)) << "about 20 Hz over " << seconds << " s";
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_DOUBLE_EQ(got[i].x_i(), 0.5 * got[i].seq()) << "as published";
    EXPECT_EQ(got[i].stamp_ns(), 1000 + static_cast<std::int64_t>(got[i].seq()));
    if (i > 0) {
      EXPECT_GT(got[i].seq(), got[i - 1].seq()) << "in order, each once";
    }
  }
  EXPECT_EQ(viewer.matched_writers(), 1);
  EXPECT_EQ(pipeline.reader.matched_writers(), 1) << "the tap is in a partition no pipeline reader is in";
  {
    std::lock_guard<std::mutex> plock(pipeline.m);
    EXPECT_GE(pipeline.samples.size(), kCount * 9 / 10) << "every sample, but for best effort's rare loss";
  }
}

// Without a rate, or for a topic the viewer reads directly, an Output makes no tap.
TEST(ViewTap, NoRateOrADirectTopicMakesNoTap) {
  const rt::RunContext ctx = test_context(test_domain(1), rt::ClockMode::Realtime, 0);
  rt::Participant p(ctx.dds, "camera_face_detector", false);
  rt::Output<msg::FaceObservation> untapped(p, "", {}, nullptr, 0.0);
  EXPECT_FALSE(untapped.wait_for_viewers(0, std::chrono::milliseconds(0)));
  rt::Output<msg::ComponentStatus> status(p, "", {}, nullptr, 20.0);
  EXPECT_FALSE(status.wait_for_viewers(0, std::chrono::milliseconds(0)));
  rt::Output<msg::FaceObservation> tapped(p, "", {}, nullptr, 20.0);
  EXPECT_TRUE(tapped.wait_for_viewers(0, std::chrono::milliseconds(0)));
}

}  // namespace
