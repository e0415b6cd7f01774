#include "swarmtrack/recording/mcap.h"

#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <cstring>
#include <fstream>
#include <sstream>

namespace swarmtrack::recording {
namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr std::size_t kRecordHeader = 9;  // opcode u8 + length u64

// ---- little-endian encoding ---------------------------------------------------------------------
void PutU8(std::string* s, std::uint8_t v) { s->push_back(static_cast<char>(v)); }
template <typename T>
void PutLe(std::string* s, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) s->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void PutU16(std::string* s, std::uint16_t v) { PutLe<std::uint16_t>(s, v); }
void PutU32(std::string* s, std::uint32_t v) { PutLe<std::uint32_t>(s, v); }
void PutU64(std::string* s, std::uint64_t v) { PutLe<std::uint64_t>(s, v); }
void PutString(std::string* s, std::string_view v) {
  PutU32(s, static_cast<std::uint32_t>(v.size()));
  s->append(v);
}

// ---- bounded decoding ---------------------------------------------------------------------------
class Cursor {
 public:
  explicit Cursor(std::string_view data) : data_(data) {}
  bool ok() const { return ok_; }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }
  template <typename T>
  T Le() {
    if (remaining() < sizeof(T)) {
      ok_ = false;
      pos_ = data_.size();
      return 0;
    }
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      v = static_cast<T>(v | (static_cast<T>(static_cast<std::uint8_t>(data_[pos_ + i])) << (8 * i)));
    }
    pos_ += sizeof(T);
    return v;
  }
  std::uint8_t U8() { return Le<std::uint8_t>(); }
  std::uint16_t U16() { return Le<std::uint16_t>(); }
  std::uint32_t U32() { return Le<std::uint32_t>(); }
  std::uint64_t U64() { return Le<std::uint64_t>(); }
  std::string_view Bytes(std::uint64_t n) {
    if (remaining() < n) {
      ok_ = false;
      pos_ = data_.size();
      return {};
    }
    std::string_view v = data_.substr(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return v;
  }
  std::string String() { return std::string(Bytes(U32())); }

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

/// Schema and Channel record bodies: the same bytes in the data section and in the summary.
std::string SchemaBody(const Schema& s) {
  std::string body;
  PutU16(&body, s.id);
  PutString(&body, s.name);
  PutString(&body, s.encoding);
  PutString(&body, s.data);
  return body;
}
std::string ChannelBody(const Channel& c) {
  std::string body;
  PutU16(&body, c.id);
  PutU16(&body, c.schema_id);
  PutString(&body, c.topic);
  PutString(&body, c.message_encoding);
  std::string map;
  for (const auto& [k, v] : c.metadata) {
    PutString(&map, k);
    PutString(&map, v);
  }
  PutString(&body, map);
  return body;
}

std::string Hex(std::uint64_t v) {
  std::ostringstream o;
  o << "0x" << std::hex << v;
  return o.str();
}

const char* CompressionName(Compression c) {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

bool Compress(Compression c, int level, const std::string& in, std::string* out, std::string* why) {
  if (c == Compression::kNone) {
    *out = in;
    return true;
  }
  if (c == Compression::kZstd) {
    out->resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out->data(), out->size(), in.data(), in.size(), level);
    if (ZSTD_isError(n)) {
      *why = std::string("zstd compression failed: ") + ZSTD_getErrorName(n);
      return false;
    }
    out->resize(n);
    return true;
  }
  LZ4F_preferences_t prefs;
  std::memset(&prefs, 0, sizeof(prefs));
  prefs.frameInfo.contentSize = in.size();
  out->resize(LZ4F_compressFrameBound(in.size(), &prefs));
  const std::size_t n = LZ4F_compressFrame(out->data(), out->size(), in.data(), in.size(), &prefs);
  if (LZ4F_isError(n)) {
    *why = std::string("lz4 compression failed: ") + LZ4F_getErrorName(n);
    return false;
  }
  out->resize(n);
  return true;
}

bool Decompress(std::string_view compression, std::string_view in, std::uint64_t size, std::string* out,
                std::string* why) {
  if (compression.empty()) {
    *out = std::string(in);
    return true;
  }
  if (size > (std::uint64_t{1} << 34)) {
    *why = "uncompressed size " + std::to_string(size) + " is implausible";
    return false;
  }
  out->resize(static_cast<std::size_t>(size));
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out->data(), out->size(), in.data(), in.size());
    if (ZSTD_isError(n)) {
      *why = std::string("zstd: ") + ZSTD_getErrorName(n);
      return false;
    }
    if (n != size) {
      *why = "zstd: " + std::to_string(n) + " bytes decompressed, chunk says " + std::to_string(size);
      return false;
    }
    return true;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
      *why = "lz4: cannot create a decompression context";
      return false;
    }
    std::size_t produced = 0, consumed = 0;
    bool ok = true;
    while (consumed < in.size()) {
      std::size_t dst = out->size() - produced;
      std::size_t src = in.size() - consumed;
      const std::size_t r = LZ4F_decompress(ctx, out->data() + produced, &dst, in.data() + consumed, &src, nullptr);
      if (LZ4F_isError(r)) {
        *why = std::string("lz4: ") + LZ4F_getErrorName(r);
        ok = false;
        break;
      }
      produced += dst;
      consumed += src;
      if (r == 0) break;
      if (dst == 0 && src == 0) {
        *why = "lz4: frame larger than the chunk's uncompressed size";
        ok = false;
        break;
      }
    }
    LZ4F_freeDecompressionContext(ctx);
    if (ok && produced != size) {
      *why = "lz4: " + std::to_string(produced) + " bytes decompressed, chunk says " + std::to_string(size);
      ok = false;
    }
    return ok;
  }
  *why = "unknown compression '" + std::string(compression) + "'";
  return false;
}

}  // namespace

