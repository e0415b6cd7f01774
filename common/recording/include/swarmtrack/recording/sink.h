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

namespace swarmtrack::recording {

/// Channel id meaning "no channel" (AddChannel's error value).
inline constexpr std::uint16_t kInvalidChannel = 0xFFFF;

class MessageSink {
 public:
  virtual ~MessageSink() = default;
  /// Registers a schema (`encoding` e.g. "protobuf", `data` e.g. a binary FileDescriptorSet);
  /// returns its id (> 0), 0 on error with `why`.
  virtual std::uint16_t AddSchema(std::string_view name, std::string_view encoding, std::string_view data,
                                  std::string* why) = 0;
  /// Registers a channel (`schema_id` from AddSchema, or 0 for a schemaless one such as JSON);
  /// returns its id, kInvalidChannel on error with `why`.
  virtual std::uint16_t AddChannel(std::string_view topic, std::string_view message_encoding, std::uint16_t schema_id,
                                   const std::map<std::string, std::string>& metadata, std::string* why) = 0;
  /// One message on `channel_id`: log time (the time a viewer plays by) and publish time, ns.
  /// False with `why` if the sink failed (it is then unusable).
  virtual bool Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                     std::string_view data, std::string* why) = 0;
  /// Ends the stream (an MCAP file gets its summary; a live server its last frames flushed).
  virtual bool Close(std::string* why) = 0;
};

/// Fans every call out to several sinks (not owned), mapping its own ids to each sink's.
class TeeSink final : public MessageSink {
 public:
  explicit TeeSink(std::vector<MessageSink*> sinks) : sinks_(std::move(sinks)) {}
  std::uint16_t AddSchema(std::string_view name, std::string_view encoding, std::string_view data,
                          std::string* why) override;
  std::uint16_t AddChannel(std::string_view topic, std::string_view message_encoding, std::uint16_t schema_id,
                           const std::map<std::string, std::string>& metadata, std::string* why) override;
  bool Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, std::string_view data,
             std::string* why) override;
  /// Closes every sink (all of them, even after one failed); the first error in `why`.
  bool Close(std::string* why) override;

 private:
  std::vector<MessageSink*> sinks_;
  std::vector<std::vector<std::uint16_t>> schema_ids_;   ///< [our id - 1][sink]
  std::vector<std::vector<std::uint16_t>> channel_ids_;  ///< [our id][sink]
};

}  // namespace swarmtrack::recording
