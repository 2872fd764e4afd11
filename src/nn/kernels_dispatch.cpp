// Run-time choice of the kernel tables (see kernels.hpp, amx.hpp) and weight
// packing.
#include <cstdlib>
#include <cstring>
#include <string>

#if defined(SPATIALREL_NN_X86_KERNELS)
#include <cpuid.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "nn/amx.hpp"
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
namespace isa_amx {
const AmxKernels& table();
}
#endif
#undef SPATIALREL_NN_DECLARE_ISA

namespace {

#if defined(SPATIALREL_NN_X86_KERNELS) && (defined(__GNUC__) || defined(__clang__))
// AMX needs more than the CPUID bits: the operating system must enable the
// tile state in XCR0 (bits 17 XTILECFG and 18 XTILEDATA), and Linux hands
// the 8 KiB of tile data only to processes that ask for it
// (Documentation/arch/x86/xstate.rst). Without the permission the first
// tile instruction kills the process with SIGILL.
bool amx_usable() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (__get_cpuid_count(7, 0, &eax, &ebx, &ecx, &edx) == 0) return false;
  const bool amx_bf16 = (edx >> 22) & 1u, amx_tile = (edx >> 24) & 1u;
  if (!amx_bf16 || !amx_tile || eax < 1) return false;
  unsigned eax1 = 0, ebx1 = 0, ecx1 = 0, edx1 = 0;
  __get_cpuid_count(7, 1, &eax1, &ebx1, &ecx1, &edx1);
  const bool avx512_bf16 = (eax1 >> 5) & 1u;
  if (!avx512_bf16) return false;
  unsigned leaf1[4] = {0, 0, 0, 0};
  __get_cpuid(1, &leaf1[0], &leaf1[1], &leaf1[2], &leaf1[3]);
  if (((leaf1[2] >> 27) & 1u) == 0) return false;  // no OSXSAVE: XCR0 unreadable
  unsigned xcr0_lo = 0, xcr0_hi = 0;
  __asm__ volatile("xgetbv" : "=a"(xcr0_lo), "=d"(xcr0_hi) : "c"(0));
  const unsigned tile_state = (1u << 17) | (1u << 18);
  if ((xcr0_lo & tile_state) != tile_state) return false;
  // ARCH_REQ_XCOMP_PERM = 0x1023, XFEATURE_XTILEDATA = 18. The permission
  // is the process's (all its threads); asked for once (a function-local
  // static is initialised thread-safely).
  static const bool granted = syscall(SYS_arch_prctl, 0x1023, 18) == 0;
  return granted;
}
#endif

Isa best_isa() {
  const Isa limit = isa_limit(std::getenv("SPATIALREL_ISA"));
  for (Isa isa : {Isa::kAvx512, Isa::kAvx2}) {
    if (static_cast<int>(isa) <= static_cast<int>(limit) && cpu_supports(isa)) return isa;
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
  return isa != Isa::kAmx && cpu_supports(isa) ? &table<Scalar>(isa) : nullptr;
}

Isa isa_limit(const char* value) {
  if (value == nullptr) return Isa::kAmx;
  const std::string s(value);
  if (s == "generic") return Isa::kGeneric;
  if (s == "avx2") return Isa::kAvx2;
  if (s == "avx512") return Isa::kAvx512;
  return Isa::kAmx;
}

bool cpu_supports(Isa isa) {
#if defined(SPATIALREL_NN_X86_KERNELS) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
                      __builtin_cpu_supports("fma");
  switch (isa) {
    case Isa::kGeneric: return true;
    case Isa::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::kAvx512: return avx512;
    case Isa::kAmx: return avx512 && amx_usable();
  }
  return false;
#else
  return isa == Isa::kGeneric;
#endif
}

const AmxKernels* amx_kernels() {
  static const AmxKernels* chosen = [] {
    const AmxKernels* t = nullptr;
#ifdef SPATIALREL_NN_X86_KERNELS
    if (isa_limit(std::getenv("SPATIALREL_ISA")) == Isa::kAmx && cpu_supports(Isa::kAmx))
      t = &isa_amx::table();
#endif
    return t;
  }();
  return chosen;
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
