#include "io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace immerse {

AtomicFile::AtomicFile(std::string target) : target_(std::move(target)) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::absolute(target_).parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw OutputError(target_, "directory does not exist");
  if (fs::is_directory(target_, ec)) throw OutputError(target_, "is a directory");
  if (access(dir.c_str(), W_OK) != 0) throw OutputError(target_, "directory is not writable");
  const fs::path t(target_);
  temp_ = (t.parent_path() / ("." + t.filename().string() + ".tmp-" + std::to_string(getpid())))
              .string();
}

AtomicFile::~AtomicFile() {
  if (!done_) std::remove(temp_.c_str());
}

void AtomicFile::commit() {
  if (std::rename(temp_.c_str(), target_.c_str()) != 0)
    throw OutputError(target_, std::string("cannot rename temporary file: ") + std::strerror(errno));
  done_ = true;
}

}  // namespace immerse
