// facetrack bridge: every topic of a robot over the Foxglove WebSocket protocol (bridge.h), and
// the live page (page/live.html) over HTTP on the same port. websocketpp over standalone asio, one
// thread: the DDS readers only hand a sample over (the thread takes them every 20 ms), so a
// socket never holds them up.
#define ASIO_STANDALONE
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <pthread.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facetrack/app/bridge.h"
#include "facetrack/app/cdr.h"
#include "facetrack/app/cli.h"
#include "facetrack/app/deployment.h"
#include "facetrack/app/keystore.h"
#include "facetrack/app/tools.h"
#include "facetrack/runtime/dds.h"
#include "facetrack/runtime/log.h"
#include "facetrack/runtime/topics.h"

extern const char* const kFacetrackIdl;
extern const char* const kLivePage;

namespace facetrack::app {

namespace {

using Server = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;
using Clock = std::chrono::steady_clock;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::chrono::milliseconds kPeriod{20};  // the server's thread takes the DDS samples this often
constexpr const char* kWritersSchema =
    R"({"type":"object","properties":{"alive":{"type":"array","items":{"type":"object","properties":)"
    R"({"participant":{"type":"string"},"pid":{"type":"integer"}}}}}})";

const char* kBridgeUsage =
    "usage: facetrack bridge CONFIG [--duration S] [--set KEY=VALUE]... [--keystore DIR]\n"
    "\n"
    "Serves every topic of CONFIG's robot over the Foxglove WebSocket protocol\n"
    "(foxglove.websocket.v1) at ws://ADDRESS:PORT, from CONFIG's bridge: section (default\n"
    "127.0.0.1:8765): each topic a channel with its omgidl schema, each sample's CDR bytes as\n"
    "received. Open it in Foxglove (Open connection, Foxglove WebSocket), or open the live page\n"
    "at http://ADDRESS:PORT/ in a browser. Read-only: clients cannot publish. A slow client loses\n"
    "the oldest messages of each channel. Stops at SIGINT or SIGTERM, or after --duration.\n"
    "\n"
    "options:\n"
    "  --duration S        stop after S seconds\n"
    "  --set KEY=VALUE     override a config value (VALUE is YAML), e.g. bridge.port=9000\n"
    "  --keystore DIR      a secure deployment's keystore, for its bridge identity (default: with\n"
    "                      dds.secure on, CONFIG's dds.keystore)\n"
    "  -h, --help          show this text\n";

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

class Bridge {
 public:
  Bridge(const Deployment& d, const BridgeConfig& c)
      : config_(c), t0_(Clock::now()), log_(runtime::component_logger("bridge")) {
    std::uint32_t id = 0;
    runtime::for_each_topic([&](const auto& sample) {
      using T = runtime::Topic<std::decay_t<decltype(sample)>>;
      typename T::PubSubType type;
      channels_.push_back({++id, runtime::topic_name(d.robot, T::spec.suffix), type.getName(), kFacetrackIdl});
      latched_.push_back(T::spec.kind == runtime::TopicKind::Status);
    });
    // One channel of the bridge's own, JSON: which processes publish ComponentStatus now. A
    // component's status comes once a second; that its process is gone, DDS knows at once.
    writers_channel_ = ++id;
    channels_.push_back({writers_channel_, runtime::topic_name(d.robot, "bridge/status_writers"),
                         "facetrack.bridge.StatusWriters", kWritersSchema});
    channels_.back().encoding = "json";
    channels_.back().schema_encoding = "jsonschema";
    latched_.push_back(true);
    latched_.insert(latched_.begin(), false);  // by channel id, from 1
    pending_.resize(channels_.size() + 1);
    recent_.resize(channels_.size() + 1);
    // What the live page draws beside the data: (20)'s rates, the SI threshold, the limits.
    const auto n = [](double v) { return config::exact_number(v); };
    const auto& k = d.controller;
    info_ = bridge::server_info_json(
        "facetrack bridge", std::to_string(runtime::system_now_ns()),
        {{"robot", d.robot},
         {"domain", std::to_string(d.domain)},
         {"rho_beta", n(k.rho.x() * k.beta.x()) + "," + n(k.rho.y() * k.beta.y()) + "," + n(k.rho.z() * k.beta.z())},
         {"si_threshold", n(k.si_threshold)},
         {"v_max", n(k.limits.v_max)},
         {"w_max", n(k.limits.w_max)},
         {"w_t_max", n(k.limits.w_t_max)}});
    advertise_ = bridge::advertise_json(channels_);

    server_.clear_access_channels(websocketpp::log::alevel::all);
    server_.clear_error_channels(websocketpp::log::elevel::all);
    server_.init_asio(&io_);
    server_.set_reuse_addr(true);
    server_.set_max_message_size(static_cast<std::size_t>(c.max_message * 1e6));
    server_.set_max_http_body_size(4096);
    server_.set_validate_handler([this](Handle h) { return validate(h); });
    server_.set_open_handler([this](Handle h) { open(h); });
    server_.set_close_handler([this](Handle h) { closed(h); });
    server_.set_fail_handler([this](Handle h) { clients_.erase(h); });
    server_.set_message_handler([this](Handle h, Server::message_ptr m) { message(h, m); });
    server_.set_http_handler([this](Handle h) { http(h); });
    // The kernel's share of a slow client's backlog stays small too (Linux would let it grow to
    // megabytes), so bridge.client_buffer and bridge.queue are what bound it.
    server_.set_socket_init_handler([](Handle, asio::ip::tcp::socket& s) {
      std::error_code ec;
      s.set_option(asio::socket_base::send_buffer_size(256 * 1024), ec);
    });
  }

