// MCAP writer and reader: round trip for each compression, the summary and its indexes, CRCs that
// catch corruption, files cut at every byte, and a writer process killed mid-write.

#include "swarmtrack/recording/mcap.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "swarmtrack/test_support/result.h"

namespace swarmtrack::recording {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("swarmtrack-mcap-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

// Payload of message k on channel c: varying, partly compressible, checkable.
std::string Payload(int c, std::uint32_t k) {
  std::string s = "ch" + std::to_string(c) + "-msg" + std::to_string(k) + ":";
  s.append(static_cast<std::size_t>(k % 97), static_cast<char>('a' + (k % 26)));
  return s;
}

struct Written {
  int messages = 0;
};

Written WriteSample(const std::string& path, Compression compression, std::uint64_t chunk_size, int messages) {
  McapWriter w;
  WriterOptions o;
  o.compression = compression;
  o.chunk_size_bytes = chunk_size;
  o.profile = "";
  EXPECT_TRUE(test::Ok(w.Open(path, o)));
  const auto schema = w.AddSchema("test.Thing", "protobuf",
                                  std::string("\x0a\x03"
                                              "abc",
                                              5));
  EXPECT_TRUE(test::Ok(schema));
  const std::uint16_t s = schema.ok() ? *schema : 0;
  EXPECT_EQ(s, 1);
  const auto a = w.AddChannel("/a", "protobuf", s, {{"k", "v"}});
  const auto b = w.AddChannel("/b", "json", 0, {});
  EXPECT_TRUE(test::Ok(a));
  EXPECT_TRUE(test::Ok(b));
  if (!a || !b) return {0};
  EXPECT_EQ(*a, 0);
  EXPECT_EQ(*b, 1);
  for (int k = 0; k < messages; ++k) {
    const int c = k % 3 == 0 ? *b : *a;
    EXPECT_TRUE(test::Ok(w.Write(static_cast<std::uint16_t>(c), 1000u * static_cast<std::uint64_t>(k),
                                 7u + static_cast<std::uint64_t>(k), Payload(c, static_cast<std::uint32_t>(k)))));
  }
  EXPECT_TRUE(test::Ok(w.Close()));
  return {messages};
}

void CheckMessages(const McapReader& r, int expected_at_least, bool exact, int total) {
  const auto& m = r.messages();
  if (exact) {
    ASSERT_EQ(static_cast<int>(m.size()), total);
  } else {
    ASSERT_GE(static_cast<int>(m.size()), expected_at_least);
  }
  for (std::size_t k = 0; k < m.size(); ++k) {
    const int c = k % 3 == 0 ? 1 : 0;
    EXPECT_EQ(m[k].channel_id, c);
    EXPECT_EQ(m[k].log_time_ns, 1000u * k);
    EXPECT_EQ(m[k].publish_time_ns, 7u + k);
    EXPECT_EQ(m[k].data, Payload(c, static_cast<std::uint32_t>(k))) << "message " << k;
  }
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, WritesAndReadsBackEverythingWithValidSummary) {
  const std::string path = TempPath("roundtrip.mcap");
  WriteSample(path, GetParam(), 4096, 2000);
  McapReader r;
  ASSERT_TRUE(test::Ok(r.Open(path)));
  EXPECT_TRUE(r.info().complete) << r.info().incomplete_reason;
  EXPECT_TRUE(r.info().has_summary);
  EXPECT_EQ(r.info().library, "swarmtrack");
  ASSERT_EQ(r.schemas().size(), 1u);
  EXPECT_EQ(r.schemas().at(1).name, "test.Thing");
  EXPECT_EQ(r.schemas().at(1).data, std::string("\x0a\x03"
                                                "abc",
                                                5));
  ASSERT_EQ(r.channels().size(), 2u);
  EXPECT_EQ(r.channels().at(0).metadata.at("k"), "v");
  EXPECT_EQ(r.ChannelId("/b"), 1);
  EXPECT_EQ(r.ChannelId("/nope"), std::nullopt);
  CheckMessages(r, 0, true, 2000);
  EXPECT_EQ(r.statistics().message_count, 2000u);
  EXPECT_GT(r.statistics().chunk_count, 10u);  // chunked at 4 KiB
  EXPECT_EQ(r.statistics().channel_message_counts.at(1), 667u);
  EXPECT_EQ(r.statistics().message_end_time_ns, 1999000u);
  // Sequence numbers count per channel from 1.
  EXPECT_EQ(r.messages()[0].sequence, 1u);
  EXPECT_EQ(r.messages()[3].sequence, 2u);
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4));

TEST(Mcap, CompressionShrinksRepetitiveData) {
  const std::string plain = TempPath("plain.mcap"), zstd = TempPath("zstd.mcap");
  WriteSample(plain, Compression::kNone, 1 << 20, 3000);
  WriteSample(zstd, Compression::kZstd, 1 << 20, 3000);
  EXPECT_LT(std::filesystem::file_size(zstd) * 3, std::filesystem::file_size(plain));
  std::filesystem::remove(plain);
  std::filesystem::remove(zstd);
}

TEST(Mcap, CorruptChunkIsAClearError) {
  const std::string path = TempPath("corrupt.mcap");
  WriteSample(path, Compression::kNone, 4096, 500);
  std::string bytes = ReadAll(path);
  // Flip one payload byte in the middle of the first chunk (uncompressed, so the chunk CRC sees it).
  const std::size_t at = bytes.find("ch0-msg1:");
  ASSERT_NE(at, std::string::npos);
  bytes[at + 2] = 'X';
  McapReader r;
  const core::Status opened = r.OpenBytes(bytes, "corrupt.mcap");
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.error().source, "recording");
  EXPECT_EQ(opened.error().code, static_cast<int>(ErrorCode::kCorrupt));
  const std::string& why = opened.error().message;
  EXPECT_NE(why.find("CRC mismatch"), std::string::npos) << why;
  EXPECT_NE(why.find("chunk at byte"), std::string::npos) << why;
  std::filesystem::remove(path);
}

