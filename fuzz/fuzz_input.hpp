// Shared by the fuzz targets: the library's readers take paths (they check a
// file's size against its header before reading), so each input is written
// to a file first. The file lives in a folder of its own per process, on
// /dev/shm when there is one, so that an execution costs a write to memory.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace spatialrel::fuzz {

inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path d = base / ("spatialrel-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    // Removed at exit; a crash leaves it behind, which is where the input is wanted anyway.
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(scratch_dir(), ignored);
    });
    return d;
  }();
  return dir;
}

// Writes `size` bytes to scratch_dir()/input<extension> and returns its path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  const std::string path = (scratch_dir() / ("input" + extension)).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();  // the harness, not the library, is broken
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

}  // namespace spatialrel::fuzz
