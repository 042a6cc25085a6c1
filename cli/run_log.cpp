#include "cli/run_log.hpp"

#include <cstdio>
#include <filesystem>

namespace hpmseis::app {

void RunLog::open(const std::string& path) {
  file_ = std::make_unique<LineFile>(path);
  for (const std::string& l : pending_) file_->line(l);
  pending_.clear();
  file_->flush();
}

void RunLog::append_to(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) {
    open(path);
    return;
  }
  file_ = std::make_unique<LineFile>(path, static_cast<std::size_t>(size));
  for (const std::string& l : pending_) file_->line(l);
  pending_.clear();
  file_->flush();
}

void RunLog::line(const std::string& text) {
  if (!quiet_) {
    std::fputs(text.c_str(), stdout);
    std::fputc('\n', stdout);
    std::fflush(stdout);
  }
  if (file_) {
    file_->line(text);
    file_->flush();
  } else {
    pending_.push_back(text);
  }
}

void RunLog::flush() {
  if (file_) file_->flush();
}

}  // namespace hpmseis::app