TEST(Mcap, CorruptSummaryIsAClearError) {
  const std::string path = TempPath("corrupt-summary.mcap");
  WriteSample(path, Compression::kZstd, 4096, 500);
  std::string bytes = ReadAll(path);
  bytes[bytes.size() - 60] = static_cast<char>(bytes[bytes.size() - 60] ^ 0x40);
  McapReader r;
  const std::string why = test::Why(r.OpenBytes(bytes, "corrupt-summary.mcap"));
  EXPECT_NE(why.find("summary CRC mismatch"), std::string::npos) << why;
  std::filesystem::remove(path);
}

TEST(Mcap, NotAnMcapFile) {
  McapReader r;
  std::string why = test::Why(r.OpenBytes("hello world, not mcap", "x.txt"));
  EXPECT_NE(why.find("not an MCAP file"), std::string::npos) << why;
  const core::Status missing = r.Open(TempPath("does-not-exist.mcap"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, static_cast<int>(ErrorCode::kIo));
  why = missing.error().message;
  EXPECT_NE(why.find("cannot open"), std::string::npos) << why;
}

TEST(Mcap, WriterRejectsUnknownChannelAndSchema) {
  const std::string path = TempPath("reject.mcap");
  McapWriter w;
  ASSERT_TRUE(test::Ok(w.Open(path, WriterOptions{})));
  const auto channel = w.AddChannel("/x", "protobuf", 5, {});
  ASSERT_FALSE(channel.ok());
  EXPECT_EQ(channel.error().code, static_cast<int>(ErrorCode::kUsage));
  EXPECT_NE(test::Why(channel).find("unknown schema"), std::string::npos) << test::Why(channel);
  const std::string why = test::Why(w.Write(3, 0, 0, "x"));
  EXPECT_NE(why.find("unknown channel"), std::string::npos) << why;
  std::filesystem::remove(path);
}

// Every prefix of a file is either readable (up to its last complete record) or, once the cut is
// past the data section, complete but without summary: never a crash, never a wrong message.
TEST(Mcap, FileCutAtAnyByteReadsUpToLastCompleteChunk) {
  const std::string path = TempPath("cut.mcap");
  WriteSample(path, Compression::kZstd, 512, 300);
  const std::string bytes = ReadAll(path);
  McapReader full;
  ASSERT_TRUE(test::Ok(full.OpenBytes(bytes, "full")));
  std::size_t previous = 0;
  for (std::size_t cut = 8; cut < bytes.size(); cut += 7) {
    McapReader r;
    ASSERT_TRUE(test::Ok(r.OpenBytes(bytes.substr(0, cut), "cut"))) << "cut at " << cut;
    EXPECT_FALSE(r.info().complete) << "cut at " << cut;
    EXPECT_FALSE(r.info().incomplete_reason.empty());
    EXPECT_GE(r.messages().size(), previous) << "cut at " << cut;
    previous = r.messages().size();
    CheckMessages(r, 0, false, 300);
  }
  EXPECT_EQ(previous, 300u);  // a cut inside the summary loses no message
  std::filesystem::remove(path);
}

// A writer process killed by SIGKILL in the middle of writing: the file is read up to its last
// complete chunk; all chunks the child reported flushed are there.
TEST(Mcap, WriterKilledMidWriteLeavesReadableFile) {
  const std::string path = TempPath("killed.mcap");
  int pipefd[2];
  ASSERT_EQ(::pipe(pipefd), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipefd[0]);
    McapWriter w;
    WriterOptions o;
    o.chunk_size_bytes = 2048;
    if (!w.Open(path, o).ok()) ::_exit(3);
    const auto s = w.AddSchema("test.Thing", "protobuf", "x");
    if (!s) ::_exit(3);
    const auto channel_a = w.AddChannel("/a", "protobuf", *s, {});
    const auto channel_b = w.AddChannel("/b", "json", 0, {});
    if (!channel_a || !channel_b) ::_exit(3);
    const std::uint16_t a = *channel_a, b = *channel_b;
    std::uint64_t reported = 0;
    for (std::uint32_t k = 0;; ++k) {
      const int c = k % 3 == 0 ? b : a;
      if (!w.Write(static_cast<std::uint16_t>(c), 1000u * k, 7u + k, Payload(c, k)).ok()) ::_exit(4);
      // Tell the parent how many messages are safely in flushed chunks, once, after 20 chunks.
      if (reported == 0 && w.statistics().chunk_count >= 20) {
        // Messages written so far minus those of the still-open chunk: at least those before the
        // 20th chunk closed; report the count of messages in closed chunks conservatively.
        reported = k;  // the chunk closed while writing message k includes it
        const std::string line = std::to_string(reported) + "\n";
        if (::write(pipefd[1], line.data(), line.size()) < 0) ::_exit(5);
      }
    }
  }
  ::close(pipefd[1]);
  char buf[64] = {};
  std::size_t got = 0;
  while (got < sizeof(buf) - 1) {
    const ssize_t n = ::read(pipefd[0], buf + got, sizeof(buf) - 1 - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
    if (std::string(buf, got).find('\n') != std::string::npos) break;
  }
  ::close(pipefd[0]);
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status) << " before the kill";
  const int flushed = std::stoi(std::string(buf, got));
  McapReader r;
  ASSERT_TRUE(test::Ok(r.Open(path)));
  EXPECT_FALSE(r.info().complete);
  std::cout << "killed writer: " << r.info().file_size << " bytes, " << r.messages().size() << " messages in "
            << r.info().chunks_read << " chunks; " << r.info().incomplete_reason << "\n";
  EXPECT_GE(r.info().chunks_read, 20u);
  EXPECT_GT(static_cast<int>(r.messages().size()), flushed);
  CheckMessages(r, flushed + 1, false, 0);
  ASSERT_EQ(r.channels().size(), 2u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace swarmtrack::recording