bool ParseCompression(std::string_view name, Compression* out) {
  if (name == "none")
    *out = Compression::kNone;
  else if (name == "zstd")
    *out = Compression::kZstd;
  else if (name == "lz4")
    *out = Compression::kLz4;
  else
    return false;
  return true;
}

std::uint32_t Crc32(std::uint32_t crc, const void* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

// ==== writer ====================================================================================

namespace {
core::Error Io(std::string message) { return MakeError(ErrorCode::kIo, std::move(message)); }
core::Error Usage(std::string message) { return MakeError(ErrorCode::kUsage, std::move(message)); }
}  // namespace

McapWriter::~McapWriter() {
  if (file_ != nullptr) (void)Close();
}

bool McapWriter::Fail(std::string* why, const std::string& message) {
  *why = path_ + ": " + message;
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  return false;
}

core::Status McapWriter::Open(const std::string& path, const WriterOptions& options) {
  if (file_ != nullptr) return Usage(path + ": writer already open on " + path_);
  if (options.chunk_size_bytes == 0) return Usage("chunk size must be > 0");
  if (options.zstd_level < 1 || options.zstd_level > 19) {
    return Usage("zstd level must be in [1, 19] (got " + std::to_string(options.zstd_level) + ")");
  }
  path_ = path;
  options_ = options;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) return Io(path + ": cannot open for writing: " + std::strerror(errno));
  offset_ = 0;
  data_crc_ = 0;
  crc_data_ = true;
  schemas_.clear();
  channels_.clear();
  next_sequence_.clear();
  chunk_.clear();
  chunk_index_.clear();
  chunk_indexes_.clear();
  stats_ = Statistics{};
  std::string why;
  if (!WriteBytes(kMagic.data(), kMagic.size(), &why)) return Io(why);
  std::string body;
  PutString(&body, options_.profile);
  PutString(&body, options_.library);
  if (!WriteRecord(kHeader, body, &why)) return Io(why);
  return core::Status::Ok();
}

bool McapWriter::WriteBytes(const void* data, std::size_t size, std::string* why) {
  if (file_ == nullptr) {
    *why = path_ + ": writer is not open";
    return false;
  }
  if (size > 0 && std::fwrite(data, 1, size, file_) != size)
    return Fail(why, std::string("write failed: ") + std::strerror(errno));
  if (crc_data_) data_crc_ = Crc32(data_crc_, data, size);
  offset_ += size;
  return true;
}

