#include "sim/record/mcap_writer.h"

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>

namespace swarm::mcap {
namespace {

// Opcodes of the records this writer emits (spec: "Records").
constexpr std::uint8_t kOpHeader = 0x01;
constexpr std::uint8_t kOpFooter = 0x02;
constexpr std::uint8_t kOpSchema = 0x03;
constexpr std::uint8_t kOpChannel = 0x04;
constexpr std::uint8_t kOpMessage = 0x05;
constexpr std::uint8_t kOpStatistics = 0x0B;
constexpr std::uint8_t kOpSummaryOffset = 0x0E;
constexpr std::uint8_t kOpDataEnd = 0x0F;

// 0x89 "MCAP" '0' (format version) "\r\n", at both ends of the file.
constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

void PutU8(std::string& out, std::uint8_t v) { out.push_back(static_cast<char>(v)); }

template <typename T>
void PutLittleEndian(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF));
  }
}

void PutU16(std::string& out, std::uint16_t v) { PutLittleEndian(out, v); }
void PutU32(std::string& out, std::uint32_t v) { PutLittleEndian(out, v); }
void PutU64(std::string& out, std::uint64_t v) { PutLittleEndian(out, v); }

std::uint32_t Length32(const std::string& what, std::size_t n) {
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("MCAP " + what + " longer than 4 GiB");
  }
  return static_cast<std::uint32_t>(n);
}

void PutString(std::string& out, const std::string& s) {
  PutU32(out, Length32("string", s.size()));
  out += s;
}

/// opcode, uint64 content length, content.
std::string Record(std::uint8_t opcode, const std::string& content) {
  std::string r;
  r.reserve(9 + content.size());
  PutU8(r, opcode);
  PutU64(r, content.size());
  r += content;
  return r;
}

std::array<std::uint32_t, 256> MakeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

}  // namespace

std::uint32_t Crc32(const std::string& bytes, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = MakeCrcTable();
  crc = ~crc;
  for (const char ch : bytes) {
    crc = table[(crc ^ static_cast<unsigned char>(ch)) & 0xFFU] ^ (crc >> 8);
  }
  return ~crc;
}

McapWriter::McapWriter(const std::string& path, const std::string& profile,
                       const std::string& library)
    : path_(path), file_(path) {
  Write(std::string(kMagic, sizeof kMagic));
  std::string header;
  PutString(header, profile);
  PutString(header, library);
  Write(Record(kOpHeader, header));
}

McapWriter::~McapWriter() {
  try {
    Close();
  } catch (const std::exception&) {
    // Close() already closed the file; the caller that wanted the error called Close().
  }
}

std::uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding,
                                    const std::string& data) {
  if (schema_records_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    throw std::invalid_argument(path_ + ": too many MCAP schemas");
  }
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::string content;
  PutU16(content, id);
  PutString(content, name);
  PutString(content, encoding);
  PutString(content, data);  // bytes: uint32 length + data, as a string
  schema_records_.push_back(Record(kOpSchema, content));
  Write(schema_records_.back());
  return id;
}

std::uint16_t McapWriter::AddChannel(std::uint16_t schema_id, const std::string& topic,
                                     const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  if (schema_id > schema_records_.size()) {
    throw std::invalid_argument(path_ + ": MCAP channel " + topic + " names unknown schema " +
                                std::to_string(schema_id));
  }
  if (channels_.size() > std::numeric_limits<std::uint16_t>::max()) {
    throw std::invalid_argument(path_ + ": too many MCAP channels");
  }
  const auto id = static_cast<std::uint16_t>(channels_.size());
  std::string entries;
  for (const auto& [key, value] : metadata) {
    PutString(entries, key);
    PutString(entries, value);
  }
  std::string content;
  PutU16(content, id);
  PutU16(content, schema_id);
  PutString(content, topic);
  PutString(content, message_encoding);
  PutU32(content, Length32("map", entries.size()));
  content += entries;
  channels_.push_back({Record(kOpChannel, content), 0, 0});
  Write(channels_.back().record);
  return id;
}