  // Binds, or throws UsageError: a port that is taken is one line.
  int listen(const std::string& config_file) {
    std::error_code ec;
    server_.listen(config_.address, std::to_string(config_.port), ec);
    if (!ec) server_.start_accept(ec);
    if (ec)
      throw UsageError{config_file + ": bridge.port: cannot listen on " + config_.address + ":" +
                       std::to_string(config_.port) + ": " + ec.message()};
    const auto local = server_.get_local_endpoint(ec);
    return ec ? config_.port : local.port();
  }

  // From a DDS thread: hands the sample over. The server's thread takes what has come every
  // kPeriod, rather than waking for each sample: a viewer gains nothing from 20 ms less, and the
  // robot's cores are spared a wake-up of the bridge and of each client per sample.
  void push(std::uint32_t channel, std::string bytes) {
    auto s = std::make_shared<bridge::Sample>();
    s->time_ns = static_cast<std::uint64_t>(runtime::system_now_ns());
    s->data = std::move(bytes);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& q = pending_[channel];
      if (q.size() >= static_cast<std::size_t>(config_.queue)) {
        q.pop_front();  // the server's thread is behind: the oldest goes, as for a client
        ++behind_;
      }
      q.push_back(std::move(s));
    }
  }

  // The status writers' JSON ({"alive": [{"participant", "pid"}...]}), asked every 100 ms, sent
  // when it changes and once a second.
  void watch_writers(std::function<std::string()> f) { writers_ = std::move(f); }

  // Runs until `stop()` returns true (checked every kPeriod).
  void run(const std::function<bool()>& stop) {
    tick(stop);
    io_.run();
  }

  std::uint64_t sent() const { return sent_; }
  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t behind() const { return behind_; }
  std::uint64_t served() const { return served_; }

 private:
  struct Client {
    bridge::Session session;
    std::string frame;  // reused for each message
  };

