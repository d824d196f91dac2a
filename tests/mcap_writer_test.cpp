// The MCAP writer against the record layouts of the specification, read back here byte by
// byte (tests/mcap/run_mcap_test.py reads whole runs with @mcap/core).

#include "sim/record/mcap_writer.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace swarm::mcap {
namespace {

using test_support::ReadAll;
using test_support::TempDir;

const std::string kMagic("\x89MCAP0\r\n", 8);

/// A little-endian cursor over a file's bytes.
class Cursor {
 public:
  Cursor(const std::string& bytes, std::size_t at) : bytes_(bytes), at_(at) {}
  std::uint64_t Int(int size) {
    EXPECT_LE(at_ + static_cast<std::size_t>(size), bytes_.size());
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(size); ++i) {
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes_[at_ + i])) << (8 * i);
    }
    at_ += static_cast<std::size_t>(size);
    return v;
  }
  std::string String() {
    const auto n = static_cast<std::size_t>(Int(4));
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  std::size_t at() const { return at_; }

 private:
  const std::string& bytes_;
  std::size_t at_;
};

struct RecordView {
  int opcode;
  std::size_t start;          ///< offset of the opcode
  std::size_t content_start;  ///< offset of the content
  std::size_t length;         ///< content length
};

/// The records between the magics (the file must start and end with the magic).
std::vector<RecordView> Records(const std::string& file) {
  std::vector<RecordView> out;
  std::size_t at = kMagic.size();
  while (at + 9 <= file.size() - kMagic.size()) {
    Cursor c(file, at);
    const int op = static_cast<int>(c.Int(1));
    const auto length = static_cast<std::size_t>(c.Int(8));
    out.push_back({op, at, at + 9, length});
    at += 9 + length;
  }
  EXPECT_EQ(at, file.size() - kMagic.size()) << "records overrun the closing magic";
  return out;
}

std::vector<int> Opcodes(const std::vector<RecordView>& records) {
  std::vector<int> ops;
  for (const auto& r : records) ops.push_back(r.opcode);
  return ops;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  EXPECT_EQ(Crc32("123456789"), 0xCBF43926U);
  // Continuing a CRC over a split input gives the CRC of the whole.
  EXPECT_EQ(Crc32("6789", Crc32("12345")), 0xCBF43926U);
  EXPECT_EQ(Crc32(""), 0U);
}

TEST(McapWriter, WritesTheRecordsOfTheSpecificationInOrder) {
  TempDir dir;
  const std::string path = dir.path() + "/a.mcap";
  {
    McapWriter w(path, "", "test-lib");
    const std::uint16_t schema = w.AddSchema("swarm.X", "jsonschema", R"({"type":"object"})");
    EXPECT_EQ(schema, 1);
    const std::uint16_t a = w.AddChannel(schema, "/a", "json", {{"k", "v"}});
    const std::uint16_t b = w.AddChannel(0, "/b", "json");
    EXPECT_EQ(a, 0);
    EXPECT_EQ(b, 1);
    w.WriteMessage(a, 5, 6, R"({"x":1})");
    w.WriteMessage(a, 3, 3, R"({"x":2})");
    w.WriteMessage(b, 9, 9, "{}");
    EXPECT_EQ(w.message_count(), 3U);
    w.Close();
    w.Close();  // a second Close does nothing
  }
  const std::string file = ReadAll(path);
  ASSERT_GT(file.size(), 2 * kMagic.size());
  EXPECT_EQ(file.substr(0, 8), kMagic);
  EXPECT_EQ(file.substr(file.size() - 8), kMagic);
  const auto records = Records(file);
  // Header, Schema, 2 Channels, 3 Messages, DataEnd | Schema, 2 Channels, Statistics |
  // 3 SummaryOffsets | Footer.
  EXPECT_EQ(Opcodes(records), (std::vector<int>{0x01, 0x03, 0x04, 0x04, 0x05, 0x05, 0x05, 0x0F,
                                                0x03, 0x04, 0x04, 0x0B, 0x0E, 0x0E, 0x0E, 0x02}));
  ASSERT_EQ(records.size(), 16U);

  Cursor header(file, records[0].content_start);
  EXPECT_EQ(header.String(), "");
  EXPECT_EQ(header.String(), "test-lib");

  Cursor schema(file, records[1].content_start);
  EXPECT_EQ(schema.Int(2), 1U);
  EXPECT_EQ(schema.String(), "swarm.X");
  EXPECT_EQ(schema.String(), "jsonschema");
  EXPECT_EQ(schema.String(), R"({"type":"object"})");
  EXPECT_EQ(schema.at(), records[1].content_start + records[1].length);

  Cursor channel(file, records[2].content_start);
  EXPECT_EQ(channel.Int(2), 0U);  // id
  EXPECT_EQ(channel.Int(2), 1U);  // schema id
  EXPECT_EQ(channel.String(), "/a");
  EXPECT_EQ(channel.String(), "json");
  EXPECT_EQ(channel.Int(4), 10U);  // map byte length: (4 + 1) + (4 + 1)
  EXPECT_EQ(channel.String(), "k");
  EXPECT_EQ(channel.String(), "v");
  EXPECT_EQ(channel.at(), records[2].content_start + records[2].length);

  // Messages: channel, per-channel sequence, log time, publish time, the data as the rest.
  Cursor m2(file, records[5].content_start);
  EXPECT_EQ(m2.Int(2), 0U);
  EXPECT_EQ(m2.Int(4), 1U);
  EXPECT_EQ(m2.Int(8), 3U);
  EXPECT_EQ(m2.Int(8), 3U);
  EXPECT_EQ(file.substr(m2.at(), records[5].length - 22), R"({"x":2})");
  Cursor m3(file, records[6].content_start);
  EXPECT_EQ(m3.Int(2), 1U);
  EXPECT_EQ(m3.Int(4), 0U);

  EXPECT_EQ(records[7].length, 4U);  // DataEnd: the data section CRC, 0 = not computed
  EXPECT_EQ(Cursor(file, records[7].content_start).Int(4), 0U);
  // The summary repeats the data section's Schema and Channel records byte for byte.
  for (const auto& [data, summary] : {std::pair{1, 8}, std::pair{2, 9}, std::pair{3, 10}}) {
    const auto& d = records[static_cast<std::size_t>(data)];
    const auto& s = records[static_cast<std::size_t>(summary)];
    EXPECT_EQ(file.substr(d.start, 9 + d.length), file.substr(s.start, 9 + s.length));
  }

  Cursor stats(file, records[11].content_start);
  EXPECT_EQ(stats.Int(8), 3U);  // messages
  EXPECT_EQ(stats.Int(2), 1U);  // schemas
  EXPECT_EQ(stats.Int(4), 2U);  // channels
  EXPECT_EQ(stats.Int(4), 0U);  // attachments
  EXPECT_EQ(stats.Int(4), 0U);  // metadata
  EXPECT_EQ(stats.Int(4), 0U);  // chunks
  EXPECT_EQ(stats.Int(8), 3U);  // earliest log time
  EXPECT_EQ(stats.Int(8), 9U);  // latest
  EXPECT_EQ(stats.Int(4), 20U);
  EXPECT_EQ(stats.Int(2), 0U);
  EXPECT_EQ(stats.Int(8), 2U);
  EXPECT_EQ(stats.Int(2), 1U);
  EXPECT_EQ(stats.Int(8), 1U);

  // Each SummaryOffset names its group's opcode, start and byte length.
  const std::vector<std::pair<int, std::pair<std::size_t, std::size_t>>> groups = {
      {0x03, {8, 8}}, {0x04, {9, 10}}, {0x0B, {11, 11}}};
  for (std::size_t g = 0; g < groups.size(); ++g) {
    Cursor offset(file, records[12 + g].content_start);
    const auto& [opcode, span] = groups[g];
    EXPECT_EQ(static_cast<int>(offset.Int(1)), opcode);
    EXPECT_EQ(offset.Int(8), records[span.first].start);
    const auto& last = records[span.second];
    EXPECT_EQ(offset.Int(8), last.content_start + last.length - records[span.first].start);
  }

  const RecordView& footer = records[15];
  EXPECT_EQ(footer.length, 20U);
  Cursor f(file, footer.content_start);
  const auto summary_start = static_cast<std::size_t>(f.Int(8));
  const auto summary_offset_start = static_cast<std::size_t>(f.Int(8));
  EXPECT_EQ(summary_start, records[8].start);
  EXPECT_EQ(summary_offset_start, records[12].start);
  // The CRC of everything from the summary start through the footer's offset fields.
  const auto crc = static_cast<std::uint32_t>(f.Int(4));
  EXPECT_EQ(crc, Crc32(file.substr(summary_start, footer.content_start + 16 - summary_start)));
}

