#include "swarmtrack/live/foxglove_server.h"

// Standalone asio, std:: threads and functions (no Boost) for websocketpp.
#define ASIO_STANDALONE
#define _WEBSOCKETPP_CPP11_STL_
#include <condition_variable>
#include <cstring>
#include <deque>
#include <future>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <vector>
#include <websocketpp/base64/base64.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "swarmtrack/core/clock.h"

namespace swarmtrack::live {
namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::uint8_t kOpMessageData = 0x01;
constexpr std::uint8_t kOpTime = 0x02;
// websocketpp's own send buffer per connection: above this we keep frames in our (bounded) queue.
constexpr std::size_t kSocketBufferBytes = 1u << 20;

void PutLe(std::string* out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

struct Frame {
  bool binary = true;
  bool droppable = true;  ///< message data; control frames (advertise, status, time) are kept
  std::string bytes;
};

struct Client {
  std::uint64_t number = 0;  ///< 1, 2, ... in order of connection (log lines)
  std::string remote;
  std::map<std::uint32_t, std::uint16_t> subscriptions;  ///< subscription id -> channel
  std::map<std::uint16_t, std::uint32_t> by_channel;     ///< channel -> subscription id
  std::deque<Frame> queue;
  std::size_t queued_bytes = 0;
  bool flush_scheduled = false;
  std::uint64_t sent = 0;
  std::uint64_t dropped = 0;
};

struct ChannelInfo {
  std::uint16_t id = 0;
  std::string topic, encoding, schema_name, schema_encoding, schema_base64;
};

}  // namespace

struct FoxgloveServer::Impl {
  ServerOptions options;
  WsServer ws;
  std::thread io;
  int port = 0;
  bool running = false;

  mutable std::mutex mu;
  std::condition_variable subscribed_cv;
  bool any_subscription = false;
  struct Schema {
    std::string name, encoding, data;
  };
  std::vector<Schema> schemas;        ///< id - 1
  std::vector<ChannelInfo> channels;  ///< id
  std::map<Hdl, Client, std::owner_less<Hdl>> clients;
  std::uint64_t next_client = 1;
  std::uint64_t last_time_ns = 0;
  bool time_sent = false;
  ServerStats stats;

  void Log(const std::string& line) const {
    if (options.log)
      options.log(line);
    else
      std::cerr << "foxglove: " << line << "\n";
  }

  static nlohmann::json ChannelJson(const ChannelInfo& c) {
    nlohmann::json j{{"id", c.id},
                     {"topic", c.topic},
                     {"encoding", c.encoding},
                     {"schemaName", c.schema_name},
                     {"schema", c.schema_base64}};
    if (!c.schema_encoding.empty()) j["schemaEncoding"] = c.schema_encoding;
    return j;
  }

  // Caller holds mu. Queues a frame and makes sure the I/O thread will send it.
  void Enqueue(const Hdl& hdl, Client& c, Frame f) {
    c.queued_bytes += f.bytes.size();
    c.queue.push_back(std::move(f));
    if (!c.flush_scheduled) {
      c.flush_scheduled = true;
      asio::post(ws.get_io_service(), [this, hdl] { Flush(hdl); });
    }
  }

  void SendText(const Hdl& hdl, Client& c, const nlohmann::json& j) { Enqueue(hdl, c, {false, false, j.dump()}); }

  void Status(const Hdl& hdl, Client& c, int level, const std::string& message) {
    SendText(hdl, c, {{"op", "status"}, {"level", level}, {"message", message}});
  }