void McapWriter::WriteMessage(std::uint16_t channel_id, std::uint64_t log_time,
                              std::uint64_t publish_time, const std::string& data) {
  if (!open_) throw std::logic_error(path_ + ": MCAP message written after Close()");
  if (channel_id >= channels_.size()) {
    throw std::invalid_argument(path_ + ": MCAP message on unknown channel " +
                                std::to_string(channel_id));
  }
  Channel& channel = channels_[channel_id];
  std::string content;
  content.reserve(22 + data.size());
  PutU16(content, channel_id);
  PutU32(content, channel.next_sequence++);
  PutU64(content, log_time);
  PutU64(content, publish_time);
  content += data;
  Write(Record(kOpMessage, content));
  ++channel.message_count;
  message_start_time_ = message_count_ == 0 ? log_time : std::min(message_start_time_, log_time);
  message_end_time_ = message_count_ == 0 ? log_time : std::max(message_end_time_, log_time);
  ++message_count_;
  if (file_.buffered() >= kFlushBytes) Flush();
}

void McapWriter::Write(const std::string& bytes) {
  if (!open_) throw std::logic_error(path_ + ": MCAP record written after Close()");
  file_.Append(bytes);
  offset_ += bytes.size();
}

void McapWriter::Flush() {
  if (open_) file_.Flush();
}

void McapWriter::Close() {
  if (!open_) return;
  try {
    std::string data_end;
    PutU32(data_end, 0);  // data section CRC: 0 = not computed
    Write(Record(kOpDataEnd, data_end));

    // The summary section, one group per record type, and where each group starts.
    const std::uint64_t summary_start = offset_;
    std::string summary;
    struct Group {
      std::uint8_t opcode;
      std::uint64_t start;
      std::uint64_t length;
    };
    std::vector<Group> groups;
    const auto add_group = [&](std::uint8_t opcode, const std::string& records) {
      if (records.empty()) return;
      groups.push_back({opcode, summary_start + summary.size(), records.size()});
      summary += records;
    };
    std::string schemas;
    for (const auto& r : schema_records_) schemas += r;
    add_group(kOpSchema, schemas);
    std::string channels;
    for (const auto& c : channels_) channels += c.record;
    add_group(kOpChannel, channels);

    std::string counts;
    for (std::size_t id = 0; id < channels_.size(); ++id) {
      PutU16(counts, static_cast<std::uint16_t>(id));
      PutU64(counts, channels_[id].message_count);
    }
    std::string statistics;
    PutU64(statistics, message_count_);
    PutU16(statistics, static_cast<std::uint16_t>(schema_records_.size()));
    PutU32(statistics, static_cast<std::uint32_t>(channels_.size()));
    PutU32(statistics, 0);  // attachments
    PutU32(statistics, 0);  // metadata
    PutU32(statistics, 0);  // chunks
    PutU64(statistics, message_start_time_);
    PutU64(statistics, message_end_time_);
    PutU32(statistics, Length32("map", counts.size()));
    statistics += counts;
    add_group(kOpStatistics, Record(kOpStatistics, statistics));

    const std::uint64_t summary_offset_start = summary_start + summary.size();
    for (const Group& g : groups) {
      std::string offset;
      PutU8(offset, g.opcode);
      PutU64(offset, g.start);
      PutU64(offset, g.length);
      summary += Record(kOpSummaryOffset, offset);
    }

    // The footer's CRC covers the summary section, the summary offsets and the footer up
    // to (not including) the CRC field itself.
    std::string footer;
    PutU8(footer, kOpFooter);
    PutU64(footer, 8 + 8 + 4);
    PutU64(footer, summary_start);
    PutU64(footer, summary_offset_start);
    const std::uint32_t crc = Crc32(footer, Crc32(summary));
    PutU32(footer, crc);
    Write(summary);
    Write(footer);
    Write(std::string(kMagic, sizeof kMagic));
  } catch (...) {
    open_ = false;
    try {
      file_.Close();
    } catch (const std::exception&) {
      // The first error is the one to report.
    }
    throw;
  }
  open_ = false;
  file_.Close();
}

}  // namespace swarm::mcap
