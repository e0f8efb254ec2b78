// Crash-safe output: write to a temporary file beside the target, flush it to
// disk (unless not durable: NativeMeta::durable), rename over the target
// only when complete. A failed or killed run
// leaves no partial file at the output path, and a previous file there stays
// intact until the rename. SIGINT/SIGTERM/SIGHUP remove the temporary too
// (SIGKILL cannot be caught: the hidden ".NAME.tmp-PID" file may then remain,
// never the output).
#pragma once
#include <string>

namespace immerse {

// The hidden temporary beside `target`: ".NAME.tmp-PID" in the same folder
// (same file system, so the final rename is atomic).
std::string temp_path_for(const std::string& target);

// Removes the temporaries of `target` (files or directories ".NAME.tmp-PID",
// with or without a suffix) left by processes that no longer exist, as a
// SIGKILL leaves them. A live process's temporary is never touched. PIDs are
// those of this machine: a folder shared with other hosts is not supported.
void remove_stale_temporaries(const std::string& target);

// Flushes the file at `path` to the disk: fsync, or with `data_only`
// fdatasync (what was written so far, so that a commit later has less to
// wait for); false, with errno set, when it cannot be opened or flushed.
bool flush_to_disk(const std::string& path, bool data_only = false);

class AtomicFile {
public:
  // `suffix` ends the temporary's name, for writers that pick the format by
  // extension (the Gmsh SDK). Removes stale temporaries of `target` first.
  // `durable`: commit() flushes the temporary to the disk before the rename.
  explicit AtomicFile(std::string target, const std::string& suffix = "", bool durable = true);
  ~AtomicFile();  // removes the temporary if commit() was not reached
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& temp_path() const { return temp_; }
  const std::string& target() const { return target_; }
  void commit();  // fsync temp (when durable), rename temp -> target

private:
  std::string target_, temp_;
  bool durable_ = true;
  bool done_ = false;
};

}  // namespace immerse