  bool validate(Handle h) {
    auto con = server_.get_con_from_hdl(h);
    const auto& offered = con->get_requested_subprotocols();
    if (std::find(offered.begin(), offered.end(), kSubprotocol) == offered.end()) {
      con->set_status(websocketpp::http::status_code::bad_request);
      con->set_body(std::string("this server speaks ") + kSubprotocol + " only\n");
      return false;
    }
    if (const std::string why =
            bridge::refused_handshake(config_, con->get_request_header("Host"), con->get_request_header("Origin"));
        !why.empty()) {
      con->set_status(websocketpp::http::status_code::forbidden);
      con->set_body(why + "\n");
      log_->warn("refused a client from {}: {}", con->get_remote_endpoint(), why);
      return false;
    }
    if (clients_.size() >= static_cast<std::size_t>(config_.max_clients)) {
      con->set_status(websocketpp::http::status_code::service_unavailable);
      con->set_body("bridge.max_clients (" + std::to_string(config_.max_clients) + ") are connected\n");
      log_->warn("refused a client from {}: {} are connected (bridge.max_clients)", con->get_remote_endpoint(),
                 clients_.size());
      return false;
    }
    con->select_subprotocol(kSubprotocol);
    return true;
  }

  void open(Handle h) {
    auto con = server_.get_con_from_hdl(h);
    clients_.emplace(h, Client{bridge::Session(static_cast<std::size_t>(config_.queue), seconds_since(t0_)), {}});
    ++served_;
    log_->info("client {} connected ({} now)", con->get_remote_endpoint(), clients_.size());
    std::error_code ec;
    server_.send(h, info_, websocketpp::frame::opcode::text, ec);
    if (!ec) server_.send(h, advertise_, websocketpp::frame::opcode::text, ec);
  }

  // A close that message() did not decide: the client's own, or websocketpp's (a frame above
  // bridge.max_message is 1009).
  void closed(Handle h) {
    if (clients_.erase(h) == 0) return;
    std::error_code ec;
    auto con = server_.get_con_from_hdl(h, ec);
    if (ec) return;
    const auto code = con->get_local_close_code();
    if (code == websocketpp::close::status::normal || code == websocketpp::close::status::going_away)
      log_->info("client {} disconnected ({} now)", con->get_remote_endpoint(), clients_.size());
    else
      log_->warn("client {} closed: {} ({}) {}", con->get_remote_endpoint(),
                 websocketpp::close::status::get_string(code), code, con->get_local_close_reason());
  }

  void message(Handle h, const Server::message_ptr& m) {
    auto it = clients_.find(h);
    if (it == clients_.end()) return;
    const bool text = m->get_opcode() == websocketpp::frame::opcode::text;
    bridge::Request r = text ? bridge::parse_text(m->get_payload()) : bridge::parse_binary(m->get_payload());
    const auto asked = r.subscribe;
    std::set<std::uint32_t> before;  // the subscriptions that were there already
    for (const auto& [sub, channel] : asked)
      if (it->second.session.has(sub, channel)) before.insert(sub);
    r = it->second.session.apply(std::move(r), channels_, seconds_since(t0_));
    std::error_code ec;
    auto con = server_.get_con_from_hdl(h, ec);
    if (!ec && !r.close && r.level >= 0 &&
        con->get_buffered_amount() >= static_cast<std::size_t>(config_.client_buffer * 1e6)) {
      // A client that asks and never reads would have its answers pile up: it goes instead.
      r.close = true;
      r.message = "answers waiting unread past bridge.client_buffer";
    }
    if (r.close) {
      if (!ec) log_->warn("client {} disconnected: {}", con->get_remote_endpoint(), r.message);
      server_.close(h, websocketpp::close::status::policy_violation, r.message.substr(0, 120), ec);
      clients_.erase(it);
      return;
    }
    if (r.level >= 0) server_.send(h, bridge::status_json(r.level, r.message), websocketpp::frame::opcode::text, ec);
    // A status topic is transient-local in DDS: a new subscriber gets each component's last status
    // at once, as a DDS observer would, not after up to a second. Only to a subscription this
    // request made (not one refused, nor one asked twice).
    for (const auto& [sub, channel] : asked)
      if (channel < latched_.size() && latched_[channel] && before.insert(sub).second &&
          it->second.session.has(sub, channel))
        for (const auto& s : recent_[channel]) it->second.session.offer_to(sub, s);
    flush(h, it->second);
  }

