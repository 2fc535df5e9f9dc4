#include "tools/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <fstream>

#include "tools/io/input_error.h"

namespace noisevo::io {
namespace fs = std::filesystem;

namespace {
// ".NAME.TAG-UNIQUE": a hidden sibling name. (Built with append: GCC 12 warns falsely on "." + std::string.)
std::string HiddenSibling(const fs::path& p, const char* tag);

// Unique within this machine: process id and a per-process counter.
std::string Unique() {
  static std::atomic<unsigned> counter{0};
  return std::to_string(::getpid()) + "-" + std::to_string(counter++);
}
std::string HiddenSibling(const fs::path& p, const char* tag) {
  std::string name(".");
  name.append(p.filename().string()).append(tag).append(Unique());
  return name;
}

// Whether the process whose id a hidden sibling's UNIQUE starts with is gone from this machine.
bool WriterIsGone(const std::string& name, size_t tag_end) {
  const long pid = std::strtol(name.c_str() + tag_end, nullptr, 10);
  return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

void RemoveOrphanedTemporaries(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const size_t tag = name.find(".tmp-");
    if (name.empty() || name[0] != '.' || tag == std::string::npos) continue;
    std::error_code age_ec;
    const auto age = fs::file_time_type::clock::now() - fs::last_write_time(entry.path(), age_ec);
    if (WriterIsGone(name, tag + 5) || (!age_ec && age > std::chrono::minutes(10))) fs::remove(entry.path(), ec);
  }
}

void RemoveOrphanedStaging(const fs::path& destination) {
  const fs::path parent = destination.has_parent_path() ? destination.parent_path() : fs::path(".");
  const std::string prefix = "." + destination.filename().string();
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    for (const char* tag : {".partial-", ".old-"}) {
      const std::string t = tag;
      if (name.compare(prefix.size(), t.size(), t) == 0 && WriterIsGone(name, prefix.size() + t.size())) {
        std::error_code rm_ec;
        fs::remove_all(entry.path(), rm_ec);
      }
    }
  }
}

void WriteFileAtomic(const fs::path& path, const std::string& content) {
  std::error_code is_dir_ec;
  if (fs::is_directory(path, is_dir_ec))
    throw InputError(path.string() + ": is a folder; give the path of a file to write");
  const fs::path tmp = path.parent_path() / HiddenSibling(path, ".tmp-");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot be written (folder missing or not writable)");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(path.string() + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();  // before remove() reuses ec (it once said "Success")
    fs::remove(tmp, ec);
    throw InputError(path.string() + ": cannot be replaced: " + why);
  }
}

StagedDirectory::StagedDirectory(fs::path destination, std::string marker_file)
    : destination_(std::move(destination)) {
  if (destination_.filename().empty()) destination_ = destination_.parent_path();
  std::error_code ec;
  if (fs::exists(destination_, ec)) {
    const bool ours = fs::is_directory(destination_) &&
                      (fs::is_empty(destination_) || fs::exists(destination_ / marker_file));
    if (!ours)
      throw InputError(destination_.string() + ": exists and is not an output folder of noisevo (no " +
                       marker_file + "); choose another --out");
  }
  const fs::path parent = destination_.has_parent_path() ? destination_.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string() + ": cannot create folder: " + ec.message());
  RemoveOrphanedStaging(destination_);  // a killed run's (kill -9): its process is gone
  staging_ = parent / HiddenSibling(destination_, ".partial-");
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    throw InputError(staging_.string() + ": cannot create folder: " + ec.message());
}

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedDirectory::Commit() {
  std::error_code ec;
  fs::path old;
  if (fs::exists(destination_)) {
    old = destination_.parent_path() / HiddenSibling(destination_, ".old-");
    fs::rename(destination_, old, ec);
    if (ec) throw InputError(destination_.string() + ": cannot be replaced: " + ec.message());
  }
  fs::rename(staging_, destination_, ec);
  if (ec) {
    const std::string why = ec.message();
    if (!old.empty()) fs::rename(old, destination_, ec);
    throw InputError(destination_.string() + ": cannot be written: " + why);
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace noisevo::io
