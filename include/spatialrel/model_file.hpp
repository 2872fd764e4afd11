// Model files: a trained metric network with everything needed to use it or
// to resume its training.
//
// Format (version 3, all numbers little-endian):
//   "SRNETMDL" magic (8 bytes), u32 format version, u32 reserved (0),
//   u64 payload size, payload, u64 FNV-1a-64 checksum of all bytes before it.
//   The payload holds, in order: the architecture (resolution, views,
//   channels, input normalisation, both layer lists), the projection options
//   the network was trained with (typed: depth bias, extent quantum, the
//   gradient kernel and its settings, empty threshold, image-axis gain,
//   whether the normalisation is differentiated, the metric span), a key/value block of
//   free-form settings (strings), the training metadata, the moving distance
//   mean, the weights (float32) and, optionally, the optimiser's options and
//   state. Version 1 files (no typed projection block; the projection's
//   depth bias and extent quantum as the settings "projection.depth_bias" and
//   "projection.extent_quantum") and version 2 files (no metric span: each
//   scene at its own scale) are still read.
// Loading checks the magic, the version, the sizes (before allocating), the
// checksum, the architecture and that the weights fit it; any failure
// raises FormatError (IoError for an unreadable file) naming the file.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "spatialrel/network.hpp"
#include "spatialrel/optimizer.hpp"
#include "spatialrel/projection.hpp"

namespace spatialrel {

struct TrainingMetadata {
  std::string dataset;           // free text, e.g. the dataset root's name
  std::uint64_t iterations = 0;  // training steps done
  std::uint64_t seed = 0;        // the training run's seed
};

struct ModelFile {
  static constexpr std::uint32_t kFormatVersion = 3;

  Network network;
  // Free-form key/value settings, e.g. "training.loss" -> "softmax". Keys and
  // values are arbitrary strings (at most 1 MiB each).
  std::map<std::string, std::string> settings;
  TrainingMetadata training;
  std::optional<Optimizer> optimizer;
  // The projection the network was trained with. Evaluation and imitation
  // project with these settings (the imitator may change only the backward
  // pass's: kernel, image-axis gain, normalisation); its resolution must be
  // the network's (save_model checks).
  ProjectionOptions projection;
};

// Writes through a temporary file renamed over `path` (never a half-written
// file). Throws IoError, DataError when the projection options are invalid or
// their resolution differs from the network's.
void save_model(const std::string& path, const ModelFile& model);

// Throws IoError / FormatError with what() = "path: problem".
ModelFile load_model(const std::string& path);
// The same, and FormatError unless the file's architecture equals `expected`.
ModelFile load_model(const std::string& path, const NetworkArchitecture& expected);

}  // namespace spatialrel