  void http(Handle h) {
    auto con = server_.get_con_from_hdl(h);
    const std::string path = con->get_resource();
    if (config_.page && (path == "/" || path.rfind("/?", 0) == 0)) {
      con->set_status(websocketpp::http::status_code::ok);
      con->append_header("Content-Type", "text/html; charset=utf-8");
      con->append_header("Cache-Control", "no-store");
      con->set_body(kLivePage);
      return;
    }
    con->set_status(websocketpp::http::status_code::not_found);
    con->append_header("Content-Type", "text/plain");
    con->set_body(config_.page ? "not found: the live page is at /\n" : "not found (bridge.page is off)\n");
  }

  void pump() {
    std::vector<std::deque<bridge::SamplePtr>> got(pending_.size());
    {
      std::lock_guard<std::mutex> lock(mutex_);
      got.swap(pending_);
      pending_.resize(got.size());
    }
    for (std::uint32_t ch = 0; ch < got.size(); ++ch)
      if (latched_[ch])
        for (const auto& s : got[ch]) {
          recent_[ch].push_back(s);
          if (recent_[ch].size() > kLatched) recent_[ch].pop_front();
        }
    for (auto& [h, c] : clients_) {
      const std::uint64_t before = c.session.dropped();
      for (std::uint32_t ch = 0; ch < got.size(); ++ch)
        for (const auto& s : got[ch]) c.session.offer(ch, s);
      dropped_ += c.session.dropped() - before;
    }
    for (auto& [h, c] : clients_) flush(h, c);
  }

  // Sends while the client's socket has room: what it cannot take waits in its queues.
  void flush(const Handle& h, Client& c) {
    std::error_code ec;
    auto con = server_.get_con_from_hdl(h, ec);
    if (ec) return;
    const auto limit = static_cast<std::size_t>(config_.client_buffer * 1e6);
    while (con->get_buffered_amount() < limit && c.session.next(c.frame)) {
      con->send(c.frame.data(), c.frame.size(), websocketpp::frame::opcode::binary);
      ++sent_;
    }
  }

  void tick(const std::function<bool()>& stop) {
    if (stop()) {
      std::error_code ec;
      server_.stop_listening(ec);
      for (auto& [h, c] : clients_) server_.close(h, websocketpp::close::status::going_away, "bridge stopping", ec);
      clients_.clear();
      timer_.reset();
      // The close handshakes get a moment; io_.stop() ends the run after it.
      auto end = std::make_shared<asio::steady_timer>(io_, std::chrono::milliseconds(200));
      end->async_wait([this, end](const std::error_code&) { io_.stop(); });
      return;
    }
    pump();                               // and a socket that has drained takes more
    if (writers_ && ++ticks_ % 5 == 0) {  // every 100 ms; once a second unchanged
      std::string now = writers_();
      if (now != last_writers_ || ticks_ % 50 == 0) {
        last_writers_ = now;
        push(writers_channel_, std::move(now));
      }
    }
    timer_ = std::make_unique<asio::steady_timer>(io_, kPeriod);
    timer_->async_wait([this, stop](const std::error_code& e) {
      if (!e) tick(stop);
    });
  }

  BridgeConfig config_;
  Clock::time_point t0_;
  std::shared_ptr<spdlog::logger> log_;
  std::vector<bridge::Channel> channels_;
  std::string info_, advertise_;
  asio::io_context io_;
  Server server_;
  std::unique_ptr<asio::steady_timer> timer_;
  std::map<Handle, Client, std::owner_less<Handle>> clients_;
  std::mutex mutex_;
  std::vector<std::deque<bridge::SamplePtr>> pending_;  // by channel id, from the DDS threads
  // A status channel's last samples: one a second from each component, so 16 hold every one.
  static constexpr std::size_t kLatched = 16;
  std::vector<bool> latched_;
  std::vector<std::deque<bridge::SamplePtr>> recent_;
  std::uint64_t behind_ = 0;  // under mutex_
  std::uint64_t sent_ = 0, dropped_ = 0, served_ = 0;
  std::uint32_t writers_channel_ = 0;
  std::function<std::string()> writers_;
  std::string last_writers_;
  std::uint64_t ticks_ = 0;
};

}  // namespace

