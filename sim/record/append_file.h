#pragma once
// A file that a run's recording grows while the run goes on, written so that a process
// killed at any instant (SIGKILL: no destructor, no flush) leaves only whole records in
// it. The caller appends whole records (a CSV row with its newline, an MCAP record) to a
// buffer in memory; Flush() hands the whole buffer to the kernel with write(2), so the
// kernel never receives part of a record, whatever the size of the buffer. (stdio would
// write its buffer out whenever it fills, in the middle of a row; and a row the process
// was killed in the middle of formatting never leaves the buffer.)
//
// What the kernel does with one write(2) of several pages: Linux copies it page by page
// and gives up between two pages when the process has been sent SIGKILL, so a kill that
// lands during the write itself (microseconds, once per flush) can still end the file at
// a page boundary. That is the one way a record can be cut; a reader that finds a last
// line without its newline (or an MCAP record shorter than its length) has found it.

#include <cstddef>
#include <string>
#include <string_view>

namespace swarm {

class AppendFile {
 public:
  /// Creates (truncates) `path`, or with `append` continues it after what it holds (a
  /// restarted recorder's); throws std::runtime_error naming it on failure.
  explicit AppendFile(const std::string& path, bool append = false);
  /// Writes what is buffered and closes the file (errors are swallowed: a destructor
  /// cannot report them; call Close() to see them).
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  /// Appends bytes to the buffer: call with whole records (or finish one before the next
  /// Flush()).
  void Append(std::string_view bytes) { buffer_.append(bytes); }
  /// The buffer itself, for formatting a record straight into it.
  std::string& buffer() { return buffer_; }
  std::size_t buffered() const { return buffer_.size(); }
  /// Hands the buffer to the kernel (one write(2), repeated only for what a short write
  /// left); throws std::runtime_error naming the path on a write error.
  void Flush();
  /// Flush() and close; calling it again does nothing.
  void Close();

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::string buffer_;
};

/// Appends printf-formatted text to `out` (the CSV rows: "%.17g" as fprintf writes it).
void AppendFormat(std::string& out, const char* format, ...) __attribute__((format(printf, 2, 3)));

}  // namespace swarm
