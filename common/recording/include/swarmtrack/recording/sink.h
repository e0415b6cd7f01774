#pragma once
/// Where a recording's messages go: the recording side (RunRecorder) registers schemas and
/// channels and then produces (channel, time, bytes); a sink writes them to an MCAP file
/// (McapWriter), serves them live (live::FoxgloveServer, the Foxglove WebSocket protocol) or both
/// (TeeSink). Both ends see the same calls, so a live view advertises exactly the channels and
/// schemas the file has.

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "swarmtrack/core/result.h"
#include "swarmtrack/recording/error.h"

namespace swarmtrack::recording {

/// Channel id meaning "no channel" (a channel not added).
inline constexpr std::uint16_t kInvalidChannel = 0xFFFF;

/// Every call reports failure as a core::Error of the sink's own library (source "recording" for a
/// file, "live" for a live server); after one the sink is unusable.
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  /// Registers a schema (`encoding` e.g. "protobuf", `data` e.g. a binary FileDescriptorSet):
  /// its id (> 0).
  virtual core::Result<std::uint16_t> AddSchema(std::string_view name, std::string_view encoding,
                                                std::string_view data) = 0;
  /// Registers a channel (`schema_id` from AddSchema, or 0 for a schemaless one such as JSON): its id.
  virtual core::Result<std::uint16_t> AddChannel(std::string_view topic, std::string_view message_encoding,
                                                 std::uint16_t schema_id,
                                                 const std::map<std::string, std::string>& metadata) = 0;
  /// One message on `channel_id`: log time (the time a viewer plays by) and publish time, ns.
  virtual core::Status Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                             std::string_view data) = 0;
  /// Ends the stream (an MCAP file gets its summary; a live server its last frames flushed).
  virtual core::Status Close() = 0;
};

/// Fans every call out to several sinks (not owned), mapping its own ids to each sink's.
class TeeSink final : public MessageSink {
 public:
  explicit TeeSink(std::vector<MessageSink*> sinks) : sinks_(std::move(sinks)) {}
  core::Result<std::uint16_t> AddSchema(std::string_view name, std::string_view encoding,
                                        std::string_view data) override;
  core::Result<std::uint16_t> AddChannel(std::string_view topic, std::string_view message_encoding,
                                         std::uint16_t schema_id,
                                         const std::map<std::string, std::string>& metadata) override;
  core::Status Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                     std::string_view data) override;
  /// Closes every sink (all of them, even after one failed); the first error.
  core::Status Close() override;

 private:
  std::vector<MessageSink*> sinks_;
  std::vector<std::vector<std::uint16_t>> schema_ids_;   ///< [our id - 1][sink]
  std::vector<std::vector<std::uint16_t>> channel_ids_;  ///< [our id][sink]
};

}  // namespace swarmtrack::recording
