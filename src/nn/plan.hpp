// An architecture compiled into the stages the engine executes: each conv
// block (conv + optional ELU + optional max-pool) and each dense block
// (dense + optional ELU + optional dropout), with parameter offsets.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "nn/layers.hpp"
#include "spatialrel/network.hpp"

namespace spatialrel::nn {

struct ConvStage {
  ConvGeometry geo;  // input and output are geo.H x geo.W
  bool elu = false;
  bool pool = false;
  int out_h = 0, out_w = 0;  // after the optional pooling
  std::ptrdiff_t weight_offset = 0, bias_offset = 0;  // into the parameters
  std::ptrdiff_t packed_offset = 0, packed_flip_offset = 0;  // into packed weights
  // Which kernel computes the forward / input-gradient convolution: the
  // channel-vector one (conv_cv, transposed packing) or the direct one.
  bool cv_forward = false, cv_backward = false;
  std::ptrdiff_t arena_in = 0, arena_out = 0;  // into one image's tape arena
  std::ptrdiff_t dwt_offset = 0;  // transposed weight gradient, see kernels.hpp
};

struct DenseStage {
  int in = 0, out = 0;
  bool elu = false;
  double dropout = 0;
  std::ptrdiff_t weight_offset = 0, bias_offset = 0;
};

struct Plan {
  std::vector<ConvStage> conv;
  std::vector<DenseStage> dense;
  std::ptrdiff_t parameters = 0;
  std::ptrdiff_t packed_size = 0;
  std::ptrdiff_t arena_size = 0;      // one view image's activations
  std::ptrdiff_t scratch_size = 0;    // one backward buffer (two are used)
  std::ptrdiff_t dout_t_size = 0;     // the transposed output gradient buffer
  std::ptrdiff_t dwt_size = 0;        // all transposed conv weight gradients
  std::ptrdiff_t view_features = 0;   // outputs of one view
  int features = 0;                   // concatenated, the first dense input
};

// Whether conv_cv beats conv for a convolution with `outputs` channels on
// this geometry: conv computes geo.positions positions (garbage columns
// included) for outputs rounded up to its channel block, conv_cv the valid
// H * W positions for outputs rounded up to 16. Both run near the same
// FLOP rate (measured), so the smaller count wins; ties go to conv.
bool prefer_channel_vector(const ConvGeometry& geo, int outputs);

// Builds the plan; returns false with the reason in *why for an unusable
// architecture.
bool compile_plan(const NetworkArchitecture& arch, Plan* plan, std::string* why);

}  // namespace spatialrel::nn
