#include "core/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <system_error>

#include <unistd.h>

#include "spatialrel/error.hpp"

namespace spatialrel::core {
namespace fs = std::filesystem;

namespace {
std::string unique_suffix() {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  std::ostringstream s;
  s << ".tmp-" << ::getpid() << "-" << counter++ << "-" << std::hex << rd();
  return s.str();
}
}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (path_.empty()) throw IoError(path_, "empty output file name");
  const fs::path p(path_);
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw IoError(path_, "is a directory, expected a file name");
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) {
    throw IoError(path_, "output folder '" + dir.string() + "' does not exist");
  }
  // Keep the extension last so that extension-driven writers still work.
  temp_path_ = (dir / (p.stem().string() + unique_suffix() + p.extension().string())).string();
}

AtomicFile::~AtomicFile() {
  if (!committed_) std::remove(temp_path_.c_str());
}

void AtomicFile::commit() {
  std::error_code ec;
  if (!fs::is_regular_file(temp_path_, ec)) {
    throw IoError(path_, "nothing was written (temporary file missing)");
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    throw IoError(path_, std::string("cannot replace the file: ") + std::strerror(errno));
  }
  committed_ = true;
}

namespace {
// Writes `bytes` to `temp`; errors name `path`, the file the user asked for.
void write_bytes(const std::string& temp, const std::string& path, const std::string& bytes) {
  std::ofstream out(temp, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(path, std::string("cannot create the file: ") + std::strerror(errno));
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw IoError(path, "write failed (disk full?)");
}
}  // namespace

void write_file_atomically(const std::string& path, const std::string& bytes) {
  AtomicFile file(path);
  write_bytes(file.temp_path(), path, bytes);
  file.commit();
}

AtomicFileSet::AtomicFileSet(std::string dir) : dir_(std::move(dir)) {
  if (dir_.empty()) throw IoError(dir_, "empty output folder name");
  std::error_code ec;
  for (fs::path p = fs::absolute(dir_, ec); !ec && !p.empty() && !fs::exists(p, ec);
       p = p.parent_path()) {
    created_.push_back(p.string());
    if (p == p.root_path()) break;
  }
  if (!created_.empty()) {
    fs::create_directories(dir_, ec);
    if (ec) {
      for (const std::string& p : created_) fs::remove(p, ec);
      throw IoError(dir_, "cannot create the output folder: " + ec.message());
    }
  }
  if (!fs::is_directory(dir_, ec)) throw IoError(dir_, "exists and is not a folder");
}

AtomicFileSet::~AtomicFileSet() {
  if (committed_) return;
  std::error_code ec;
  // In a folder of its own the set may also take back what commit() had
  // already renamed into place; in an existing folder such a file has
  // replaced an older one, which is gone either way.
  if (!created_.empty()) {
    for (const auto& f : files_) fs::remove(f->path(), ec);
  }
  files_.clear();  // removes the temporary files
  // fs::remove takes a folder only when it is empty: never anything else.
  for (const std::string& p : created_) fs::remove(p, ec);
}

std::string AtomicFileSet::stage(const std::string& name) {
  files_.push_back(std::make_unique<AtomicFile>((fs::path(dir_) / name).string()));
  return files_.back()->temp_path();
}

void AtomicFileSet::write(const std::string& name, const std::string& bytes) {
  const std::string temp = stage(name);
  write_bytes(temp, files_.back()->path(), bytes);
}

std::vector<std::string> AtomicFileSet::paths() const {
  std::vector<std::string> out;
  for (const auto& f : files_) out.push_back(f->path());
  return out;
}

void AtomicFileSet::commit() {
  for (const auto& f : files_) f->commit();
  committed_ = true;
}

void require_regular_file(const std::string& path) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw IoError(path, "no such file");
  if (fs::is_directory(status)) throw IoError(path, "is a directory, expected a file");
  if (!fs::is_regular_file(status)) throw IoError(path, "is not a regular file");
  if (::access(path.c_str(), R_OK) != 0) throw IoError(path, "not readable (permission denied)");
}

std::string read_file(const std::string& path, std::size_t max_bytes) {
  require_regular_file(path);
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw IoError(path, "cannot determine the file size");
  if (size > max_bytes) {
    throw FormatError(path, "file is " + std::to_string(size) + " bytes, more than the limit of " +
                                std::to_string(max_bytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, std::string("cannot open: ") + std::strerror(errno));
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in.gcount()) != size) throw IoError(path, "read failed");
  return bytes;
}

}  // namespace spatialrel::core
