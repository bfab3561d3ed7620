// The bridge's core (app/bridge.h): the protocol's frames byte for byte, what each client request
// becomes, and a slow client's queues, which drop the oldest per subscription and never grow.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "facetrack/app/bridge.h"

namespace bridge = facetrack::app::bridge;

namespace {

const std::vector<bridge::Channel> kChannels{{1, "facetrack/r/a", "facetrack::msg::A", "module facetrack {};"},
                                             {2, "facetrack/r/b", "facetrack::msg::B", "module facetrack {};"}};

bridge::SamplePtr sample(std::uint64_t t, const std::string& data) {
  auto s = std::make_shared<bridge::Sample>();
  s->time_ns = t;
  s->data = data;
  return s;
}

TEST(BridgeFrames, MessageDataIsOpcodeOneThenSubscriptionAndTimeLittleEndianThenThePayload) {
  std::string frame;
  bridge::message_frame(0x01020304u, 0x1122334455667788ull, "cdr", frame);
  EXPECT_EQ(frame, std::string("\x01\x04\x03\x02\x01\x88\x77\x66\x55\x44\x33\x22\x11"
                               "cdr",
                               16));
}

TEST(BridgeFrames, ServerInfoNamesNoCapabilitySoClientsMayNotPublish) {
  EXPECT_EQ(
      bridge::server_info_json("facetrack bridge", "7", {{"robot", "r"}}),
      R"({"capabilities":[],"metadata":{"robot":"r"},"name":"facetrack bridge","op":"serverInfo","sessionId":"7"})");
}

TEST(BridgeFrames, AdvertiseGivesEachChannelItsCdrEncodingAndOmgidlSchema) {
  EXPECT_EQ(bridge::advertise_json({kChannels[0]}),
            R"({"channels":[{"encoding":"cdr","id":1,"schema":"module facetrack {};","schemaEncoding":"omgidl",)"
            R"("schemaName":"facetrack::msg::A","topic":"facetrack/r/a"}],"op":"advertise"})");
}

struct BadFrame {
  const char* text;
  const char* reason;
};

class BridgeBadFrames : public ::testing::TestWithParam<BadFrame> {};

// Anything that is not the protocol disconnects, with the reason.
TEST_P(BridgeBadFrames, DisconnectWithTheReason) {
  const bridge::Request r = bridge::parse_text(GetParam().text);
  EXPECT_TRUE(r.close);
  EXPECT_EQ(r.message, GetParam().reason);
}

INSTANTIATE_TEST_SUITE_P(
    Protocol, BridgeBadFrames,
    ::testing::Values(BadFrame{"{{not json", "a text frame that is not JSON"},
                      BadFrame{"[1,2]", "a text frame that is not a JSON object with a string 'op'"},
                      BadFrame{R"({"op":7})", "a text frame that is not a JSON object with a string 'op'"},
                      BadFrame{R"({"op":"subscribe","subscriptions":5})", "subscribe: 'subscriptions' is not an array"},
                      BadFrame{R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
                               "subscribe: a subscription without a whole 'id' and 'channelId'"},
                      BadFrame{R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})",
                               "subscribe: a subscription without a whole 'id' and 'channelId'"},
                      BadFrame{R"({"op":"unsubscribe","subscriptionIds":["a"]})",
                               "unsubscribe: an id that is not a whole number"}));

TEST(BridgeRequests, PublishingIsRefusedWithAnErrorStatusAndTheClientStays) {
  for (const char* text : {R"({"op":"advertise","channels":[]})", R"({"op":"unadvertise","channelIds":[1]})"}) {
    const bridge::Request r = bridge::parse_text(text);
    EXPECT_FALSE(r.close);
    EXPECT_EQ(r.level, 2);
    EXPECT_NE(r.message.find("refused: this bridge is read-only"), std::string::npos) << r.message;
  }
  const bridge::Request data = bridge::parse_binary(std::string("\x01\x00\x00\x00\x00", 5));
  EXPECT_FALSE(data.close);
  EXPECT_EQ(data.message, "message data refused: this bridge is read-only: it takes no client channels or messages");
  EXPECT_TRUE(bridge::parse_binary("\x07").close);
  EXPECT_TRUE(bridge::parse_binary("").close);
  const bridge::Request other = bridge::parse_text(R"({"op":"getParameters","parameterNames":[]})");
  EXPECT_EQ(other.level, 1);
  EXPECT_FALSE(other.close);
}

