// Outputs appear whole or not at all: files are written beside their destination and renamed into place, and
// output folders are built in a hidden staging folder that is renamed into place only when complete.
#pragma once

#include <filesystem>
#include <string>

namespace noisevo::io {

// Writes `content` to `path` atomically (temporary file in the same folder, flushed, then renamed). Throws
// InputError naming the path when it cannot be written.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& content);

// Hidden temporary files of WriteFileAtomic (".NAME.tmp-PID-N") in `dir` left by a process that was killed
// (kill -9, power loss): removed when their process is gone from this machine or they are older than 10 minutes
// (a write takes milliseconds), so a live writer sharing the folder (another shard) is never disturbed.
void RemoveOrphanedTemporaries(const std::filesystem::path& dir);
// The staging folders of `destination` (".NAME.partial-PID-N", ".NAME.old-PID-N") whose process is gone: what a
// killed StagedDirectory leaves. A live run's are never touched (however long it runs).
void RemoveOrphanedStaging(const std::filesystem::path& destination);

// A folder that becomes `destination` only on Commit(). Until then everything is written under path(); if the
// object is destroyed uncommitted (an exception, a failure), the staging folder is removed and `destination`
// is untouched.
class StagedDirectory {
 public:
  // Throws InputError when `destination` exists and is neither empty nor a folder this program wrote (one
  // holding `marker_file`), so a mistyped --out never replaces someone's data.
  StagedDirectory(std::filesystem::path destination, std::string marker_file);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::filesystem::path& path() const { return staging_; }
  void Commit();

 private:
  std::filesystem::path destination_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace noisevo::io