int bridge_main(const std::vector<std::string>& args) {
  std::string config, duration_text, keystore;
  std::vector<std::string> overrides;
  if (!Options("bridge", kBridgeUsage, args)
           .positional("CONFIG", config)
           .value("--duration", duration_text)
           .value("--keystore", keystore)
           .repeated("--set", overrides)
           .parse())
    return 0;
  const double duration = duration_text.empty() ? 0.0 : seconds_of("--duration", duration_text, 0.001, 1e9);
  auto joined = join_deployment(config, overrides, keystore, kBridgeIdentity);
  if (!joined) return 2;
  const Deployment& d = joined->deployment;
  const runtime::RunContext& ctx = joined->ctx;
  const bool secure = !ctx.dds.keystore.empty();
  catch_interrupts();
  // A viewer never competes with the control loop on the robot's cores: this thread, and every
  // thread started after it (Fast DDS's, asio's), takes the idle policy, which any of the robot's
  // threads preempts at once on waking (batch at nice 10 was preempted only at the scheduler's
  // next pick: docs/performance.md).
  sched_param idle{};
  if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle) != 0)
    runtime::component_logger("bridge")->warn("keeps its priority (SCHED_IDLE refused)");

  Bridge server(d, d.bridge);
  const int port = server.listen(d.file);
  runtime::Participant participant(ctx.dds, "bridge", false);
  std::vector<std::shared_ptr<void>> readers;
  std::shared_ptr<runtime::Reader<msg::ComponentStatus>> statuses;
  std::uint32_t id = 0;
  runtime::for_each_topic([&](const auto& sample) {
    using Msg = std::decay_t<decltype(sample)>;
    const std::uint32_t channel = ++id;
    auto reader = std::make_shared<runtime::Reader<Msg>>(
        participant, typename runtime::Reader<Msg>::Callback([&server, channel](const Msg& s) {
          server.push(channel, serialized(s));
        }),
        // A pipeline topic from its writer's tap, off the control path (view_tap.h).
        runtime::Topic<Msg>::spec.view == runtime::ViewPath::Tap ? runtime::ReaderRole::View
                                                                 : runtime::ReaderRole::Viewer);
    if constexpr (std::is_same_v<Msg, msg::ComponentStatus>) statuses = reader;
    readers.push_back(reader);
  });
  server.watch_writers([&statuses] {
    std::vector<std::pair<std::string, int>> alive;
    for (const auto& w : statuses->live_writers()) alive.emplace_back(w.who.participant, w.who.pid);
    std::sort(alive.begin(), alive.end());
    nlohmann::json list = nlohmann::json::array();
    for (const auto& [name, pid] : alive) list.push_back({{"participant", name}, {"pid", pid}});
    // A name from discovery may hold anything: replaced, not refused, where it is not UTF-8.
    return nlohmann::json{{"alive", list}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  });
  std::cout << "bridge: ws://" << d.bridge.address << ":" << port << " serves " << runtime::topic_table().size()
            << " topics of robot " << d.robot << " on domain " << d.domain;
  if (secure) std::cout << ", secure as " << kBridgeIdentity;
  if (d.bridge.page) std::cout << "; live page at http://" << d.bridge.address << ":" << port << "/";
  std::cout << "\n" << std::flush;
  const auto t0 = Clock::now();
  server.run([&] { return interrupt_requested() || (duration > 0 && seconds_since(t0) >= duration); });
  readers.clear();
  statuses.reset();  // the last reader: no DDS thread pushes after this
  std::cout << "bridge: stopped; " << server.served() << " clients served, " << server.sent() << " messages sent, "
            << server.dropped() << " dropped for slow clients, " << server.behind()
            << " before any client (the bridge was behind)\n";
  return 0;
}

}  // namespace facetrack::app