  // I/O thread: hands queued frames to websocketpp while its buffer has room; retries shortly if
  // the socket is backed up.
  void Flush(const Hdl& hdl) {
    std::lock_guard<std::mutex> lock(mu);
    auto it = clients.find(hdl);
    if (it == clients.end()) return;
    Client& c = it->second;
    std::error_code ec;
    WsServer::connection_ptr con = ws.get_con_from_hdl(hdl, ec);
    if (ec || !con) {
      c.flush_scheduled = false;
      return;
    }
    while (!c.queue.empty() && con->get_buffered_amount() < kSocketBufferBytes) {
      Frame& f = c.queue.front();
      const auto error =
          con->send(f.bytes, f.binary ? websocketpp::frame::opcode::binary : websocketpp::frame::opcode::text);
      if (!error && f.binary && f.droppable) {
        ++c.sent;
        ++stats.messages_sent;
        stats.bytes_sent += f.bytes.size();
      }
      c.queued_bytes -= f.bytes.size();
      c.queue.pop_front();
      if (error) break;  // the connection is closing; on_close cleans up
    }
    if (c.queue.empty()) {
      c.flush_scheduled = false;
      return;
    }
    auto timer = std::make_shared<asio::steady_timer>(ws.get_io_service(), std::chrono::milliseconds(5));
    timer->async_wait([this, hdl, timer](const std::error_code&) { Flush(hdl); });
  }

  void OnOpen(Hdl hdl) {
    std::lock_guard<std::mutex> lock(mu);
    Client c;
    c.number = next_client++;
    std::error_code ec;
    if (auto con = ws.get_con_from_hdl(hdl, ec); !ec && con) c.remote = con->get_remote_endpoint();
    auto& client = clients.emplace(hdl, std::move(c)).first->second;
    ++stats.clients_connected;
    stats.clients_now = clients.size();
    SendText(hdl, client,
             {{"op", "serverInfo"},
              {"name", options.name},
              {"capabilities", nlohmann::json::array({"time"})},
              {"supportedEncodings", nlohmann::json::array()},
              {"metadata", nlohmann::json::object()},
              {"sessionId", std::to_string(std::chrono::system_clock::now().time_since_epoch().count())}});
    nlohmann::json adv{{"op", "advertise"}, {"channels", nlohmann::json::array()}};
    for (const auto& ch : channels) adv["channels"].push_back(ChannelJson(ch));
    SendText(hdl, client, adv);
    Log("client " + std::to_string(client.number) + " (" + client.remote + ") connected; " +
        std::to_string(channels.size()) + " channels advertised");
  }

  void OnClose(Hdl hdl) {
    std::lock_guard<std::mutex> lock(mu);
    auto it = clients.find(hdl);
    if (it == clients.end()) return;
    const Client& c = it->second;
    Log("client " + std::to_string(c.number) + " disconnected: " + std::to_string(c.sent) + " messages sent, " +
        std::to_string(c.dropped) + " dropped (slow reader)");
    clients.erase(it);
    stats.clients_now = clients.size();
  }

  // I/O thread only: whether every client's queue and websocketpp's send buffer are empty.
  bool Drained() {
    std::lock_guard<std::mutex> lock(mu);
    for (auto& [hdl, c] : clients) {
      if (!c.queue.empty()) return false;
      std::error_code ec;
      auto con = ws.get_con_from_hdl(hdl, ec);
      if (!ec && con && con->get_buffered_amount() > 0) return false;
    }
    return true;
  }

  void Reject(const Hdl& hdl, Client& c, const std::string& why) {
    ++stats.requests_rejected;
    Status(hdl, c, 2, why);
  }

