// Writing output files so that a failed run never leaves a half-written one:
// everything is written to a temporary file in the destination's folder and
// renamed over the destination only once it is complete (rename(2) is atomic
// within one file system).
#pragma once

#include <memory>
#include <string>
#include <vector>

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

// The output files of one run in one folder, committed together: each is
// written under a temporary name beside its destination, and commit()
// renames them all into place. Until then nothing of the run is visible;
// if the set is destroyed uncommitted (an exception while writing), the
// temporary files are removed, and so are the folders the set created,
// with any file already renamed into them, so that a failed run leaves no
// output folder behind.
class AtomicFileSet {
 public:
  // Creates `dir` and its missing parents. Throws IoError when it cannot.
  explicit AtomicFileSet(std::string dir);
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;
  ~AtomicFileSet();

  // Adds the file `name` of the folder and returns the temporary path to
  // write it to (with the destination's extension). Throws IoError.
  std::string stage(const std::string& name);
  // Adds the file `name` with the content `bytes`. Throws IoError naming the
  // destination.
  void write(const std::string& name, const std::string& bytes);

  const std::string& dir() const { return dir_; }
  // The destinations, in the order they were added.
  std::vector<std::string> paths() const;

  // Renames every file into place, in the order they were added. Throws
  // IoError naming the file that could not be renamed.
  void commit();

 private:
  std::string dir_;
  std::vector<std::string> created_;  // folders this set made, innermost first
  std::vector<std::unique_ptr<AtomicFile>> files_;
  bool committed_ = false;
};

// Reads a whole file, refusing directories and files over `max_bytes`.
std::string read_file(const std::string& path, std::size_t max_bytes);

// Throws IoError unless `path` names an existing, readable regular file.
void require_regular_file(const std::string& path);

}  // namespace spatialrel::core
