#include "swarmtrack/recording/sink.h"

namespace swarmtrack::recording {

std::uint16_t TeeSink::AddSchema(std::string_view name, std::string_view encoding, std::string_view data,
                                 std::string* why) {
  std::vector<std::uint16_t> ids;
  for (MessageSink* s : sinks_) {
    const std::uint16_t id = s->AddSchema(name, encoding, data, why);
    if (id == 0) return 0;
    ids.push_back(id);
  }
  schema_ids_.push_back(std::move(ids));
  return static_cast<std::uint16_t>(schema_ids_.size());
}

std::uint16_t TeeSink::AddChannel(std::string_view topic, std::string_view message_encoding, std::uint16_t schema_id,
                                  const std::map<std::string, std::string>& metadata, std::string* why) {
  if (schema_id > schema_ids_.size()) {
    *why = "channel '" + std::string(topic) + "': unknown schema id " + std::to_string(schema_id);
    return kInvalidChannel;
  }
  if (channel_ids_.size() >= kInvalidChannel) {
    *why = "too many channels";
    return kInvalidChannel;
  }
  std::vector<std::uint16_t> ids;
  for (std::size_t i = 0; i < sinks_.size(); ++i) {
    const std::uint16_t s = schema_id == 0 ? 0 : schema_ids_[schema_id - 1][i];
    const std::uint16_t id = sinks_[i]->AddChannel(topic, message_encoding, s, metadata, why);
    if (id == kInvalidChannel) return kInvalidChannel;
    ids.push_back(id);
  }
  channel_ids_.push_back(std::move(ids));
  return static_cast<std::uint16_t>(channel_ids_.size() - 1);
}

bool TeeSink::Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                    std::string_view data, std::string* why) {
  if (channel_id >= channel_ids_.size()) {
    *why = "write on unknown channel " + std::to_string(channel_id);
    return false;
  }
  for (std::size_t i = 0; i < sinks_.size(); ++i) {
    if (!sinks_[i]->Write(channel_ids_[channel_id][i], log_time_ns, publish_time_ns, data, why)) return false;
  }
  return true;
}

bool TeeSink::Close(std::string* why) {
  bool ok = true;
  for (MessageSink* s : sinks_) {
    std::string w;
    if (!s->Close(&w) && ok) {
      ok = false;
      *why = w;
    }
  }
  return ok;
}

}  // namespace swarmtrack::recording
