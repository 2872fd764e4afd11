// Writing output files so that a failed run never leaves a half-written one:
// everything is written to a temporary file in the destination's folder and
// renamed over the destination only once it is complete (rename(2) is atomic
// within one file system).
#pragma once

#include <string>

namespace spatialrel::core {

class AtomicFile {
 public:
  // Chooses a fresh temporary name beside `path`. Throws IoError when the
  // destination's folder does not exist or `path` names a directory.
  explicit AtomicFile(std::string path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  // Removes the temporary file unless commit() succeeded.
  ~AtomicFile();

  // Where the writer should put the bytes. Its extension is the
  // destination's, for writers that pick the format from the name.
  const std::string& temp_path() const { return temp_path_; }
  const std::string& path() const { return path_; }

  // Renames the temporary file over the destination. Throws IoError.
  void commit();

 private:
  std::string path_;
  std::string temp_path_;
  bool committed_ = false;
};

// Writes `bytes` to `path` through an AtomicFile. Throws IoError.
void write_file_atomically(const std::string& path, const std::string& bytes);

// Reads a whole file, refusing directories and files over `max_bytes`.
std::string read_file(const std::string& path, std::size_t max_bytes);

// Throws IoError unless `path` names an existing, readable regular file.
void require_regular_file(const std::string& path);

}  // namespace spatialrel::core
