#include "tools/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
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

}  // namespace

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
