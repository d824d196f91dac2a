#pragma once
// A minimal MCAP writer, written against the published MCAP specification (format
// version 0, https://mcap.dev/spec), not derived from any MCAP library. It writes an
// unchunked, uncompressed file:
//
//   magic | Header | (Schema | Channel | Message)* | DataEnd |
//   summary: Schema* Channel* Statistics | SummaryOffset (one per group) | Footer | magic
//
// All integers little-endian; a string is a uint32 byte length and the bytes; a map is a
// uint32 byte length and its entries; a record is opcode (uint8), content length (uint64)
// and the content. Schemas and channels go into the data section before their first use
// and again into the summary, so a reader that streams the file and one that reads the
// summary first both find them. The summary CRC (Footer) is computed; the data section
// CRC (DataEnd) is written as 0, which the specification defines as "not computed". No
// chunks, message indexes, attachments or metadata records are written (all optional).
//
// Records stream to disk as they are written: whole records are buffered and handed to the
// kernel at Flush() and every kFlushBytes (sim/record/append_file.h), so the file always
// ends at a record boundary. The writer keeps only the schema and channel records and
// per-channel counts in memory, whatever the length of the run. A file whose writer never
// reached Close() (a killed process) lacks DataEnd, the summary and the footer, but its data
// section reads in order, record by record, to its last flushed record (a stream reader
// such as @mcap/core's McapStreamReader; tests/mcap/read_mcap.mjs --partial).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sim/record/append_file.h"

namespace swarm::mcap {

class McapWriter {
 public:
  /// Bytes buffered at most before the writer hands them to the kernel by itself.
  static constexpr std::uint64_t kFlushBytes = 256 * 1024;

  /// Creates (truncates) `path` and writes the magic and the Header record (`profile`:
  /// the spec's profile field, "" for none; `library`: who wrote the file). Throws
  /// std::runtime_error naming the path if the file cannot be opened or written.
  McapWriter(const std::string& path, const std::string& profile, const std::string& library);
  /// Closes the file as Close() does if it is still open (errors are then swallowed: a
  /// destructor cannot report them; call Close() to see them).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Writes a Schema record; returns its id (1, 2, ...; 0 is the spec's "no schema").
  std::uint16_t AddSchema(const std::string& name, const std::string& encoding,
                          const std::string& data);
  /// Writes a Channel record on schema `schema_id` (0: none); returns its id (0, 1, ...).
  /// Throws std::invalid_argument for a schema id this writer did not return.
  std::uint16_t AddChannel(std::uint16_t schema_id, const std::string& topic,
                           const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// Writes a Message record on `channel_id` with the channel's next sequence number.
  /// Throws std::invalid_argument for a channel id this writer did not return.
  void WriteMessage(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                    const std::string& data);
  /// Hands every record written so far to the kernel (whole records only).
  void Flush();
  /// Writes DataEnd, the summary section, the summary offsets, the Footer and the closing
  /// magic, and closes the file. Throws std::runtime_error naming the path on a write
  /// error. Calling it again does nothing.
  void Close();

  std::uint64_t message_count() const { return message_count_; }
  const std::string& path() const { return path_; }

 private:
  struct Channel {
    std::string record;  ///< the whole Channel record, repeated in the summary
    std::uint32_t next_sequence = 0;
    std::uint64_t message_count = 0;
  };

  void Write(const std::string& bytes);

  std::string path_;
  AppendFile file_;
  bool open_ = true;
  std::uint64_t offset_ = 0;  ///< bytes written so far: the next record's file offset
  std::vector<std::string> schema_records_;  ///< index = schema id - 1
  std::vector<Channel> channels_;            ///< index = channel id
  std::uint64_t message_count_ = 0;
  std::uint64_t message_start_time_ = 0;
  std::uint64_t message_end_time_ = 0;
};

/// CRC-32 (ISO-HDLC, the zlib / MCAP one) of `bytes`, continuing from `crc` (0 to start).
std::uint32_t Crc32(const std::string& bytes, std::uint32_t crc = 0);

}  // namespace swarm::mcap
