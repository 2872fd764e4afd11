// The network kernels compiled for the "avx512" target (flags set in
// src/nn/CMakeLists.txt); see kernels_impl.hpp.
#define SPATIALREL_NN_ISA_NS isa_avx512
#define SPATIALREL_NN_ISA_NAME "avx512"
#define SPATIALREL_NN_VEC_BYTES 64
#define SPATIALREL_NN_CONV_RP 4
#define SPATIALREL_NN_WG_RC 4
#define SPATIALREL_NN_WG_ACC 24

#include "nn/kernels_impl.hpp"
