// The Foxglove WebSocket bridge (`facetrack bridge`, protocol foxglove.websocket.v1): its config
// and its DDS-free core. The server (src/commands/bridge.cpp) is websocketpp over asio.
//
// Inputs:  BridgeConfig (`bridge:`); the robot's channels (topic, schema name, the omgidl text);
//          each DDS sample's CDR bytes (serialised again from the sample taken, which gives the
//          bytes its writer sent), with its receive time (ns since the epoch);
//          a client's text (JSON) and binary frames.
// Outputs: the server's text frames (serverInfo, advertise, status) and Message Data frames
//          (opcode 0x01, subscription id uint32 LE, receive time uint64 LE, the CDR bytes), and per
//          client the next frame to send.
// Read-only: serverInfo names no clientPublish capability, and a client's advertise or message
// data is refused with an error status; nothing a client sends reaches DDS (the bridge has no
// writer). A client that sends what is not the protocol, more requests than the rate allows, or
// more subscriptions than kMaxSubscriptions is disconnected. A client that reads slower than the
// robot writes loses messages per channel, oldest first: at most `queue` wait per subscription,
// so its memory is bounded, and the DDS readers never wait for a socket.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "facetrack/runtime/config_schema.h"

namespace facetrack::app {

struct BridgeConfig {
  bool enabled = false;               // launch starts it as its own process
  std::string address = "127.0.0.1";  // the interface it listens on
  bool expose = false;                // required for any address but loopback (docs/deployment.md)
  int port = 8765;                    // 0: any free port (printed)
  bool page = true;                   // serve the live page over HTTP on the same port
  int queue = 4;                      // messages per subscription waiting for a slow client
  // MB queued in websocketpp for a client before its queues hold (what is being written and the
  // socket's 256 KB come on top: about twice this at most).
  double client_buffer = 1.0;
  double max_message = 1.0;  // MB: a client frame above this disconnects it
  int max_clients = 8;
  // Hz: how often each pipeline topic reaches the bridge, from a tap in the process that writes
  // it (runtime/view_tap.h), off the control path.
  double rate = 10.0;
  // Web pages (their Origin) that may connect besides the live page itself; a client that is no
  // browser sends none and may connect.
  std::string origins = "https://app.foxglove.dev";
};

// True for 127.0.0.0/8 and ::1 ("localhost" too).
bool is_loopback_address(const std::string& address);

inline void declare(config::Fields& f, BridgeConfig& c) {
  f.field("enabled", c.enabled, "", {}, "facetrack launch starts the bridge as its own process");
  f.field("address", c.address, "", {},
          "the interface it listens on; any but loopback needs expose: true (docs/deployment.md)");
  f.field("expose", c.expose, "", {},
          "true: allow an address other than loopback (anyone who reaches it sees every topic)");
  if (f.reading() && !is_loopback_address(c.address) && !c.expose)
    f.fail("address", "'" + c.address + "' is not loopback: set bridge.expose: true to serve other hosts");
  f.field("port", c.port, "", config::in_range(0, 65535), "TCP port of the WebSocket and the page (0: any free one)");
  f.field("page", c.page, "", {}, "serve the live page at http://ADDRESS:PORT/");
  f.field("queue", c.queue, "", config::in_range(1, 1000),
          "messages per subscription a slow client may have waiting; the oldest goes first");
  f.field("client_buffer", c.client_buffer, "MB", config::in_range(0.01, 100.0),
          "written to a client's socket and not yet sent, before its queues hold");
  f.field("max_message", c.max_message, "MB", config::in_range(0.001, 16.0),
          "a client frame above this disconnects it");
  f.field("max_clients", c.max_clients, "", config::in_range(1, 100), "connections at once; one more is refused");
  f.field("rate", c.rate, "Hz", config::in_range(1.0, 60.0),
          "how often each pipeline topic reaches the bridge: the newest sample, from a tap in the process that writes "
          "it, off the control path (status and image: every sample)");
  f.field("origins", c.origins, "", {},
          "space-separated web origins that may connect besides the live page (a page elsewhere may not read the "
          "robot)");
}

namespace bridge {

// Why a WebSocket handshake is refused, or "" when it may go on. A browser sends every page's
// requests with that page's Origin, and a DNS name of an attacker's can point at 127.0.0.1: so
// unless the bridge is exposed, the Host must be a loopback address, and an Origin must be the
// live page's own (http://HOST) or one of `origins`.
std::string refused_handshake(const BridgeConfig& c, const std::string& host, const std::string& origin);

// Active subscriptions per client: more in one go is a flood, and disconnects.
inline constexpr std::size_t kMaxSubscriptions = 64;
// Requests a client may send at once, and per second after that.
inline constexpr double kRequestBurst = 100.0;
inline constexpr double kRequestsPerSecond = 20.0;

struct Channel {
  std::uint32_t id = 0;
  std::string topic;        // "facetrack/sim_robot/wheel_command"
  std::string schema_name;  // "facetrack::msg::WheelCommand"
  std::string schema;       // the IDL text that defines it (omgidl), or a JSON schema
  std::string encoding = "cdr";
  std::string schema_encoding = "omgidl";
};

std::string server_info_json(const std::string& name, const std::string& session_id,
                             const std::map<std::string, std::string>& metadata);
std::string advertise_json(const std::vector<Channel>& channels);
// level: 0 info, 1 warning, 2 error.
std::string status_json(int level, const std::string& message);
// A Message Data frame into `out` (reused: it grows to the largest message and stays).
void message_frame(std::uint32_t subscription, std::uint64_t time_ns, const std::string& payload, std::string& out);

// One DDS sample, shared by every client that waits for it.
struct Sample {
  std::uint64_t time_ns = 0;  // when the bridge received it
  std::string data;           // its CDR bytes as on the wire
};
using SamplePtr = std::shared_ptr<const Sample>;

// What a client's frame asks for. `close`: disconnect it, with `message` as the reason.
struct Request {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subscribe;  // (subscription id, channel id)
  std::vector<std::uint32_t> unsubscribe;
  int level = -1;       // a status to answer with (0..2), -1 none
  std::string message;  // its text, or the reason to close
  bool close = false;
};
Request parse_text(const std::string& text);
Request parse_binary(const std::string& bytes);

// One client: its subscriptions, what waits for it, and its request budget.
class Session {
 public:
  Session(std::size_t queue, double now_s);
  // Applies a parsed request at `now_s`: subscriptions change; the answer is a status (or a
  // close) for the client. Channel ids not in `channels` are refused one by one.
  Request apply(Request r, const std::vector<Channel>& channels, double now_s);
  // A sample of `channel` for every subscription on it; a full queue drops its oldest.
  void offer(std::uint32_t channel, const SamplePtr& s);
  // The same for one subscription only (a status channel's last samples, for a new subscriber).
  void offer_to(std::uint32_t subscription, const SamplePtr& s);
  // Whether `subscription` is active, on `channel`.
  bool has(std::uint32_t subscription, std::uint32_t channel) const;
  // The next frame to send, taking subscriptions in turn so that no channel starves another.
  bool next(std::string& frame);
  std::size_t subscriptions() const { return subs_.size(); }
  std::size_t waiting() const;
  std::uint64_t dropped() const { return dropped_; }

 private:
  struct Sub {
    std::uint32_t id, channel;
    std::deque<SamplePtr> waiting;
  };
  std::size_t queue_;
  std::vector<Sub> subs_;
  std::size_t turn_ = 0;
  double tokens_, last_s_;
  std::uint64_t dropped_ = 0;
  void queue(Sub& sub, const SamplePtr& s);
};

}  // namespace bridge
}  // namespace facetrack::app
