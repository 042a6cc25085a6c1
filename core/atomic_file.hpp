#pragma once
// Files that are always valid on disk: whole-file writes go to a temporary file in the same
// directory and are renamed over the target (atomic on POSIX); appended logs only ever receive
// complete lines in single write() calls.
#include <string>

namespace hpmseis {

/// Replaces `path` by `content` atomically. Throws RuntimeFailure on I/O errors.
/// `durable`: fsync the file before the rename and the directory after it, so that not even an
/// operating-system crash leaves an empty file (checkpoints; snapshots and logs skip the cost).
void write_file_atomically(const std::string& path, const std::string& content,
                           bool durable = false);

/// An append-only text file that only ever holds complete lines, even if the process dies.
class LineFile {
 public:
  LineFile() = default;
  /// Creates/truncates `path`. Throws RuntimeFailure if it cannot be opened.
  explicit LineFile(const std::string& path);
  /// Reopens `path` to append after its first `keep` bytes (a resumed run: what the file held
  /// past its last checkpoint is cut off). Throws RuntimeFailure if the file is shorter.
  LineFile(const std::string& path, std::size_t keep);
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;
  LineFile(LineFile&& other) noexcept;
  LineFile& operator=(LineFile&& other) noexcept;
  ~LineFile();

  /// Queues one line (a '\n' is added); flushes when the buffer is large.
  void line(const std::string& text);
  /// Writes the queued lines in one write() call.
  void flush();
  void close();
  const std::string& path() const { return path_; }
  /// Bytes in the file once the queued lines are flushed.
  std::size_t size() const { return size_ + buffer_.size(); }

 private:
  std::string path_;
  std::string buffer_;
  int fd_ = -1;
  std::size_t size_ = 0;  ///< bytes written to the file
};

}  // namespace hpmseis
