#pragma once
/// A live view of a run: a Foxglove WebSocket protocol server (subprotocol
/// `foxglove.websocket.v1`, https://github.com/foxglove/ws-protocol/blob/main/docs/spec.md) that
/// is a recording::MessageSink, so it serves exactly the channels and schemas a recording has,
/// from the same calls (RunRecorder -> sink).
///
/// What a client gets: `serverInfo` on connection, `advertise` with every channel so far (and one
/// more `advertise` for each channel added later), `messageData` frames (opcode 0x01, uint32 LE
/// subscription id, uint64 LE log time ns, payload) for the channels it subscribed to, and `time`
/// frames (opcode 0x02, uint64 LE ns) with the recording's log time as it advances, so Foxglove's
/// clock follows the simulation. Malformed or unknown requests are answered with a `status` error
/// naming what is wrong; the connection stays open.
///
/// Threading: one I/O thread (websocketpp on standalone asio) owns the sockets; the MessageSink
/// calls come from the producer's thread and only queue frames. Each client has a bounded queue
/// (messages and bytes): a client that reads too slowly loses messages (counted, one log line at
/// the first loss and a count when it leaves) and never blocks the producer.
///
/// Implementation note: websocketpp 0.8.2 (Debian 12) does not compile as C++20 (template-ids on
/// constructors), so the server's source is built as C++17 behind this C++17-clean interface.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "swarmtrack/core/result.h"
#include "swarmtrack/recording/sink.h"

namespace swarmtrack::live {

/// Codes of the live server's errors (core::Error source "live").
enum class ErrorCode : std::int32_t {
  kOk = 0,              ///< no error
  kInvalidOptions = 1,  ///< ServerOptions out of range (port, address, queue bounds, flush timeout)
  kCannotListen = 2,    ///< the address cannot be bound or listened on (in use, no permission)
  kNotRunning = 3,      ///< a call before Start() or after Close()
  kUsage = 4,           ///< already running, an unknown schema or channel id, too many of them
};

struct ServerOptions {
  /// Address to bind: loopback by default (the protocol has no authentication); "0.0.0.0" serves
  /// every interface.
  std::string address = "127.0.0.1";
  /// TCP port, 0..65535; 0 = a free port chosen by the kernel (see FoxgloveServer::port()).
  int port = 8765;
  std::string name = "swarmtrack";  ///< serverInfo.name
  /// Per client: frames waiting for the socket beyond which new messages are dropped.
  std::size_t max_queued_messages = 4096;
  /// Per client: bytes in that queue beyond which messages are dropped (websocketpp's own socket
  /// buffer, up to 1 MiB more, comes on top).
  std::size_t max_queued_bytes = 32u << 20;
  /// Close(): how long to keep sending what is queued before closing the connections, s.
  double flush_timeout_s = 3.0;
  /// Where log lines go (connections, drops); default: standard error.
  std::function<void(const std::string&)> log;
};

/// ServerOptions::IsValid-style check: false with `why` naming the field.
bool IsValid(const ServerOptions& options, std::string* why);

struct ServerStats {
  std::uint64_t clients_connected = 0;  ///< since Start()
  std::uint64_t clients_now = 0;
  std::uint64_t messages_in = 0;        ///< Write() calls
  std::uint64_t messages_sent = 0;      ///< messageData frames handed to the sockets
  std::uint64_t bytes_sent = 0;         ///< their bytes
  std::uint64_t messages_dropped = 0;   ///< to slow clients
  std::uint64_t requests_rejected = 0;  ///< malformed / unknown client requests
};

class FoxgloveServer final : public recording::MessageSink {
 public:
  FoxgloveServer();
  ~FoxgloveServer() override;  ///< Close()s if still running
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// Binds, listens and starts the I/O thread. An error: bad options (kInvalidOptions), the port in
  /// use ("127.0.0.1:8765: address already in use") or no permission (kCannotListen).
  core::Status Start(const ServerOptions& options);
  /// The port listened on (the kernel's choice with port 0); 0 before Start().
  int port() const;
  /// "ws://ADDRESS:PORT".
  std::string url() const;
  /// Blocks until some client has subscribed to a channel, or `timeout` passed (false).
  bool WaitForSubscriber(std::chrono::milliseconds timeout);
  ServerStats stats() const;

  core::Result<std::uint16_t> AddSchema(std::string_view name, std::string_view encoding,
                                        std::string_view data) override;
  core::Result<std::uint16_t> AddChannel(std::string_view topic, std::string_view message_encoding,
                                         std::uint16_t schema_id,
                                         const std::map<std::string, std::string>& metadata) override;
  /// Queues the message for every client subscribed to `channel_id`. An error only for an unknown
  /// channel or a server that is not running; a slow client's loss is counted, not an error.
  core::Status Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                     std::string_view data) override;
  /// Sends what is queued (up to ServerOptions::flush_timeout_s), closes every connection (going
  /// away), stops listening and joins the I/O thread. Logs a summary line.
  core::Status Close() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swarmtrack::live
