# The metric network G_W (docs/method.md §4): layers, network, losses,
# optimisers, model files.
target_sources(spatialrel PRIVATE
  architecture.cpp
  engine.cpp
  engine_bf16.cpp
  kernels_dispatch.cpp
  kernels_generic.cpp
  layers.cpp
  loss.cpp
  model_file.cpp
  network.cpp
  optimizer.cpp)

# The kernels are compiled once per instruction set and chosen at run time
# (kernels_dispatch.cpp), so the portable default build is fast on AVX-512
# machines too. -ffp-contract=fast lets a*b+c become one FMA (ISO C++ mode
# turns contraction off by default). Source properties are directory-scoped,
# hence TARGET_DIRECTORY (the library is defined in src/).
set_source_files_properties(kernels_generic.cpp TARGET_DIRECTORY spatialrel PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=fast")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(spatialrel PRIVATE kernels_avx2.cpp kernels_avx512.cpp kernels_amx.cpp)
  # -mtune only changes instruction scheduling (1.5x on the first layer's
  # input gradient with AVX-512); each unit runs only where its ISA exists.
  set_source_files_properties(kernels_avx2.cpp TARGET_DIRECTORY spatialrel PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-mtune=haswell;-ffp-contract=fast")
  set_source_files_properties(kernels_avx512.cpp TARGET_DIRECTORY spatialrel PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-mavx512f;-mavx512dq;-mavx512bw;-mavx512vl;-mtune=icelake-server;-ffp-contract=fast")
  # The bf16 path (amx.hpp): tile instructions and the AVX-512 BF16
  # conversions; run only where kernels_dispatch.cpp found AMX. GCC 12's
  # AVX-512 headers start their "undefined" vectors with a self-assignment
  # that -Wmaybe-uninitialized reports in every inlined intrinsic.
  set_source_files_properties(kernels_amx.cpp TARGET_DIRECTORY spatialrel PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-mavx512f;-mavx512dq;-mavx512bw;-mavx512vl;-mavx512bf16;-mamx-tile;-mamx-bf16;-mtune=sapphirerapids;-ffp-contract=fast;-Wno-maybe-uninitialized")
  set_source_files_properties(kernels_dispatch.cpp TARGET_DIRECTORY spatialrel PROPERTIES
    COMPILE_DEFINITIONS "SPATIALREL_NN_X86_KERNELS")
endif()
