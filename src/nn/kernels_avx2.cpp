// The network kernels compiled for the "avx2" target (flags set in
// src/nn/CMakeLists.txt); see kernels_impl.hpp.
#define SPATIALREL_NN_ISA_NS isa_avx2
#define SPATIALREL_NN_ISA_NAME "avx2"
#define SPATIALREL_NN_VEC_BYTES 32
#define SPATIALREL_NN_CONV_RP 2
#define SPATIALREL_NN_WG_RC 2
#define SPATIALREL_NN_WG_ACC 12

#include "nn/kernels_impl.hpp"