  void OnMessage(Hdl hdl, WsServer::message_ptr msg) {
    std::lock_guard<std::mutex> lock(mu);
    auto it = clients.find(hdl);
    if (it == clients.end()) return;
    Client& c = it->second;
    if (msg->get_opcode() != websocketpp::frame::opcode::text) {
      Reject(hdl, c, "binary client messages are not supported (no clientPublish or services capability)");
      return;
    }
    const nlohmann::json j = nlohmann::json::parse(msg->get_payload(), nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      Reject(hdl, c, "expected a JSON object with a string field 'op'");
      return;
    }
    const std::string op = j["op"].get<std::string>();
    if (op == "subscribe") {
      if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
        Reject(hdl, c, "subscribe: expected an array 'subscriptions'");
        return;
      }
      for (const auto& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s["id"].is_number_unsigned() || !s.contains("channelId") ||
            !s["channelId"].is_number_unsigned()) {
          Reject(hdl, c, "subscribe: each subscription needs unsigned integers 'id' and 'channelId'");
          continue;
        }
        const std::uint64_t id = s["id"].get<std::uint64_t>();
        const std::uint64_t channel = s["channelId"].get<std::uint64_t>();
        if (id > 0xFFFFFFFFu) {
          Reject(hdl, c, "subscribe: id " + std::to_string(id) + " does not fit in 32 bits");
        } else if (channel >= channels.size()) {
          Reject(hdl, c, "subscribe: unknown channel " + std::to_string(channel));
        } else if (c.subscriptions.count(static_cast<std::uint32_t>(id)) > 0) {
          Reject(hdl, c, "subscribe: subscription id " + std::to_string(id) + " is already in use");
        } else if (c.by_channel.count(static_cast<std::uint16_t>(channel)) > 0) {
          Reject(hdl, c, "subscribe: channel " + std::to_string(channel) + " is already subscribed");
        } else {
          c.subscriptions[static_cast<std::uint32_t>(id)] = static_cast<std::uint16_t>(channel);
          c.by_channel[static_cast<std::uint16_t>(channel)] = static_cast<std::uint32_t>(id);
          any_subscription = true;
          subscribed_cv.notify_all();
        }
      }
    } else if (op == "unsubscribe") {
      if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
        Reject(hdl, c, "unsubscribe: expected an array 'subscriptionIds'");
        return;
      }
      for (const auto& s : j["subscriptionIds"]) {
        if (!s.is_number_unsigned() || c.subscriptions.count(s.get<std::uint32_t>()) == 0) {
          Reject(hdl, c, "unsubscribe: unknown subscription " + s.dump());
          continue;
        }
        const std::uint32_t id = s.get<std::uint32_t>();
        c.by_channel.erase(c.subscriptions[id]);
        c.subscriptions.erase(id);
      }
    } else {
      Reject(hdl, c, "unsupported op '" + op + "' (this server supports subscribe and unsubscribe)");
    }
  }

  // Only clients speaking the Foxglove subprotocol are accepted.
  bool Validate(Hdl hdl) {
    std::error_code ec;
    auto con = ws.get_con_from_hdl(hdl, ec);
    if (ec || !con) return false;
    for (const auto& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol, ec);
        return !ec;
      }
    }
    con->set_status(websocketpp::http::status_code::bad_request);
    con->set_body(std::string("this is a Foxglove WebSocket server: connect with subprotocol ") + kSubprotocol + "\n");
    return false;
  }
};

bool IsValid(const ServerOptions& o, std::string* why) {
  if (o.port < 0 || o.port > 65535) {
    *why = "port: must be in [0, 65535] (got " + std::to_string(o.port) + ")";
    return false;
  }
  std::error_code ec;
  (void)asio::ip::make_address(o.address, ec);
  if (ec) {
    *why = "address: '" + o.address + "' is not an IPv4 or IPv6 address";
    return false;
  }
  if (o.max_queued_messages == 0 || o.max_queued_bytes == 0) {
    *why = "max_queued_messages and max_queued_bytes must be > 0";
    return false;
  }
  if (!(o.flush_timeout_s >= 0.0 && o.flush_timeout_s <= 3600.0)) {
    *why = "flush_timeout_s: must be in [0, 3600]";
    return false;
  }
  return true;
}

namespace {
core::Error Fail(ErrorCode c, std::string message) {
  return core::MakeError("live", "", static_cast<std::int32_t>(c), std::move(message));
}
}  // namespace

FoxgloveServer::FoxgloveServer() : impl_(std::make_unique<Impl>()) {}

FoxgloveServer::~FoxgloveServer() {
  if (impl_->running) (void)Close();
}