TEST(McapWriter, StreamsToDiskBeforeClose) {
  TempDir dir;
  const std::string path = dir.path() + "/stream.mcap";
  McapWriter w(path, "", "test");
  const std::uint16_t c = w.AddChannel(0, "/c", "json");
  const std::string payload(1000, 'x');
  const int messages = static_cast<int>(3 * McapWriter::kFlushBytes / payload.size());
  for (int i = 0; i < messages; ++i) w.WriteMessage(c, static_cast<std::uint64_t>(i), 0, payload);
  // At least all but the last flush period is on disk while the writer is still open.
  EXPECT_GE(std::filesystem::file_size(path), 2 * McapWriter::kFlushBytes);
  w.Close();
  EXPECT_GE(std::filesystem::file_size(path), 3 * McapWriter::kFlushBytes);
}

TEST(McapWriter, RefusesUnknownIdsAndUnwritablePaths) {
  TempDir dir;
  McapWriter w(dir.path() + "/x.mcap", "", "test");
  EXPECT_THROW(w.AddChannel(1, "/c", "json"), std::invalid_argument);  // no schema 1 yet
  EXPECT_THROW(w.WriteMessage(0, 0, 0, "{}"), std::invalid_argument);  // no channel 0 yet
  const std::uint16_t c = w.AddChannel(0, "/c", "json");
  w.Close();
  try {
    w.WriteMessage(c, 0, 0, "{}");
    ADD_FAILURE() << "wrote a message after Close()";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("after Close()"), std::string::npos) << e.what();
  }
  try {
    McapWriter bad(dir.path() + "/no/such/folder/x.mcap", "", "test");
    ADD_FAILURE() << "opened a file in a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/folder/x.mcap"), std::string::npos) << e.what();
  }
}

TEST(McapWriter, ADestroyedWriterLeavesACompleteFile) {
  TempDir dir;
  const std::string path = dir.path() + "/d.mcap";
  {
    McapWriter w(path, "", "test");
    w.WriteMessage(w.AddChannel(0, "/c", "json"), 1, 1, "{}");
  }
  const std::string file = ReadAll(path);
  ASSERT_GT(file.size(), 16U);
  EXPECT_EQ(file.substr(file.size() - 8), kMagic);
  EXPECT_EQ(Opcodes(Records(file)).back(), 0x02);
}

}  // namespace
}  // namespace swarm::mcap
