// Run-time choice of the kernel table (see kernels.hpp) and weight packing.
#include <cstdlib>
#include <cstring>
#include <string>

#include "nn/kernels.hpp"

namespace spatialrel::nn {

// Defined by kernels_<isa>.cpp.
#define SPATIALREL_NN_DECLARE_ISA(ns)           \
  namespace ns {                                \
  const KernelTable<float>& table_float();      \
  const KernelTable<double>& table_double();    \
  }
SPATIALREL_NN_DECLARE_ISA(isa_generic)
#ifdef SPATIALREL_NN_X86_KERNELS  // set by src/nn/CMakeLists.txt on x86-64
SPATIALREL_NN_DECLARE_ISA(isa_avx2)
SPATIALREL_NN_DECLARE_ISA(isa_avx512)
#endif
#undef SPATIALREL_NN_DECLARE_ISA

namespace {

bool cpu_has(Isa isa) {
#if defined(SPATIALREL_NN_X86_KERNELS) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  switch (isa) {
    case Isa::kGeneric: return true;
    case Isa::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("fma");
  }
  return false;
#else
  return isa == Isa::kGeneric;
#endif
}

Isa best_isa() {
  Isa limit = Isa::kAvx512;
  if (const char* env = std::getenv("SPATIALREL_ISA")) {
    const std::string s(env);
    if (s == "generic") limit = Isa::kGeneric;
    if (s == "avx2") limit = Isa::kAvx2;
  }
  for (Isa isa : {Isa::kAvx512, Isa::kAvx2}) {
    if (static_cast<int>(isa) <= static_cast<int>(limit) && cpu_has(isa)) return isa;
  }
  return Isa::kGeneric;
}

template <typename Scalar>
const KernelTable<Scalar>& table(Isa isa);
template <>
const KernelTable<float>& table<float>(Isa isa) {
  switch (isa) {
#ifdef SPATIALREL_NN_X86_KERNELS
    case Isa::kAvx512: return isa_avx512::table_float();
    case Isa::kAvx2: return isa_avx2::table_float();
#endif
    default: return isa_generic::table_float();
  }
}
template <>
const KernelTable<double>& table<double>(Isa isa) {
  switch (isa) {
#ifdef SPATIALREL_NN_X86_KERNELS
    case Isa::kAvx512: return isa_avx512::table_double();
    case Isa::kAvx2: return isa_avx2::table_double();
#endif
    default: return isa_generic::table_double();
  }
}

}  // namespace

template <typename Scalar>
const KernelTable<Scalar>& kernels() {
  static const KernelTable<Scalar>& chosen = table<Scalar>(best_isa());
  return chosen;
}

template <typename Scalar>
const KernelTable<Scalar>* kernels_for(Isa isa) {
  return cpu_has(isa) ? &table<Scalar>(isa) : nullptr;
}

std::ptrdiff_t packed_conv_size(int co, int ci, int k) {
  const int b = conv_co_block(co);
  const std::ptrdiff_t blocks = (co + b - 1) / b;
  return blocks * ci * k * k * b;
}

template <typename Scalar>
void pack_conv_weights(const Scalar* w, int co, int ci, int k, bool flip, Scalar* packed) {
  // The convolution computed: out channels `oc`, in channels `ic`.
  const int oc = flip ? ci : co;
  const int ic = flip ? co : ci;
  const int kk = k * k;
  const int B = conv_co_block(oc);
  std::memset(packed, 0, sizeof(Scalar) * packed_conv_size(oc, ic, k));
  for (int o = 0; o < oc; ++o) {
    Scalar* block = packed + static_cast<std::ptrdiff_t>(o / B) * ic * kk * B;
    for (int i = 0; i < ic; ++i) {
      for (int t = 0; t < kk; ++t) {
        // Forward: w(o, i, t). Input gradient: w(i, o, k*k - 1 - t), the
        // kernel rotated by 180 degrees with in/out channels swapped.
        const Scalar v = flip ? w[(static_cast<std::ptrdiff_t>(i) * ci + o) * kk + (kk - 1 - t)]
                              : w[(static_cast<std::ptrdiff_t>(o) * ci + i) * kk + t];
        block[(static_cast<std::ptrdiff_t>(i) * kk + t) * B + o % B] = v;
      }
    }
  }
}

std::ptrdiff_t packed_transposed_size(int co, int ci, int k) {
  return static_cast<std::ptrdiff_t>(ci) * k * k * co_stride(co);
}

template <typename Scalar>
void pack_conv_weights_transposed(const Scalar* w, int co, int ci, int k, bool flip,
                                  Scalar* packed) {
  const int oc = flip ? ci : co;
  const int ic = flip ? co : ci;
  const int kk = k * k;
  const int stride = co_stride(oc);
  std::memset(packed, 0, sizeof(Scalar) * packed_transposed_size(oc, ic, k));
  for (int o = 0; o < oc; ++o)
    for (int i = 0; i < ic; ++i)
      for (int t = 0; t < kk; ++t) {
        const Scalar v = flip ? w[(static_cast<std::ptrdiff_t>(i) * ci + o) * kk + (kk - 1 - t)]
                              : w[(static_cast<std::ptrdiff_t>(o) * ci + i) * kk + t];
        packed[(static_cast<std::ptrdiff_t>(i) * kk + t) * stride + o] = v;
      }
}

template const KernelTable<float>& kernels<float>();
template const KernelTable<double>& kernels<double>();
template const KernelTable<float>* kernels_for<float>(Isa);
template const KernelTable<double>* kernels_for<double>(Isa);
template void pack_conv_weights<float>(const float*, int, int, int, bool, float*);
template void pack_conv_weights<double>(const double*, int, int, int, bool, double*);
template void pack_conv_weights_transposed<float>(const float*, int, int, int, bool, float*);
template void pack_conv_weights_transposed<double>(const double*, int, int, int, bool, double*);

}  // namespace spatialrel::nn
