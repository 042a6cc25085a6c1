#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"

namespace hpmseis {
namespace {

[[noreturn]] void io_failure(const std::string& what, const std::string& path) {
  throw RuntimeFailure("cannot " + what + " '" + path + "': " + std::strerror(errno) +
                       "; check that the output directory is writable and the disk not full");
}

void write_all(int fd, const std::string& data, const std::string& path) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t w = ::write(fd, data.data() + done, data.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      io_failure("write", path);
    }
    done += static_cast<std::size_t>(w);
  }
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& content, bool durable) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) io_failure("create", tmp);
  write_all(fd, content, tmp);
  if (durable && ::fsync(fd) != 0) io_failure("flush to disk", tmp);
  if (::close(fd) != 0) io_failure("close", tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) io_failure("rename to", path);
  if (durable) {
    const std::size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      (void)::fsync(dfd);  // best effort: some file systems refuse fsync on directories
      ::close(dfd);
    }
  }
}

LineFile::LineFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) io_failure("create", path);
}

LineFile::LineFile(const std::string& path, std::size_t keep) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) io_failure("reopen", path);
  const off_t end = ::lseek(fd_, 0, SEEK_END);
  if (end < 0 || static_cast<std::size_t>(end) < keep) {
    ::close(fd_);
    fd_ = -1;
    throw RuntimeFailure("'" + path + "' is shorter than when the checkpoint was written; the "
                         "outputs were changed since, so the run cannot be resumed");
  }
  if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0 ||
      ::lseek(fd_, static_cast<off_t>(keep), SEEK_SET) < 0)
    io_failure("truncate", path);
  size_ = keep;
}

LineFile::LineFile(LineFile&& o) noexcept
    : path_(std::move(o.path_)), buffer_(std::move(o.buffer_)), fd_(o.fd_), size_(o.size_) {
  o.fd_ = -1;
}

LineFile& LineFile::operator=(LineFile&& o) noexcept {
  if (this != &o) {
    try {
      close();
    } catch (...) {
    }
    path_ = std::move(o.path_);
    buffer_ = std::move(o.buffer_);
    fd_ = o.fd_;
    size_ = o.size_;
    o.fd_ = -1;
  }
  return *this;
}

LineFile::~LineFile() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw; an explicit close() reports the error.
  }
}

void LineFile::line(const std::string& text) {
  buffer_ += text;
  buffer_ += '\n';
  if (buffer_.size() > (1u << 16)) flush();
}

void LineFile::flush() {
  if (fd_ < 0 || buffer_.empty()) return;
  write_all(fd_, buffer_, path_);
  size_ += buffer_.size();
  buffer_.clear();
}

void LineFile::close() {
  if (fd_ < 0) return;
  flush();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) io_failure("close", path_);
}

}  // namespace hpmseis