bool McapWriter::WriteRecord(std::uint8_t opcode, const std::string& body, std::string* why) {
  std::string head;
  PutU8(&head, opcode);
  PutU64(&head, body.size());
  return WriteBytes(head.data(), head.size(), why) && WriteBytes(body.data(), body.size(), why);
}

core::Result<std::uint16_t> McapWriter::AddSchema(std::string_view name, std::string_view encoding,
                                                  std::string_view data) {
  if (file_ == nullptr) return Usage(path_ + ": writer is not open");
  if (schemas_.size() >= 0xFFFE) return Usage("too many schemas");
  Schema s;
  s.id = static_cast<std::uint16_t>(schemas_.size() + 1);
  s.name = name;
  s.encoding = encoding;
  s.data = data;
  if (std::string why; !WriteRecord(kSchema, SchemaBody(s), &why)) return Io(why);
  schemas_.push_back(std::move(s));
  stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  return schemas_.back().id;
}

core::Result<std::uint16_t> McapWriter::AddChannel(std::string_view topic, std::string_view message_encoding,
                                                   std::uint16_t schema_id,
                                                   const std::map<std::string, std::string>& metadata) {
  if (file_ == nullptr) return Usage(path_ + ": writer is not open");
  if (schema_id > schemas_.size()) {
    return Usage("channel '" + std::string(topic) + "': unknown schema id " + std::to_string(schema_id));
  }
  if (channels_.size() >= 0xFFFF) return Usage("too many channels");
  Channel c;
  c.id = static_cast<std::uint16_t>(channels_.size());
  c.schema_id = schema_id;
  c.topic = topic;
  c.message_encoding = message_encoding;
  c.metadata = metadata;
  if (std::string why; !WriteRecord(kChannel, ChannelBody(c), &why)) return Io(why);
  channels_.push_back(std::move(c));
  next_sequence_.push_back(1);
  stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
  return channels_.back().id;
}

core::Status McapWriter::Write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                               std::string_view data) {
  if (channel_id >= channels_.size()) return Usage(path_ + ": unknown channel id " + std::to_string(channel_id));
  return WriteWithSequence(channel_id, next_sequence_[channel_id], log_time_ns, publish_time_ns, data);
}

core::Status McapWriter::WriteWithSequence(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                                           std::uint64_t publish_time_ns, std::string_view data) {
  if (file_ == nullptr) return Usage(path_ + ": writer is not open");
  if (channel_id >= channels_.size()) return Usage(path_ + ": unknown channel id " + std::to_string(channel_id));
  next_sequence_[channel_id] = sequence + 1;
  if (chunk_.empty()) {
    chunk_start_time_ = log_time_ns;
    chunk_end_time_ = log_time_ns;
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time_ns);
  chunk_end_time_ = std::max(chunk_end_time_, log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  PutU8(&chunk_, kMessage);
  PutU64(&chunk_, 2 + 4 + 8 + 8 + data.size());
  PutU16(&chunk_, channel_id);
  PutU32(&chunk_, sequence);
  PutU64(&chunk_, log_time_ns);
  PutU64(&chunk_, publish_time_ns);
  chunk_.append(data);
  if (stats_.message_count == 0) {
    stats_.message_start_time_ns = log_time_ns;
    stats_.message_end_time_ns = log_time_ns;
  }
  stats_.message_start_time_ns = std::min(stats_.message_start_time_ns, log_time_ns);
  stats_.message_end_time_ns = std::max(stats_.message_end_time_ns, log_time_ns);
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size_bytes) {
    if (std::string why; !CloseChunk(&why)) return Io(why);
  }
  return core::Status::Ok();
}

