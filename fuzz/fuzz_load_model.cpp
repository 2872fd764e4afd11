// load_model on arbitrary bytes. A model file ends in a checksum of all
// bytes before it, so nearly every mutation of a whole file stops at the
// checksum test. Inputs are therefore read two ways, chosen by bit 0 of the
// first byte: as the whole file (the framing: magic, version, sizes,
// checksum), or as a payload that the target frames with a valid header and
// checksum (model_file.hpp), so that the mutations reach the payload's
// parser; bit 1 picks the version the frame announces (1 or the current),
// since both payload layouts are read.
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz_input.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/model_file.hpp"

namespace {

void put_u32(std::string* out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>(v >> (8 * i)));
}
void put_u64(std::string* out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>(v >> (8 * i)));
}

// FNV-1a, 64 bit: the checksum model_file.hpp specifies.
std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::string file;
  if (data[0] & 1) {
    file = rest;
  } else {
    file = "SRNETMDL";
    put_u32(&file, (data[0] & 2) ? 1u : spatialrel::ModelFile::kFormatVersion);
    put_u32(&file, 0);
    put_u64(&file, rest.size());
    file += rest;
    put_u64(&file, fnv1a(file));
  }
  const std::string path = spatialrel::fuzz::write_input(reinterpret_cast<const std::uint8_t*>(file.data()),
                                                         file.size(), ".srm");
  try {
    const spatialrel::ModelFile model = spatialrel::load_model(path);
    // A model that loads is usable: its parameters fit its architecture.
    if (model.network.parameter_count() != model.network.parameters().size()) __builtin_trap();
  } catch (const spatialrel::Error& e) {
    if (e.kind() == spatialrel::ErrorKind::kInternal) throw;
  }
  return 0;
}
