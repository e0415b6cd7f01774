#pragma once
/// MCAP files (https://mcap.dev/spec, format version 0), written from the public specification: a
/// writer that produces chunked, compressed (zstd or lz4), CRC-checked files with a summary section
/// (schemas, channels, chunk indexes, statistics, summary offsets) so a viewer such as Foxglove can
/// seek, and a reader that validates every CRC and reads a file cut by a crash up to its last
/// complete chunk. No DDS, no Protobuf: messages are opaque bytes with a schema of any encoding.
///
/// Layout the writer produces:
///   magic, Header, { Schema | Channel | Chunk, MessageIndex... }*, DataEnd,
///   Schema*, Channel*, ChunkIndex*, Statistics, SummaryOffset*, Footer, magic
/// Schemas and channels are written to the data section (outside chunks) before the first chunk
/// that uses them, and each chunk is flushed to the kernel as soon as it is closed, so a process
/// killed at any point leaves a file whose complete chunks can all be read.

#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "swarmtrack/recording/sink.h"

namespace swarmtrack::recording {

/// Chunk compression; the names on disk are "", "zstd" and "lz4" (LZ4 frame format).
enum class Compression { kNone, kZstd, kLz4 };

/// "none" | "zstd" | "lz4" -> Compression; false for anything else.
bool ParseCompression(std::string_view name, Compression* out);

/// IEEE 802.3 CRC-32 (the one MCAP uses), continuing from `crc` (0 to start).
std::uint32_t Crc32(std::uint32_t crc, const void* data, std::size_t size);

struct Schema {
  std::uint16_t id = 0;  ///< > 0 (0 means "no schema" in a channel)
  std::string name;      ///< e.g. "foxglove.SceneUpdate" (Protobuf: fully qualified message name)
  std::string encoding;  ///< e.g. "protobuf"
  std::string data;      ///< e.g. a binary FileDescriptorSet
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  ///< 0: schemaless
  std::string topic;
  std::string message_encoding;  ///< e.g. "protobuf"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;         ///< per channel, as the writer numbered it
  std::uint64_t log_time_ns = 0;      ///< when it was recorded, ns (the time a viewer plays by)
  std::uint64_t publish_time_ns = 0;  ///< when it was published (e.g. the DDS source timestamp), ns
  std::string data;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  /// A chunk is closed (compressed, written, flushed) once its uncompressed records reach this
  /// many bytes; also the most a crash can lose. Bytes, > 0.
  std::uint64_t chunk_size_bytes = 1u << 20;
  int zstd_level = 3;   ///< 1..19; 3 is zstd's default (fast, ~3-4x on our messages)
  std::string profile;  ///< Header.profile ("" = none)
  std::string library = "swarmtrack";
};

/// Writes one MCAP file. Not thread-safe. Every method returns an error (ErrorCode::kIo, or kUsage:
/// unknown channel, writer not open) naming the file; after an I/O error the writer is unusable.
class McapWriter final : public MessageSink {
 public:
  McapWriter() = default;
  ~McapWriter() override;  ///< Close()s if still open (errors then are lost: call Close() yourself)
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  core::Status Open(const std::string& path, const WriterOptions& options);
  bool is_open() const { return file_ != nullptr; }

  /// Registers a schema and writes its record: its id (1, 2, ...).
  core::Result<std::uint16_t> AddSchema(std::string_view name, std::string_view encoding,
                                        std::string_view data) override;
  /// Registers a channel (schema_id from AddSchema, or 0) and writes its record: its id (0, 1, ...).
  core::Result<std::uint16_t> AddChannel(std::string_view topic, std::string_view message_encoding,
                                         std::uint16_t schema_id,
                                         const std::map<std::string, std::string>& metadata) override;
  /// Appends a message to the open chunk (sequence numbered per channel from 1).
  core::Status Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                     std::string_view data) override;
  /// Same with the caller's sequence number (e.g. the DDS writer's).
  core::Status WriteWithSequence(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                                 std::uint64_t publish_time_ns, std::string_view data);
  /// Closes the open chunk now and flushes it to the kernel (it survives a crash from here on).
  core::Status Flush();
  /// Writes the last chunk, DataEnd, the summary and the footer, and closes the file.
  core::Status Close() override;

  const Statistics& statistics() const { return stats_; }
  std::uint64_t bytes_written() const { return offset_; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time = 0, end_time = 0, offset = 0, length = 0;
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
    std::uint64_t message_index_length = 0, compressed_size = 0, uncompressed_size = 0;
  };
  // The file-level steps keep a reason string; the public methods make it an Error.
  bool WriteBytes(const void* data, std::size_t size, std::string* why);
  bool WriteRecord(std::uint8_t opcode, const std::string& body, std::string* why);
  bool CloseChunk(std::string* why);
  bool WriteSummaryAndClose(std::string* why);
  bool Fail(std::string* why, const std::string& message);

  std::FILE* file_ = nullptr;
  std::string path_;
  WriterOptions options_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  bool crc_data_ = true;  ///< false once the data section is over
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::uint32_t> next_sequence_;
  std::string chunk_;  ///< uncompressed records of the open chunk
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  ///< (time, offset)
  std::vector<ChunkIndexEntry> chunk_indexes_;
  Statistics stats_;
};

/// What McapReader::Open found.
struct ReadInfo {
  bool complete = false;  ///< footer, summary and data-end present and their CRCs valid
  bool has_summary = false;
  std::string incomplete_reason;  ///< why not complete (e.g. cut at byte N inside a chunk)
  std::string profile, library;
  std::uint64_t chunks_read = 0;
  std::uint64_t file_size = 0;
  std::uint64_t data_end_offset = 0;  ///< bytes of the file that were readable records
};

/// Reads a whole MCAP file into memory and indexes it. A complete file is checked end to end: the
/// data-section CRC, the summary CRC, every chunk CRC, every chunk index and message index against
/// the chunk it points at, and the statistics against the messages found. A file without footer
/// (a crash) is read up to its last complete record, and ReadInfo says where it stopped.
/// Corruption (a CRC mismatch, a record running past its parent, an unknown compression, a
/// message of an unknown channel) is an error (ErrorCode::kCorrupt) naming the record and its byte
/// offset; a file that cannot be read is ErrorCode::kIo.
class McapReader {
 public:
  core::Status Open(const std::string& path);
  /// Same from bytes in memory (`name` appears in error messages).
  core::Status OpenBytes(std::string bytes, const std::string& name);

  const ReadInfo& info() const { return info_; }
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  /// The statistics record (complete files) or counts of what was read (cut files).
  const Statistics& statistics() const { return stats_; }
  /// Every message in file order (which is log-time order for our writer).
  const std::vector<Message>& messages() const { return messages_; }
  /// Channel id of `topic`; none when the file has no such channel.
  std::optional<std::uint16_t> ChannelId(std::string_view topic) const;

 private:
  bool Parse(std::string* why);
  bool ParseDataRecords(std::string_view records, std::uint64_t base, bool in_chunk, std::string* why);
  bool VerifySummary(std::string* why);

  std::string name_;
  std::string bytes_;
  ReadInfo info_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  Statistics stats_;
  std::vector<Message> messages_;
  std::vector<bool> in_chunk_;
  /// file offset of each chunk read -> (index of its first message, its decompressed records)
  std::map<std::uint64_t, std::pair<std::size_t, std::string>> chunks_;
};

}  // namespace swarmtrack::recording