TEST(BridgeSession, SubscribesKnownChannelsAndRefusesUnknownOnesAndTakenIds) {
  bridge::Session s(4, 0.0);
  auto r = s.apply(bridge::parse_text(R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":1},)"
                                      R"({"id":6,"channelId":9},{"id":5,"channelId":2}]})"),
                   kChannels, 0.0);
  EXPECT_EQ(s.subscriptions(), 1u);
  EXPECT_EQ(r.level, 2);
  EXPECT_EQ(r.message, "no channel 9; subscription id 5 is in use");
  s.offer(1, sample(10, "a"));
  s.offer(2, sample(11, "b"));
  std::string frame;
  ASSERT_TRUE(s.next(frame));
  EXPECT_EQ(frame.substr(1, 4), std::string("\x05\x00\x00\x00", 4));
  EXPECT_EQ(frame.substr(13), "a");
  EXPECT_FALSE(s.next(frame)) << "channel 2 has no subscription";
  r = s.apply(bridge::parse_text(R"({"op":"unsubscribe","subscriptionIds":[5,8]})"), kChannels, 0.0);
  EXPECT_EQ(r.message, "no subscription 8");
  EXPECT_EQ(s.subscriptions(), 0u);
}

// A client that never reads: each subscription keeps its `queue` newest, the rest are dropped
// and counted, and the session never holds more.
TEST(BridgeSession, ASlowClientLosesTheOldestPerSubscriptionAndNeverHoldsMoreThanItsQueue) {
  bridge::Session s(3, 0.0);
  s.apply(bridge::parse_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":2,"channelId":2}]})"),
          kChannels, 0.0);
  for (int k = 0; k < 1000; ++k) {
    s.offer(1, sample(static_cast<std::uint64_t>(k), "a" + std::to_string(k)));
    if (k % 10 == 0) s.offer(2, sample(static_cast<std::uint64_t>(k), "b" + std::to_string(k)));
    ASSERT_LE(s.waiting(), 6u);
  }
  EXPECT_EQ(s.dropped(), 997u + 97u);
  std::vector<std::string> got;
  for (std::string frame; s.next(frame);) got.push_back(frame.substr(13));
  // The newest three of each, the two channels in turn.
  EXPECT_EQ(got, (std::vector<std::string>{"a997", "b970", "a998", "b980", "a999", "b990"}));
}

TEST(BridgeSession, AFloodOfRequestsOrSubscriptionsDisconnects) {
  bridge::Session s(4, 0.0);
  bridge::Request r;
  int accepted = 0;
  for (int k = 0; k < 10000 && !r.close; ++k, ++accepted)
    r = s.apply(bridge::parse_text(R"({"op":"unsubscribe","subscriptionIds":[]})"), kChannels, 0.0);
  EXPECT_TRUE(r.close);
  EXPECT_EQ(accepted, 101) << "the burst, then the one refused";
  EXPECT_EQ(r.message, "more than 100 requests at 20 a second");
  // After a second the budget has 20 more.
  r = s.apply(bridge::parse_text(R"({"op":"unsubscribe","subscriptionIds":[]})"), kChannels, 1.0);
  EXPECT_FALSE(r.close);

  std::string many = R"({"op":"subscribe","subscriptions":[)";
  for (int k = 0; k < 65; ++k)
    many += std::string(k ? "," : "") + R"({"id":)" + std::to_string(k) + R"(,"channelId":1})";
  r = bridge::parse_text(many + "]}");
  EXPECT_TRUE(r.close);
  EXPECT_EQ(r.message, "subscribe: 65 subscriptions in one request (at most 64)");
}

TEST(BridgeConfigRules, OnlyLoopbackAddressesAreLoopback) {
  for (const char* a : {"127.0.0.1", "127.1.2.3", "localhost", "::1"})
    EXPECT_TRUE(facetrack::app::is_loopback_address(a)) << a;
  for (const char* a : {"0.0.0.0", "10.0.0.1", "192.168.1.2", "::", "", "128.0.0.1"})
    EXPECT_FALSE(facetrack::app::is_loopback_address(a)) << a;
}

// A page elsewhere (another Origin) may not read the robot, nor a DNS name pointed at loopback;
// the live page itself, a client that is no browser, and Foxglove's web app may.
TEST(BridgeHandshake, OnlyLoopbackHostsAndTheLivePagesOwnOrAllowedOrigins) {
  facetrack::app::BridgeConfig c;
  EXPECT_EQ(bridge::refused_handshake(c, "127.0.0.1:8765", ""), "");
  EXPECT_EQ(bridge::refused_handshake(c, "127.0.0.1:8765", "http://127.0.0.1:8765"), "");
  EXPECT_EQ(bridge::refused_handshake(c, "localhost:8765", "https://app.foxglove.dev"), "");
  EXPECT_EQ(bridge::refused_handshake(c, "[::1]:8765", ""), "");
  EXPECT_EQ(bridge::refused_handshake(c, "127.0.0.1:8765", "https://evil.example"),
            "Origin 'https://evil.example' is neither the live page nor in bridge.origins");
  EXPECT_EQ(bridge::refused_handshake(c, "evil.example:8765", "http://evil.example:8765"),
            "Host 'evil.example:8765' is not a loopback address (a DNS name pointed at this host?)");
  c.expose = true;
  EXPECT_EQ(bridge::refused_handshake(c, "robot.local:8765", "http://robot.local:8765"), "");
  EXPECT_NE(bridge::refused_handshake(c, "robot.local:8765", "https://evil.example"), "");
}

}  // namespace