bool McapWriter::CloseChunk(std::string* why) {
  if (chunk_.empty()) return true;
  std::string compressed;
  if (!Compress(options_.compression, options_.zstd_level, chunk_, &compressed, why)) return Fail(why, *why);
  ChunkIndexEntry entry;
  entry.start_time = chunk_start_time_;
  entry.end_time = chunk_end_time_;
  entry.offset = offset_;
  entry.compressed_size = compressed.size();
  entry.uncompressed_size = chunk_.size();
  std::string body;
  PutU64(&body, chunk_start_time_);
  PutU64(&body, chunk_end_time_);
  PutU64(&body, chunk_.size());
  PutU32(&body, Crc32(0, chunk_.data(), chunk_.size()));
  PutString(&body, CompressionName(options_.compression));
  PutU64(&body, compressed.size());
  body.append(compressed);
  if (!WriteRecord(kChunk, body, why)) return false;
  entry.length = offset_ - entry.offset;
  const std::uint64_t index_start = offset_;
  for (const auto& [channel, records] : chunk_index_) {
    std::string index;
    PutU16(&index, channel);
    PutU32(&index, static_cast<std::uint32_t>(records.size() * 16));
    for (const auto& [time, off] : records) {
      PutU64(&index, time);
      PutU64(&index, off);
    }
    entry.message_index_offsets[channel] = offset_;
    if (!WriteRecord(kMessageIndex, index, why)) return false;
  }
  entry.message_index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(entry));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  // To the kernel now: a process killed after this keeps the chunk (the page cache survives it).
  if (std::fflush(file_) != 0) return Fail(why, std::string("flush failed: ") + std::strerror(errno));
  return true;
}

core::Status McapWriter::Flush() {
  if (file_ == nullptr) return Usage(path_ + ": writer is not open");
  if (std::string why; !CloseChunk(&why)) return Io(why);
  return core::Status::Ok();
}

core::Status McapWriter::Close() {
  if (file_ == nullptr) return Usage(path_ + ": writer is not open");
  if (std::string why; !WriteSummaryAndClose(&why)) return Io(why);
  return core::Status::Ok();
}

bool McapWriter::WriteSummaryAndClose(std::string* why) {
  if (!CloseChunk(why)) return false;
  {
    std::string body;
    PutU32(&body, data_crc_);
    crc_data_ = false;
    if (!WriteRecord(kDataEnd, body, why)) return false;
  }
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0;
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  // Summary records go through the CRC by hand (the data CRC is closed).
  auto summary_record = [&](std::uint8_t opcode, const std::string& body) {
    std::string head;
    PutU8(&head, opcode);
    PutU64(&head, body.size());
    summary_crc = Crc32(summary_crc, head.data(), head.size());
    summary_crc = Crc32(summary_crc, body.data(), body.size());
    return WriteRecord(opcode, body, why);
  };
  auto group = [&](std::uint8_t opcode, const std::vector<std::string>& bodies) {
    if (bodies.empty()) return true;
    const std::uint64_t start = offset_;
    for (const auto& b : bodies) {
      if (!summary_record(opcode, b)) return false;
    }
    groups.push_back({opcode, start, offset_ - start});
    return true;
  };
  std::vector<std::string> bodies;
  for (const auto& s : schemas_) bodies.push_back(SchemaBody(s));
  if (!group(kSchema, bodies)) return false;
  bodies.clear();
  for (const auto& c : channels_) bodies.push_back(ChannelBody(c));
  if (!group(kChannel, bodies)) return false;
  bodies.clear();
  for (const auto& e : chunk_indexes_) {
    std::string body;
    PutU64(&body, e.start_time);
    PutU64(&body, e.end_time);
    PutU64(&body, e.offset);
    PutU64(&body, e.length);
    std::string map;
    for (const auto& [channel, off] : e.message_index_offsets) {
      PutU16(&map, channel);
      PutU64(&map, off);
    }
    PutString(&body, map);
    PutU64(&body, e.message_index_length);
    PutString(&body, CompressionName(options_.compression));
    PutU64(&body, e.compressed_size);
    PutU64(&body, e.uncompressed_size);
    bodies.push_back(std::move(body));
  }
  if (!group(kChunkIndex, bodies)) return false;
  bodies.clear();
  {
    std::string body;
    PutU64(&body, stats_.message_count);
    PutU16(&body, stats_.schema_count);
    PutU32(&body, stats_.channel_count);
    PutU32(&body, 0);  // attachments
    PutU32(&body, 0);  // metadata
    PutU32(&body, stats_.chunk_count);
    PutU64(&body, stats_.message_start_time_ns);
    PutU64(&body, stats_.message_end_time_ns);
    std::string map;
    for (const auto& [channel, count] : stats_.channel_message_counts) {
      PutU16(&map, channel);
      PutU64(&map, count);
    }
    PutString(&body, map);
    bodies.push_back(std::move(body));
  }
  if (!group(kStatistics, bodies)) return false;
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    std::string body;
    PutU8(&body, g.opcode);
    PutU64(&body, g.start);
    PutU64(&body, g.length);
    if (!summary_record(kSummaryOffset, body)) return false;
  }
  std::string footer;
  PutU8(&footer, kFooter);
  PutU64(&footer, 8 + 8 + 4);
  PutU64(&footer, summary_start);
  PutU64(&footer, summary_offset_start);
  summary_crc = Crc32(summary_crc, footer.data(), footer.size());
  PutU32(&footer, summary_crc);
  if (!WriteBytes(footer.data(), footer.size(), why)) return false;
  if (!WriteBytes(kMagic.data(), kMagic.size(), why)) return false;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) {
    *why = path_ + ": close failed: " + std::strerror(errno);
    return false;
  }
  return true;
}