core::Status FoxgloveServer::Start(const ServerOptions& options) {
  Impl& m = *impl_;
  if (m.running) return Fail(ErrorCode::kUsage, "the server is already running");
  if (std::string why; !IsValid(options, &why)) return Fail(ErrorCode::kInvalidOptions, why);
  m.options = options;
  m.ws.clear_access_channels(websocketpp::log::alevel::all);
  m.ws.clear_error_channels(websocketpp::log::elevel::all);
  std::error_code ec;
  m.ws.init_asio(ec);
  if (!ec) m.ws.set_reuse_addr(true);  // a restarted run may rebind while old sockets sit in TIME_WAIT
  m.ws.set_validate_handler([&m](Hdl h) { return m.Validate(h); });
  m.ws.set_open_handler([&m](Hdl h) { m.OnOpen(h); });
  m.ws.set_close_handler([&m](Hdl h) { m.OnClose(h); });
  m.ws.set_fail_handler([](Hdl) {});
  m.ws.set_message_handler([&m](Hdl h, WsServer::message_ptr msg) { m.OnMessage(h, msg); });
  const std::string where = options.address + ":" + std::to_string(options.port);
  if (!ec) {
    const asio::ip::tcp::endpoint ep(asio::ip::make_address(options.address),
                                     static_cast<unsigned short>(options.port));
    m.ws.listen(ep, ec);
  }
  if (!ec) m.ws.start_accept(ec);
  if (ec) return Fail(ErrorCode::kCannotListen, where + ": " + ec.message());
  const auto local = m.ws.get_local_endpoint(ec);
  if (ec) return Fail(ErrorCode::kCannotListen, where + ": " + ec.message());
  m.port = local.port();
  m.running = true;
  m.io = std::thread([&m] {
    try {
      m.ws.run();
    } catch (const std::exception& e) {  // asio reports some failures by throwing; keep them in the log
      m.Log(std::string("I/O thread stopped: ") + e.what());
    }
  });
  return core::Status::Ok();
}

int FoxgloveServer::port() const { return impl_->port; }

std::string FoxgloveServer::url() const {
  const std::string& a = impl_->options.address;
  const bool v6 = a.find(':') != std::string::npos;
  return "ws://" + (v6 ? "[" + a + "]" : a) + ":" + std::to_string(impl_->port);
}

bool FoxgloveServer::WaitForSubscriber(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(impl_->mu);
  return impl_->subscribed_cv.wait_for(lock, timeout, [this] { return impl_->any_subscription; });
}

ServerStats FoxgloveServer::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->stats;
}

core::Result<std::uint16_t> FoxgloveServer::AddSchema(std::string_view name, std::string_view encoding,
                                                      std::string_view data) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  if (impl_->schemas.size() >= 0xFFFE) return Fail(ErrorCode::kUsage, "too many schemas");
  impl_->schemas.push_back({std::string(name), std::string(encoding), std::string(data)});
  return static_cast<std::uint16_t>(impl_->schemas.size());
}

core::Result<std::uint16_t> FoxgloveServer::AddChannel(std::string_view topic, std::string_view message_encoding,
                                                       std::uint16_t schema_id,
                                                       const std::map<std::string, std::string>&) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mu);
  if (schema_id > m.schemas.size()) {
    return Fail(ErrorCode::kUsage,
                "channel '" + std::string(topic) + "': unknown schema id " + std::to_string(schema_id));
  }
  if (m.channels.size() >= recording::kInvalidChannel) return Fail(ErrorCode::kUsage, "too many channels");
  ChannelInfo c;
  c.id = static_cast<std::uint16_t>(m.channels.size());
  c.topic = std::string(topic);
  c.encoding = std::string(message_encoding);
  if (schema_id > 0) {
    const auto& s = m.schemas[schema_id - 1];
    c.schema_name = s.name;
    c.schema_encoding = s.encoding;
    // The protocol's schema is a string: binary schemas (a Protobuf FileDescriptorSet) go base64.
    c.schema_base64 =
        s.encoding == "protobuf" || s.encoding == "flatbuffer"
            ? websocketpp::base64_encode(reinterpret_cast<const unsigned char*>(s.data.data()), s.data.size())
            : s.data;
  }
  m.channels.push_back(c);
  const nlohmann::json adv{{"op", "advertise"}, {"channels", nlohmann::json::array({Impl::ChannelJson(c)})}};
  for (auto& [hdl, client] : m.clients) m.SendText(hdl, client, adv);
  return c.id;
}

