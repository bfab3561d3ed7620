// The bridge's core (bridge.h): the protocol's frames and one client's session.
#include "facetrack/app/bridge.h"

#include <arpa/inet.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

namespace facetrack::app {

bool is_loopback_address(const std::string& address) {
  if (address == "localhost" || address == "::1") return true;
  in_addr a{};
  return inet_pton(AF_INET, address.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

namespace bridge {

using nlohmann::json;

std::string server_info_json(const std::string& name, const std::string& session_id,
                             const std::map<std::string, std::string>& metadata) {
  // No capabilities: no clientPublish, parameters, services or assets. A read-only server.
  json j{{"op", "serverInfo"},
         {"name", name},
         {"capabilities", json::array()},
         {"metadata", metadata},
         {"sessionId", session_id}};
  return j.dump();
}

std::string advertise_json(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string status_json(int level, const std::string& message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

void message_frame(std::uint32_t subscription, std::uint64_t time_ns, const std::string& payload, std::string& out) {
  out.resize(13 + payload.size());
  out[0] = 0x01;
  for (int i = 0; i < 4; ++i) out[1 + i] = static_cast<char>((subscription >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) out[5 + i] = static_cast<char>((time_ns >> (8 * i)) & 0xff);
  std::memcpy(out.data() + 13, payload.data(), payload.size());
}

namespace {

Request closing(const std::string& why) {
  Request r;
  r.close = true;
  r.message = why;
  return r;
}

Request answer(int level, const std::string& message) {
  Request r;
  r.level = level;
  r.message = message;
  return r;
}

bool as_id(const json& v, std::uint32_t& out) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) return false;
  const auto n = v.get<std::uint64_t>();
  if (n > std::numeric_limits<std::uint32_t>::max()) return false;
  out = static_cast<std::uint32_t>(n);
  return true;
}

constexpr const char* kReadOnly = "this bridge is read-only: it takes no client channels or messages";

}  // namespace

Request parse_text(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return closing("a text frame that is not JSON");
  if (!j.is_object() || !j.contains("op") || !j["op"].is_string())
    return closing("a text frame that is not a JSON object with a string 'op'");
  const std::string op = j["op"].get<std::string>();
  if (op == "subscribe") {
    const json& subs = j.contains("subscriptions") ? j["subscriptions"] : json();
    if (!subs.is_array()) return closing("subscribe: 'subscriptions' is not an array");
    if (subs.size() > kMaxSubscriptions)
      return closing("subscribe: " + std::to_string(subs.size()) + " subscriptions in one request (at most " +
                     std::to_string(kMaxSubscriptions) + ")");
    Request r;
    for (const auto& s : subs) {
      std::uint32_t id = 0, channel = 0;
      if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !as_id(s["id"], id) ||
          !as_id(s["channelId"], channel))
        return closing("subscribe: a subscription without a whole 'id' and 'channelId'");
      r.subscribe.emplace_back(id, channel);
    }
    return r;
  }
  if (op == "unsubscribe") {
    const json& ids = j.contains("subscriptionIds") ? j["subscriptionIds"] : json();
    if (!ids.is_array()) return closing("unsubscribe: 'subscriptionIds' is not an array");
    if (ids.size() > kMaxSubscriptions) return closing("unsubscribe: too many ids in one request");
    Request r;
    for (const auto& v : ids) {
      std::uint32_t id = 0;
      if (!as_id(v, id)) return closing("unsubscribe: an id that is not a whole number");
      r.unsubscribe.push_back(id);
    }
    return r;
  }
  if (op == "advertise" || op == "unadvertise") return answer(2, std::string(op) + " refused: " + kReadOnly);
  // Its name cut short: an answer never grows with what a client sends.
  const std::string name = op.size() > 64 ? op.substr(0, 64) + "..." : op;
  return answer(1, "'" + name + "' is not supported by this bridge (no capability for it); ignored");
}

Request parse_binary(const std::string& bytes) {
  if (!bytes.empty() && bytes[0] == 0x01) return answer(2, std::string("message data refused: ") + kReadOnly);
  return closing("a binary frame with an opcode this protocol does not give clients");
}

std::string refused_handshake(const BridgeConfig& c, const std::string& host, const std::string& origin) {
  std::string name = host;
  if (!name.empty() && name.front() == '[') {
    name = name.substr(1, name.find(']') == std::string::npos ? std::string::npos : name.find(']') - 1);
  } else if (const auto colon = name.rfind(':'); colon != std::string::npos) {
    name = name.substr(0, colon);
  }
  if (!c.expose && !is_loopback_address(name))
    return "Host '" + host.substr(0, 64) + "' is not a loopback address (a DNS name pointed at this host?)";
  if (origin.empty() || origin == "http://" + host) return "";
  std::istringstream allowed(c.origins);
  for (std::string o; allowed >> o;)
    if (o == origin) return "";
  return "Origin '" + origin.substr(0, 64) + "' is neither the live page nor in bridge.origins";
}

Session::Session(std::size_t queue, double now_s) : queue_(queue), tokens_(kRequestBurst), last_s_(now_s) {}

Request Session::apply(Request r, const std::vector<Channel>& channels, double now_s) {
  // A token per request, refilled at kRequestsPerSecond: a flood of small requests costs the
  // server as much as a big one.
  tokens_ = std::min(kRequestBurst, tokens_ + (now_s - last_s_) * kRequestsPerSecond);
  last_s_ = now_s;
  if (r.close) return r;
  if (tokens_ < 1.0)
    return closing("more than " + std::to_string(static_cast<int>(kRequestBurst)) + " requests at " +
                   std::to_string(static_cast<int>(kRequestsPerSecond)) + " a second");
  tokens_ -= 1.0;
  std::string refused;
  for (const auto& request : r.subscribe) {
    const std::uint32_t id = request.first, channel = request.second;  // lambdas below take them
    const bool known = std::any_of(channels.begin(), channels.end(), [&](const Channel& c) { return c.id == channel; });
    const bool taken = std::any_of(subs_.begin(), subs_.end(), [&](const Sub& s) { return s.id == id; });
    if (!known) {
      refused += (refused.empty() ? "" : "; ") + ("no channel " + std::to_string(channel));
    } else if (taken) {
      refused += (refused.empty() ? "" : "; ") + ("subscription id " + std::to_string(id) + " is in use");
    } else {
      if (subs_.size() >= kMaxSubscriptions)
        return closing("more than " + std::to_string(kMaxSubscriptions) + " subscriptions");
      subs_.push_back({id, channel, {}});
    }
  }
  for (const auto id : r.unsubscribe) {
    const auto it = std::find_if(subs_.begin(), subs_.end(), [&](const Sub& s) { return s.id == id; });
    if (it == subs_.end())
      refused += (refused.empty() ? "" : "; ") + ("no subscription " + std::to_string(id));
    else
      subs_.erase(it);
  }
  if (!refused.empty()) return answer(2, refused);
  if (r.level >= 0) return answer(r.level, r.message);
  return {};
}

void Session::queue(Sub& sub, const SamplePtr& s) {
  if (sub.waiting.size() >= queue_) {
    sub.waiting.pop_front();
    ++dropped_;
  }
  sub.waiting.push_back(s);
}

void Session::offer(std::uint32_t channel, const SamplePtr& s) {
  for (auto& sub : subs_)
    if (sub.channel == channel) queue(sub, s);
}

bool Session::has(std::uint32_t subscription, std::uint32_t channel) const {
  return std::any_of(subs_.begin(), subs_.end(),
                     [&](const Sub& s) { return s.id == subscription && s.channel == channel; });
}

void Session::offer_to(std::uint32_t subscription, const SamplePtr& s) {
  for (auto& sub : subs_)
    if (sub.id == subscription) queue(sub, s);
}

bool Session::next(std::string& frame) {
  for (std::size_t k = 0; k < subs_.size(); ++k) {
    Sub& sub = subs_[(turn_ + k) % subs_.size()];
    if (sub.waiting.empty()) continue;
    message_frame(sub.id, sub.waiting.front()->time_ns, sub.waiting.front()->data, frame);
    sub.waiting.pop_front();
    turn_ = (turn_ + k + 1) % subs_.size();
    return true;
  }
  return false;
}

std::size_t Session::waiting() const {
  std::size_t n = 0;
  for (const auto& s : subs_) n += s.waiting.size();
  return n;
}

}  // namespace bridge
}  // namespace facetrack::app