// ==== reader ====================================================================================

core::Status McapReader::Open(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Io(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return OpenBytes(std::move(buffer).str(), path);
}

core::Status McapReader::OpenBytes(std::string bytes, const std::string& name) {
  name_ = name;
  bytes_ = std::move(bytes);
  info_ = ReadInfo{};
  schemas_.clear();
  channels_.clear();
  stats_ = Statistics{};
  messages_.clear();
  in_chunk_.clear();
  chunks_.clear();
  info_.file_size = bytes_.size();
  if (std::string why; !Parse(&why)) return MakeError(ErrorCode::kCorrupt, name_ + ": " + why);
  return core::Status::Ok();
}

std::optional<std::uint16_t> McapReader::ChannelId(std::string_view topic) const {
  for (const auto& [id, c] : channels_) {
    if (c.topic == topic) return id;
  }
  return std::nullopt;
}

bool McapReader::ParseDataRecords(std::string_view records, std::uint64_t base, bool in_chunk, std::string* why) {
  // Top level: `records` starts after the leading magic; `base` is its file offset. In a chunk:
  // `base` is the chunk's file offset (for messages only).
  Cursor c(records);
  while (c.remaining() > 0) {
    const std::size_t at = c.pos();
    const std::uint64_t where = base + at;
    if (c.remaining() < kRecordHeader) {
      if (in_chunk) {
        *why = "chunk at " + std::to_string(base) + ": record at chunk offset " + std::to_string(at) +
               " has a truncated header";
        return false;
      }
      info_.incomplete_reason = "file ends inside a record header at byte " + std::to_string(where);
      return true;
    }
    const std::uint8_t op = c.U8();
    const std::uint64_t length = c.U64();
    if (length > c.remaining()) {
      if (in_chunk) {
        *why = "chunk at " + std::to_string(base) + ": record (opcode " + Hex(op) + ") at chunk offset " +
               std::to_string(at) + " runs past the end of the chunk (" + std::to_string(length) + " bytes, " +
               std::to_string(c.remaining()) + " left)";
        return false;
      }
      info_.incomplete_reason = "file ends inside a record (opcode " + Hex(op) + ", " + std::to_string(length) +
                                " bytes) at byte " + std::to_string(where) + " of " + std::to_string(info_.file_size) +
                                ": cut while writing (a crash?); read up to the last complete chunk";
      return true;
    }
    Cursor body(c.Bytes(length));
    if (!in_chunk) info_.data_end_offset = base + c.pos();
    switch (op) {
      case kHeader: {
        if (in_chunk || at != 0) {
          *why = "unexpected Header record at byte " + std::to_string(where);
          return false;
        }
        info_.profile = body.String();
        info_.library = body.String();
        break;
      }
      case kSchema: {
        Schema s;
        s.id = body.U16();
        s.name = body.String();
        s.encoding = body.String();
        s.data = body.String();
        if (!body.ok() || s.id == 0) {
          *why = "malformed Schema record at byte " + std::to_string(where);
          return false;
        }
        schemas_[s.id] = std::move(s);
        break;
      }
      case kChannel: {
        Channel ch;
        ch.id = body.U16();
        ch.schema_id = body.U16();
        ch.topic = body.String();
        ch.message_encoding = body.String();
        Cursor map(body.Bytes(body.U32()));
        while (map.ok() && map.remaining() > 0) {
          std::string k = map.String();
          std::string v = map.String();
          ch.metadata[k] = v;
        }
        if (!body.ok() || !map.ok()) {
          *why = "malformed Channel record at byte " + std::to_string(where);
          return false;
        }
        if (ch.schema_id != 0 && schemas_.count(ch.schema_id) == 0) {
          *why = "channel '" + ch.topic + "' at byte " + std::to_string(where) + " refers to unknown schema " +
                 std::to_string(ch.schema_id);
          return false;
        }
        channels_[ch.id] = std::move(ch);
        break;
      }
      case kMessage: {
        Message m;
        m.channel_id = body.U16();
        m.sequence = body.U32();
        m.log_time_ns = body.U64();
        m.publish_time_ns = body.U64();
        m.data = std::string(body.Bytes(body.remaining()));
        if (!body.ok()) {
          *why = "malformed Message record at byte " + std::to_string(where);
          return false;
        }
        if (channels_.count(m.channel_id) == 0) {
          *why = "message at " +
                 (in_chunk ? "chunk offset " + std::to_string(at) + " of the chunk at byte " + std::to_string(base)
                           : "byte " + std::to_string(where)) +
                 " refers to unknown channel " + std::to_string(m.channel_id);
          return false;
        }
        messages_.push_back(std::move(m));
        in_chunk_.push_back(in_chunk);
        break;
      }
      case kChunk: {
        if (in_chunk) {
          *why = "chunk inside a chunk at byte " + std::to_string(where);
          return false;
        }
        const std::uint64_t start_time = body.U64();
        const std::uint64_t end_time = body.U64();
        const std::uint64_t uncompressed_size = body.U64();
        const std::uint32_t crc = body.U32();
        const std::string compression = body.String();
        const std::string_view compressed = body.Bytes(body.U64());
        if (!body.ok()) {
          *why = "malformed Chunk record at byte " + std::to_string(where);
          return false;
        }
        std::string plain;
        std::string err;
        if (!Decompress(compression, compressed, uncompressed_size, &plain, &err)) {
          *why = "chunk at byte " + std::to_string(where) + ": " + err;
          return false;
        }
        if (crc != 0) {
          const std::uint32_t actual = Crc32(0, plain.data(), plain.size());
          if (actual != crc) {
            *why = "chunk at byte " + std::to_string(where) + ": CRC mismatch (stored " + Hex(crc) + ", computed " +
                   Hex(actual) + "): the file is corrupt";
            return false;
          }
        }
        const std::size_t first = messages_.size();
        if (!ParseDataRecords(plain, where, true, why)) return false;
        for (std::size_t i = first; i < messages_.size(); ++i) {
          if (messages_[i].log_time_ns < start_time || messages_[i].log_time_ns > end_time) {
            *why = "chunk at byte " + std::to_string(where) + ": message time outside the chunk's [start, end]";
            return false;
          }
        }
        chunks_[where] = {first, std::move(plain)};
        ++info_.chunks_read;
        break;
      }
      case kMessageIndex:
        break;  // checked against the chunk index in VerifySummary
      case kDataEnd: {
        const std::uint32_t crc = body.U32();
        if (in_chunk) {
          *why = "DataEnd inside a chunk at byte " + std::to_string(where);
          return false;
        }
        if (crc != 0) {
          const std::uint32_t actual = Crc32(0, bytes_.data(), static_cast<std::size_t>(where));
          if (actual != crc) {
            *why = "data section CRC mismatch (stored " + Hex(crc) + ", computed " + Hex(actual) +
                   "): the file is corrupt";
            return false;
          }
        }
        info_.data_end_offset = where;
        // The caller goes on with the summary.
        return true;
      }
      default:
        if (op == kFooter) {
          *why = "Footer before DataEnd at byte " + std::to_string(where);
          return false;
        }
        break;  // other records (attachments, metadata, unknown opcodes) are skipped, as the spec says
    }
  }
  if (!in_chunk)
    info_.incomplete_reason = "file ends after byte " + std::to_string(base + c.pos()) + " without DataEnd";
  return true;
}

bool McapReader::Parse(std::string* why) {
  const std::string_view all(bytes_);
  if (all.size() < kMagic.size() || std::memcmp(all.data(), kMagic.data(), kMagic.size()) != 0) {
    *why = "not an MCAP file (no leading magic)";
    return false;
  }
  if (!ParseDataRecords(all.substr(kMagic.size()), kMagic.size(), false, why)) return false;
  if (!info_.incomplete_reason.empty()) {
    // Cut file: statistics from what was read.
    stats_ = Statistics{};
    stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
    stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
    stats_.chunk_count = static_cast<std::uint32_t>(info_.chunks_read);
    for (const auto& m : messages_) {
      if (stats_.message_count == 0) stats_.message_start_time_ns = stats_.message_end_time_ns = m.log_time_ns;
      stats_.message_start_time_ns = std::min(stats_.message_start_time_ns, m.log_time_ns);
      stats_.message_end_time_ns = std::max(stats_.message_end_time_ns, m.log_time_ns);
      ++stats_.message_count;
      ++stats_.channel_message_counts[m.channel_id];
    }
    chunks_.clear();
    return true;
  }
  return VerifySummary(why);
}

bool McapReader::VerifySummary(std::string* why) {
  const std::string_view all(bytes_);
  const std::size_t footer_size = kRecordHeader + 20 + kMagic.size();
  auto cut = [&](const std::string& reason) {
    info_.incomplete_reason = reason;
    return true;
  };
  if (all.size() < footer_size + info_.data_end_offset ||
      std::memcmp(all.data() + all.size() - kMagic.size(), kMagic.data(), kMagic.size()) != 0) {
    return cut("file ends inside the summary section (after DataEnd at byte " + std::to_string(info_.data_end_offset) +
               "): all data was read, the indexes are lost");
  }
  Cursor footer(all.substr(all.size() - footer_size, footer_size - kMagic.size()));
  const std::uint8_t op = footer.U8();
  const std::uint64_t length = footer.U64();
  const std::uint64_t summary_start = footer.U64();
  const std::uint64_t summary_offset_start = footer.U64();
  const std::uint32_t summary_crc = footer.U32();
  if (op != kFooter || length != 20) {
    *why = "no Footer record before the trailing magic";
    return false;
  }
  const std::uint64_t footer_at = all.size() - footer_size;
  if (summary_start == 0) {
    info_.complete = true;
    return true;
  }
  if (summary_start > footer_at || summary_offset_start > footer_at || summary_start < info_.data_end_offset) {
    *why = "footer's summary offsets (" + std::to_string(summary_start) + ", " + std::to_string(summary_offset_start) +
           ") are outside the file";
    return false;
  }
  if (summary_crc != 0) {
    const std::uint32_t actual =
        Crc32(0, all.data() + summary_start, static_cast<std::size_t>(footer_at + kRecordHeader + 16 - summary_start));
    if (actual != summary_crc) {
      *why =
          "summary CRC mismatch (stored " + Hex(summary_crc) + ", computed " + Hex(actual) + "): the file is corrupt";
      return false;
    }
  }
  info_.has_summary = true;
  const std::uint64_t summary_end = summary_offset_start != 0 ? summary_offset_start : footer_at;
  Cursor c(all.substr(static_cast<std::size_t>(summary_start), static_cast<std::size_t>(summary_end - summary_start)));
  bool have_stats = false;
  std::uint64_t indexed_messages = 0;
  while (c.remaining() > 0) {
    const std::uint64_t where = summary_start + c.pos();
    const std::uint8_t rop = c.U8();
    const std::uint64_t rlen = c.U64();
    Cursor body(c.Bytes(rlen));
    if (!c.ok()) {
      *why = "summary record at byte " + std::to_string(where) + " runs past the summary section";
      return false;
    }
    const std::string at = " at byte " + std::to_string(where);
    if (rop == kSchema) {
      const std::uint16_t id = body.U16();
      const std::string name = body.String();
      if (schemas_.count(id) == 0 || schemas_[id].name != name) {
        *why = "summary schema " + std::to_string(id) + at + " does not match the data section";
        return false;
      }
    } else if (rop == kChannel) {
      const std::uint16_t id = body.U16();
      body.U16();
      const std::string topic = body.String();
      if (channels_.count(id) == 0 || channels_[id].topic != topic) {
        *why = "summary channel " + std::to_string(id) + at + " does not match the data section";
        return false;
      }
    } else if (rop == kChunkIndex) {
      const std::uint64_t start_time = body.U64();
      const std::uint64_t end_time = body.U64();
      const std::uint64_t chunk_offset = body.U64();
      const std::uint64_t chunk_length = body.U64();
      std::map<std::uint16_t, std::uint64_t> index_offsets;
      Cursor map(body.Bytes(body.U32()));
      while (map.ok() && map.remaining() > 0) {
        const std::uint16_t channel = map.U16();
        index_offsets[channel] = map.U64();
      }
      body.U64();  // message index length
      body.String();
      body.U64();
      body.U64();
      if (!body.ok() || !map.ok()) {
        *why = "malformed ChunkIndex" + at;
        return false;
      }
      auto chunk = chunks_.find(chunk_offset);
      if (chunk == chunks_.end() || chunk_offset + chunk_length > info_.data_end_offset) {
        *why = "chunk index" + at + " points at byte " + std::to_string(chunk_offset) + ", where no chunk starts";
        return false;
      }
      (void)start_time;
      (void)end_time;
      const std::string& plain = chunk->second.second;
      for (const auto& [channel, off] : index_offsets) {
        Cursor mi(all.substr(static_cast<std::size_t>(std::min<std::uint64_t>(off, all.size()))));
        const std::uint8_t mop = mi.U8();
        mi.U64();
        const std::uint16_t mch = mi.U16();
        Cursor entries(mi.Bytes(mi.U32()));
        if (!mi.ok() || mop != kMessageIndex || mch != channel) {
          *why = "chunk index" + at + ": no message index of channel " + std::to_string(channel) + " at byte " +
                 std::to_string(off);
          return false;
        }
        while (entries.ok() && entries.remaining() > 0) {
          const std::uint64_t t = entries.U64();
          const std::uint64_t o = entries.U64();
          Cursor m(std::string_view(plain).substr(static_cast<std::size_t>(std::min<std::uint64_t>(o, plain.size()))));
          const std::uint8_t msg_op = m.U8();
          m.U64();
          const std::uint16_t msg_ch = m.U16();
          m.U32();
          const std::uint64_t msg_t = m.U64();
          if (!m.ok() || msg_op != kMessage || msg_ch != channel || msg_t != t) {
            *why = "message index of channel " + std::to_string(channel) + " at byte " + std::to_string(off) +
                   " points at chunk offset " + std::to_string(o) + ", where no such message is";
            return false;
          }
          ++indexed_messages;
        }
      }
    } else if (rop == kStatistics) {
      stats_.message_count = body.U64();
      stats_.schema_count = body.U16();
      stats_.channel_count = body.U32();
      body.U32();
      body.U32();
      stats_.chunk_count = body.U32();
      stats_.message_start_time_ns = body.U64();
      stats_.message_end_time_ns = body.U64();
      Cursor map(body.Bytes(body.U32()));
      while (map.ok() && map.remaining() > 0) {
        const std::uint16_t channel = map.U16();
        stats_.channel_message_counts[channel] = map.U64();
      }
      if (!body.ok() || !map.ok()) {
        *why = "malformed Statistics" + at;
        return false;
      }
      have_stats = true;
    }
  }
  if (have_stats) {
    if (stats_.message_count != messages_.size() || stats_.chunk_count != info_.chunks_read) {
      *why = "statistics say " + std::to_string(stats_.message_count) + " messages in " +
             std::to_string(stats_.chunk_count) + " chunks, the data section has " + std::to_string(messages_.size()) +
             " in " + std::to_string(info_.chunks_read);
      return false;
    }
  }
  std::uint64_t chunked = 0;
  for (std::size_t i = 0; i < messages_.size(); ++i) chunked += in_chunk_[i] ? 1u : 0u;
  if (indexed_messages != chunked) {
    *why = "message indexes list " + std::to_string(indexed_messages) + " messages, the chunks hold " +
           std::to_string(chunked);
    return false;
  }
  info_.complete = true;
  // Chunks are kept only for this check.
  chunks_.clear();
  return true;
}

}  // namespace swarmtrack::recording