core::Status FoxgloveServer::Write(std::uint16_t channel_id, std::uint64_t log_time_ns,
                                   std::uint64_t /*publish_time_ns*/, std::string_view data) {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mu);
  if (!m.running) return Fail(ErrorCode::kNotRunning, "the live server is not running");
  if (channel_id >= m.channels.size()) {
    return Fail(ErrorCode::kUsage, "write on unknown channel " + std::to_string(channel_id));
  }
  ++m.stats.messages_in;
  const bool new_time = !m.time_sent || log_time_ns > m.last_time_ns;
  if (new_time) {
    m.time_sent = true;
    m.last_time_ns = log_time_ns;
  }
  for (auto& [hdl, c] : m.clients) {
    // Time frames share the client's bound (they are not counted as lost messages).
    if (new_time && c.queue.size() < m.options.max_queued_messages) {
      Frame t{true, false, {}};
      t.bytes.push_back(static_cast<char>(kOpTime));
      PutLe(&t.bytes, log_time_ns, 8);
      m.Enqueue(hdl, c, std::move(t));
    }
    auto sub = c.by_channel.find(channel_id);
    if (sub == c.by_channel.end()) continue;
    if (c.queue.size() >= m.options.max_queued_messages || c.queued_bytes + data.size() > m.options.max_queued_bytes) {
      if (c.dropped++ == 0) {
        m.Log("client " + std::to_string(c.number) + " reads too slowly: dropping messages (" +
              std::to_string(c.queue.size()) + " queued, " + std::to_string(c.queued_bytes) + " bytes)");
      }
      ++m.stats.messages_dropped;
      continue;
    }
    Frame f;
    f.bytes.reserve(13 + data.size());
    f.bytes.push_back(static_cast<char>(kOpMessageData));
    PutLe(&f.bytes, sub->second, 4);
    PutLe(&f.bytes, log_time_ns, 8);
    f.bytes.append(data.data(), data.size());
    m.Enqueue(hdl, c, std::move(f));
  }
  return core::Status::Ok();
}

core::Status FoxgloveServer::Close() {
  Impl& m = *impl_;
  if (!m.running) return Fail(ErrorCode::kNotRunning, "the live server is not running");
  // Let the clients have what is queued, then close them and let the I/O loop run out.
  core::Clock& clock = core::SteadyClock::Instance();
  const core::TimePoint deadline = clock.Now() + core::Seconds(m.options.flush_timeout_s);
  for (;;) {
    // Asked on the I/O thread: websocketpp changes a connection's buffered amount there (when a
    // write starts) without a lock we could take, so it cannot be read from this thread.
    auto answer = std::make_shared<std::promise<bool>>();
    std::future<bool> drained = answer->get_future();
    asio::post(m.ws.get_io_service(), [&m, answer] { answer->set_value(m.Drained()); });
    // A stopped I/O loop never answers: then the deadline ends the wait.
    const bool answered = drained.wait_until(deadline) == std::future_status::ready;
    if (!answered || drained.get() || clock.Now() >= deadline) break;
    clock.SleepFor(std::chrono::milliseconds(10));  // polling the I/O thread's progress
  }
  asio::post(m.ws.get_io_service(), [&m] {
    std::error_code ec;
    m.ws.stop_listening(ec);
    std::vector<Hdl> hdls;
    {
      std::lock_guard<std::mutex> lock(m.mu);
      for (auto& [hdl, c] : m.clients) hdls.push_back(hdl);
    }
    for (auto& h : hdls) m.ws.close(h, websocketpp::close::status::going_away, "run ended", ec);
  });
  // A client that does not answer the close handshake: stop the loop after a grace period.
  std::thread watchdog([&m] {
    std::unique_lock<std::mutex> lock(m.mu);
    if (!m.subscribed_cv.wait_for(lock, std::chrono::seconds(2), [&m] { return !m.running; })) m.ws.stop();
  });
  m.io.join();
  {
    std::lock_guard<std::mutex> lock(m.mu);
    m.running = false;
  }
  m.subscribed_cv.notify_all();
  watchdog.join();
  const ServerStats s = stats();
  m.Log("served " + std::to_string(s.messages_sent) + " messages (" + std::to_string(s.bytes_sent) + " bytes) to " +
        std::to_string(s.clients_connected) + " clients, " + std::to_string(s.messages_dropped) +
        " dropped to slow clients");
  return core::Status::Ok();
}

}  // namespace swarmtrack::live
