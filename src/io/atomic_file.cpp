#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace immerse {
namespace {

// The temporary being written, for the signal handler. One at a time: outputs
// are written one after another. (The only process-wide state in immerse,
// as a signal handler has no other way to know what to remove.)
std::atomic<const char*> g_temp{nullptr};

extern "C" void remove_temp_and_reraise(int sig) {
  if (const char* p = g_temp.load()) unlink(p);  // async-signal-safe
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_handlers() {
  static const bool once = [] {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, remove_temp_and_reraise);
    return true;
  }();
  (void)once;
}

}  // namespace

std::string temp_path_for(const std::string& target) {
  const std::filesystem::path t(target);
  std::string name = ".";
  name += t.filename().string();
  name += ".tmp-";
  name += std::to_string(getpid());
  return (t.parent_path() / name).string();
}

void remove_stale_temporaries(const std::string& target) {
  namespace fs = std::filesystem;
  const fs::path t(target);
  std::string prefix = ".";  // built by +=: GCC 12 warns (falsely) on "." + string
  prefix += t.filename().string();
  prefix += ".tmp-";
  std::error_code ec;
  const fs::path dir = t.parent_path().empty() ? fs::path(".") : t.parent_path();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    // The PID, then nothing or a suffix starting with '.'.
    std::size_t i = prefix.size();
    long pid = 0;
    while (i < name.size() && i < prefix.size() + 10 && std::isdigit(static_cast<unsigned char>(name[i])))
      pid = 10 * pid + (name[i++] - '0');
    if (i == prefix.size() || (i < name.size() && name[i] != '.') || pid <= 0 || pid == getpid()) continue;
    if (kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

AtomicFile::AtomicFile(std::string target, const std::string& suffix, bool durable)
    : target_(std::move(target)), durable_(durable) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::absolute(target_).parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw OutputError(target_, "directory does not exist");
  if (fs::is_directory(target_, ec)) throw OutputError(target_, "is a directory");
  if (access(dir.c_str(), W_OK) != 0) throw OutputError(target_, "directory is not writable");
  remove_stale_temporaries(target_);
  temp_ = temp_path_for(target_) + suffix;
  install_handlers();
  g_temp.store(temp_.c_str());
}

AtomicFile::~AtomicFile() {
  const char* mine = temp_.c_str();
  g_temp.compare_exchange_strong(mine, nullptr);
  if (!done_) std::remove(temp_.c_str());
}

bool flush_to_disk(const std::string& path, bool data_only) {
  const int fd = open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool ok = (data_only ? fdatasync(fd) : fsync(fd)) == 0;
  const int err = errno;
  close(fd);
  errno = err;
  return ok;
}

void AtomicFile::commit() {
  // Flush the data before the rename makes it visible, so a power loss
  // cannot leave a truncated file under the final name.
  if (durable_ && !flush_to_disk(temp_))
    throw OutputError(target_, std::string("cannot flush temporary file: ") + std::strerror(errno));
  if (std::rename(temp_.c_str(), target_.c_str()) != 0)
    throw OutputError(target_, std::string("cannot rename temporary file: ") + std::strerror(errno));
  done_ = true;
}

}  // namespace immerse
