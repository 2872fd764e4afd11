// load_scene on arbitrary bytes, one target per PCD encoding: the target
// built with SPATIALREL_FUZZ_PCD_DATA="binary" (say) keeps only inputs whose
// DATA line names that encoding, so each encoding's reader gets its own
// million executions instead of sharing them with whichever the mutations
// favour. Any exception other than spatialrel::Error, any sanitizer report,
// leak or hang is a finding.
#include <cstdint>
#include <string>

#include "fuzz_input.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"

#ifndef SPATIALREL_FUZZ_PCD_DATA
#error "SPATIALREL_FUZZ_PCD_DATA must name the PCD encoding of this target"
#endif

namespace {

// The encoding named on the input's DATA line, or "" when it has none.
std::string data_encoding(const std::string& bytes) {
  std::size_t at = 0;
  while (at < bytes.size()) {
    const std::size_t end = bytes.find('\n', at);
    const std::string line = bytes.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (line.compare(0, 5, "DATA ") == 0) {
      std::string word = line.substr(5);
      while (!word.empty() && (word.back() == '\r' || word.back() == ' ')) word.pop_back();
      return word;
    }
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return "";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  // Inputs of another encoding are left out of this target's corpus (-1).
  // The header up to DATA is still fuzzed: only its last line is fixed.
  if (data_encoding(bytes) != SPATIALREL_FUZZ_PCD_DATA) return -1;
  const std::string path = spatialrel::fuzz::write_input(data, size, ".pcd");
  spatialrel::Scene scene;
  try {
    scene = spatialrel::load_scene(path);
  } catch (const spatialrel::Error& e) {
    if (e.kind() == spatialrel::ErrorKind::kInternal) throw;  // a broken invariant is a finding
    return 0;
  }
  // What load_scene returns must be a valid scene: validate() throwing here
  // escapes the target and is reported as a crash.
  scene.validate(path);
  return 0;
}
