#include "swarmtrack/recording/sink.h"

namespace swarmtrack::recording {

core::Result<std::uint16_t> TeeSink::AddSchema(std::string_view name, std::string_view encoding,
                                               std::string_view data) {
  std::vector<std::uint16_t> ids;
  for (MessageSink* s : sinks_) {
    auto id = s->AddSchema(name, encoding, data);
    if (!id) return id;
    ids.push_back(*id);
  }
  schema_ids_.push_back(std::move(ids));
  return static_cast<std::uint16_t>(schema_ids_.size());
}

core::Result<std::uint16_t> TeeSink::AddChannel(std::string_view topic, std::string_view message_encoding,
                                                std::uint16_t schema_id,
                                                const std::map<std::string, std::string>& metadata) {
  if (schema_id > schema_ids_.size()) {
    return MakeError(ErrorCode::kUsage,
                     "channel '" + std::string(topic) + "': unknown schema id " + std::to_string(schema_id));
  }
  if (channel_ids_.size() >= kInvalidChannel) return MakeError(ErrorCode::kUsage, "too many channels");
  std::vector<std::uint16_t> ids;
  for (std::size_t i = 0; i < sinks_.size(); ++i) {
    const std::uint16_t s = schema_id == 0 ? 0 : schema_ids_[schema_id - 1][i];
    auto id = sinks_[i]->AddChannel(topic, message_encoding, s, metadata);
    if (!id) return id;
    ids.push_back(*id);
  }
  channel_ids_.push_back(std::move(ids));
  return static_cast<std::uint16_t>(channel_ids_.size() - 1);
}

core::Status TeeSink::Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                            std::string_view data) {
  if (channel_id >= channel_ids_.size()) {
    return MakeError(ErrorCode::kUsage, "write on unknown channel " + std::to_string(channel_id));
  }
  for (std::size_t i = 0; i < sinks_.size(); ++i) {
    if (core::Status s = sinks_[i]->Write(channel_ids_[channel_id][i], log_time_ns, publish_time_ns, data); !s.ok())
      return s;
  }
  return core::Status::Ok();
}

core::Status TeeSink::Close() {
  core::Status first;
  for (MessageSink* s : sinks_) {
    core::Status closed = s->Close();
    if (!closed.ok() && first.ok()) first = std::move(closed);
  }
  return first;
}

}  // namespace swarmtrack::recording
