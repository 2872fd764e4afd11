#include "nn/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <thread>
#include <type_traits>

#include "core/random.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel::nn {

namespace {

// Runs fn(c0, c1) over channel ranges, split over the OpenMP team when
// `parallel`.
template <typename Fn>
void for_channels(bool parallel, int channels, const Fn& fn) {
  if (!parallel || channels < 2) {
    fn(0, channels);
    return;
  }
#pragma omp parallel for schedule(static)
  for (int c = 0; c < channels; ++c) fn(c, c + 1);
}

// Channel range [c0, c1) of a layout, as a layout of its own.
PlaneLayout shifted(PlaneLayout l, int c0) {
  l.offset += c0 * l.plane;
  return l;
}

// True when the other processes leave the cores to us: the 1-minute load
// average (which counts our own busy threads too) is below the core count
// plus a half. Read per call, no cached state.
bool machine_is_quiet() {
  double load[1];
  if (getloadavg(load, 1) != 1) return true;
  const unsigned cores = std::thread::hardware_concurrency();
  return load[0] < (cores > 0 ? cores : 1) + 0.5;
}

}  // namespace

// How many of `images` go to the threads whole (one image per thread at a
// time, no synchronisation inside); the rest (fewer than the threads) run
// one after another with each convolution split over the threads. Batch 1
// (3 views, 2 threads): two views side by side, then the third split.
//
// Splitting costs two barriers per layer. On a quiet machine that is cheap
// and batch 1 gains ~20 %; when other processes compete for the cores, a
// preempted thread stalls every barrier for a scheduler time slice and the
// split pass becomes several times slower than giving the last image to
// one thread. kAuto therefore splits only on a quiet machine, and only for
// passes without weight gradients (so training's summation order, and with
// it exact resumption, never depends on the load).
template <typename S>
std::ptrdiff_t Engine<S>::whole_images(std::ptrdiff_t images, bool weight_gradients) const {
  const int threads = omp_get_max_threads();
  // One thread: every image whole, one after another (the trainer runs its
  // gradient blocks so, one thread each).
  if (threads <= 1) return images;
  const std::ptrdiff_t even = images / threads * threads;
  if (even == images) return images;
  bool split = true;
  if (split_ == SplitPolicy::kNever) split = false;
  if (split_ == SplitPolicy::kAuto && !weight_gradients) split = machine_is_quiet();
  return split ? even : images;
}

template <typename S>
Engine<S>::Engine(const NetworkArchitecture& arch) : arch_(arch) {
  std::string why;
  if (!compile_plan(arch_, &plan_, &why)) throw OptionsError("network architecture: " + why);
  params_ = Vec::Zero(plan_.parameters);
  packed_.assign(plan_.packed_size, S(0));
  if constexpr (std::is_same_v<S, float>) set_amx_kernels(amx_kernels());
}

template <typename S>
Precision Engine<S>::effective(Precision requested) const {
  return requested == Precision::kBf16 && amx_ != nullptr ? Precision::kBf16 : Precision::kFp32;
}

template <typename S>
void Engine<S>::set_amx_kernels(const AmxKernels* kernels) {
  if constexpr (std::is_same_v<S, float>) {
    amx_ = kernels;
    if (amx_ != nullptr && bf16_.empty()) {
      bf16_ = Bf16Path(arch_, plan_);
      bf16_.set_parameters(params_.data());
    }
  } else {
    (void)kernels;  // bf16 is a float-engine path
  }
}

template <typename S>
void Engine<S>::set_parameters(const Vec& p) {
  SPATIALREL_CHECK(p.size() == plan_.parameters, "parameter vector of the wrong size");
  params_ = p;
  for (const ConvStage& s : plan_.conv) {
    const ConvGeometry& g = s.geo;
    const S* w = params_.data() + s.weight_offset;
    if (s.cv_forward) {
      pack_conv_weights_transposed(w, g.co, g.ci, g.k, false, packed_.data() + s.packed_offset);
    } else {
      pack_conv_weights(w, g.co, g.ci, g.k, false, packed_.data() + s.packed_offset);
    }
    if (s.cv_backward) {
      pack_conv_weights_transposed(w, g.co, g.ci, g.k, true, packed_.data() + s.packed_flip_offset);
    } else {
      pack_conv_weights(w, g.co, g.ci, g.k, true, packed_.data() + s.packed_flip_offset);
    }
  }
  if constexpr (std::is_same_v<S, float>) {
    if (amx_ != nullptr) bf16_.set_parameters(params_.data());
  }
}

template <typename S>
void Engine<S>::initialize(std::uint64_t seed) {
  core::Random rng(seed);
  Vec p = Vec::Zero(plan_.parameters);
  // He-style initialisation with the reference code's factor: N(0, 2.1 / fan_in).
  auto fill = [&](std::ptrdiff_t offset, std::ptrdiff_t count, double fan_in) {
    const double sd = std::sqrt(2.1 / fan_in);
    for (std::ptrdiff_t i = 0; i < count; ++i) p[offset + i] = static_cast<S>(sd * rng.gaussian());
  };
  for (const ConvStage& s : plan_.conv) {
    const ConvGeometry& g = s.geo;
    fill(s.weight_offset, s.bias_offset - s.weight_offset, double(g.ci) * g.k * g.k);
  }
  for (const DenseStage& d : plan_.dense) fill(d.weight_offset, d.bias_offset - d.weight_offset, d.in);
  set_parameters(p);
}

template <typename S>
void Engine<S>::forward_image(const S* raw, S* arena, S* features, bool parallel) const {
  const KernelTable<S>& K = kernels<S>();
  const int R = arch_.resolution;
  const std::size_t L = plan_.conv.size();
  {
    // Normalise (docs/method.md §2). The SAME border is 0 in the normalised
    // image, as when TensorFlow/PyTorch pad the network's input tensor.
    const ConvGeometry& g = plan_.conv[0].geo;
    S* in = arena + plan_.conv[0].arena_in;
    std::fill_n(in, g.ci * g.in_plane, S(0));
    const PlaneLayout li = g.input_layout();
    const S scale = static_cast<S>(arch_.input_scale), offset = static_cast<S>(arch_.input_offset);
    for (int c = 0; c < g.ci; ++c)
      for (int y = 0; y < R; ++y)
        for (int x = 0; x < R; ++x) in[li.at(c, y, x)] = raw[(c * R + y) * R + x] * scale + offset;
  }
  for (std::size_t l = 0; l < L; ++l) {
    const ConvStage& s = plan_.conv[l];
    const ConvGeometry& g = s.geo;
    S* out = arena + s.arena_out;
    ConvArgs<S> a;
    a.in = arena + s.arena_in;
    a.in_plane = g.in_plane;
    a.ci = g.ci;
    a.kernel = g.k;
    a.row = g.Wp;
    a.packed_w = packed_.data() + s.packed_offset;
    a.bias = params_.data() + s.bias_offset;
    a.co = g.co;
    a.out = out;
    a.out_plane = g.positions;
    a.positions = g.positions;
    a.parallel = parallel;
    a.height = g.H;
    a.width = g.W;
    (s.cv_forward ? K.conv_cv : K.conv)(a);
    S* dest;
    PlaneLayout ld;
    if (l + 1 < L) {
      const ConvStage& n = plan_.conv[l + 1];
      dest = arena + n.arena_in;
      std::fill_n(dest, n.geo.ci * n.geo.in_plane, S(0));
      ld = n.geo.input_layout();
    } else {
      dest = features;
      ld = dense_layout(s.out_h, s.out_w);
    }
    const PlaneLayout lo = g.output_layout();
    for_channels(parallel, g.co, [&](int c0, int c1) {
      if (s.elu) K.elu(out + c0 * g.positions, (c1 - c0) * g.positions);
      if (s.pool) {
        maxpool_forward(out, shifted(lo, c0), c1 - c0, g.H, g.W, dest, shifted(ld, c0));
      } else {
        copy_planes(out, shifted(lo, c0), c1 - c0, g.H, g.W, dest, shifted(ld, c0));
      }
    });
  }
}

template <typename S>
void Engine<S>::backward_image(const S* arena, const S* dfeatures, S* draw, S* dparams,
                               Scratch* scratch, bool parallel) const {
  S* scratch_a = scratch->a.data();
  S* scratch_b = scratch->b.data();
  const KernelTable<S>& K = kernels<S>();
  const int L = static_cast<int>(plan_.conv.size());
  const S* dnext = dfeatures;
  PlaneLayout ln = dense_layout(plan_.conv.back().out_h, plan_.conv.back().out_w);
  for (int l = L - 1; l >= 0; --l) {
    const ConvStage& s = plan_.conv[l];
    const ConvGeometry& g = s.geo;
    const S* y = arena + s.arena_out;
    const S* in = arena + s.arena_in;
    const bool need_din = l > 0 || draw != nullptr;
    S* dout_t = dparams != nullptr ? scratch->dout_t.data() : nullptr;
    const int stride = co_stride(g.co);
    // dL/d(conv output) in the mirrored padding (layers.hpp, dout_layout),
    // the input of the input-gradient convolution.
    S* dpad = scratch_a;
    const PlaneLayout ld = g.dout_layout(), lo = g.output_layout();
    if (need_din || !s.pool) {
      for_channels(parallel, g.co, [&](int c0, int c1) {
        std::fill_n(dpad + c0 * g.in_plane, (c1 - c0) * g.in_plane, S(0));
        if (s.pool) {
          maxpool_backward(y, shifted(lo, c0), c1 - c0, g.H, g.W, dnext, shifted(ln, c0), dpad,
                           shifted(ld, c0), s.elu);
        } else {
          copy_planes(dnext, shifted(ln, c0), c1 - c0, g.H, g.W, dpad, shifted(ld, c0));
          if (s.elu)
            elu_backward_inplace(y, shifted(lo, c0), c1 - c0, g.H, g.W, dpad, shifted(ld, c0));
        }
      });
      if (dout_t != nullptr) transpose_output_gradient(dpad, ld, g.co, g.H, g.W, dout_t);
    } else if (dout_t != nullptr) {
      // Weight gradients only (the first layer in training): pool straight
      // into the transposed layout, no padded plane and no transposition.
      std::fill_n(dout_t, g.dout_t_size(), S(0));
      const PlaneLayout lt{0, static_cast<std::ptrdiff_t>(g.W) * stride, 1, stride};
      maxpool_backward(y, lo, g.co, g.H, g.W, dnext, ln, dout_t, lt, s.elu);
    }
    if (dout_t != nullptr) {
      S* db = dparams + s.bias_offset;
      const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g.H) * g.W;
      for (std::ptrdiff_t p = 0; p < n; ++p)
        for (int c = 0; c < g.co; ++c) db[c] += dout_t[p * stride + c];
      WeightGradArgs<S> w;
      w.in = in;
      w.in_plane = g.in_plane;
      w.ci = g.ci;
      w.kernel = g.k;
      w.row = g.Wp;
      w.dout_t = dout_t;
      w.co = g.co;
      w.height = g.H;
      w.width = g.W;
      w.dwt = scratch->dwt.data() + s.dwt_offset;
      w.parallel = parallel;
      K.weight_grad(w);
    }
    if (l == 0 && draw == nullptr) break;
    // dL/d(input) = the convolution of dL/d(output) with the flipped kernel.
    ConvArgs<S> a;
    a.in = dpad;
    a.in_plane = g.in_plane;
    a.ci = g.co;
    a.kernel = g.k;
    a.row = g.Wp;
    a.packed_w = packed_.data() + s.packed_flip_offset;
    a.co = g.ci;
    a.out = scratch_b;
    a.out_plane = g.positions;
    a.positions = g.positions;
    a.parallel = parallel;
    a.height = g.H;
    a.width = g.W;
    (s.cv_backward ? K.conv_cv : K.conv)(a);
    dnext = scratch_b;
    ln = lo;
  }
  if (draw != nullptr) {
    const int R = arch_.resolution;
    const S scale = static_cast<S>(arch_.input_scale);
    for (int c = 0; c < arch_.channels_per_view; ++c)
      for (int yy = 0; yy < R; ++yy)
        for (int x = 0; x < R; ++x) draw[(c * R + yy) * R + x] = dnext[ln.at(c, yy, x)] * scale;
  }
}

template <typename S>
typename Engine<S>::Mat Engine<S>::forward(const Eigen::Ref<const Mat>& scenes, Tape* tape,
                                           const std::uint64_t* dropout_seed,
                                           Precision precision,
                                           std::ptrdiff_t dropout_column) const {
  if (!scenes.allFinite()) throw DataError("network input contains NaN or infinity");
  if (scenes.rows() != arch_.input_size()) {
    throw DataError("network input has " + std::to_string(scenes.rows()) +
                    " rows, the architecture expects " + std::to_string(arch_.input_size()));
  }
  const bool bf16 = effective(precision) == Precision::kBf16;
  const int N = static_cast<int>(scenes.cols());
  const int V = arch_.views;
  const std::ptrdiff_t M = static_cast<std::ptrdiff_t>(N) * V;
  const std::ptrdiff_t view_in = static_cast<std::ptrdiff_t>(arch_.channels_per_view) *
                                 arch_.resolution * arch_.resolution;
  Mat features(plan_.features, N);
  S* arenas = nullptr;
  std::uint8_t* images = nullptr;
  if (tape != nullptr) {
    tape->scenes = N;
    tape->precision = bf16 ? Precision::kBf16 : Precision::kFp32;
    if (bf16) {
      tape->images.resize(static_cast<std::size_t>(M * bf16_.tape_bytes()));
      images = tape->images.data();
    } else {
      // Reuse the tape's memory when it is large enough: a fresh allocation
      // of this size comes from mmap, and faulting its pages in again on
      // every training step costs several percent of the step.
      const std::ptrdiff_t needed = M * plan_.arena_size;
      if (tape->capacity < needed || tape->arenas == nullptr) {
        tape->arenas.reset();
        tape->arenas = std::unique_ptr<S[]>(new S[static_cast<std::size_t>(needed)]);
        tape->capacity = needed;
      }
      arenas = tape->arenas.get();
    }
  }
  auto run = [&](std::ptrdiff_t m, S* local, Bf16Path::Scratch* bs, bool parallel) {
    const std::ptrdiff_t n = m / V, v = m % V;
    if constexpr (std::is_same_v<S, float>) {
      if (bf16) {
        std::uint8_t* image = images;
        if (image != nullptr) {
          image += m * bf16_.tape_bytes();
        } else {
          bs->image.resize(static_cast<std::size_t>(bf16_.tape_bytes()));
          image = bs->image.data();
        }
        bf16_.forward_image(*amx_, params_.data(), scenes.col(n).data() + v * view_in, image,
                            features.col(n).data() + v * plan_.view_features, bs, parallel);
        return;
      }
    }
    (void)bs;
    S* arena = arenas != nullptr ? arenas + m * plan_.arena_size : local;
    forward_image(scenes.col(n).data() + v * view_in, arena,
                  features.col(n).data() + v * plan_.view_features, parallel);
  };
  const std::ptrdiff_t local_size = arenas != nullptr || bf16 ? 0 : plan_.arena_size;
  const std::ptrdiff_t whole = whole_images(M, false);
  if (whole > 0) {
#pragma omp parallel
    {
      std::vector<S> local(local_size);
      Bf16Path::Scratch bs;
#pragma omp for schedule(static)
      for (std::ptrdiff_t m = 0; m < whole; ++m) run(m, local.data(), &bs, false);
    }
  }
  if (whole < M) {
    std::vector<S> local(local_size);
    Bf16Path::Scratch bs;
    for (std::ptrdiff_t m = whole; m < M; ++m) run(m, local.data(), &bs, true);
  }
  if (tape != nullptr) {
    tape->features = features;
    tape->dense_out.assign(plan_.dense.size(), Mat());
    tape->masks.assign(plan_.dense.size(), Mat());
  }
  Mat x = std::move(features);
  for (std::size_t i = 0; i < plan_.dense.size(); ++i) {
    const DenseStage& d = plan_.dense[i];
    using RowMat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    Eigen::Map<const RowMat> W(params_.data() + d.weight_offset, d.out, d.in);
    Eigen::Map<const Vec> b(params_.data() + d.bias_offset, d.out);
    Mat z;
    if constexpr (std::is_same_v<S, float>) {
      if (bf16) {
        bf16_.dense_forward(*amx_, static_cast<int>(i), x, &z);
      } else {
        z = W * x;
      }
    } else {
      z = W * x;
    }
    z.colwise() += b;
    if (d.elu) elu_forward(z.data(), z.size());
    if (tape != nullptr) tape->dense_out[i] = z;
    if (dropout_seed != nullptr && d.dropout > 0) {
      // Inverted dropout: kept units are scaled by 1 / (1 - rate) so that
      // inference needs no rescaling.
      core::Random rng(*dropout_seed * 0x9E3779B97F4A7C15ULL + i);
      // One draw per unit, column-major over the whole batch: skip the
      // draws of the columns before this block.
      rng.discard(static_cast<std::uint64_t>(dropout_column) * static_cast<std::uint64_t>(d.out));
      const double keep = 1.0 - d.dropout;
      Mat mask(d.out, N);
      for (std::ptrdiff_t j = 0; j < mask.size(); ++j)
        mask.data()[j] = rng.uniform() < keep ? static_cast<S>(1.0 / keep) : S(0);
      z = z.cwiseProduct(mask);
      if (tape != nullptr) tape->masks[i] = std::move(mask);
    }
    x = std::move(z);
  }
  return x;
}

template <typename S>
void Engine<S>::backward(const Tape& tape, const Eigen::Ref<const Mat>& dembedding, Mat* dinput,
                         Vec* dparams) const {
  const int N = tape.scenes;
  const bool bf16 = tape.precision == Precision::kBf16;
  SPATIALREL_CHECK(tape.dense_out.size() == plan_.dense.size() &&
                       (bf16 ? tape.images.data() != nullptr : tape.arenas != nullptr),
                   "backward() needs the tape of a forward pass of this network");
  SPATIALREL_CHECK(!bf16 || amx_ != nullptr, "a bf16 tape needs the AMX kernels");
  if (dembedding.rows() != plan_.dense.back().out || dembedding.cols() != N) {
    throw DataError("embedding gradient has the wrong shape");
  }
  if (dparams != nullptr) SPATIALREL_CHECK(dparams->size() == plan_.parameters, "gradient size");
  Mat dx = dembedding;
  using RowMat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (int i = static_cast<int>(plan_.dense.size()) - 1; i >= 0; --i) {
    const DenseStage& d = plan_.dense[i];
    if (tape.masks[i].size() > 0) dx = dx.cwiseProduct(tape.masks[i]);
    if (d.elu) elu_backward_inplace(tape.dense_out[i].data(), dx.data(), dx.size());
    Eigen::Map<const RowMat> W(params_.data() + d.weight_offset, d.out, d.in);
    Mat input;
    if (dparams != nullptr) {
      if (i == 0) {
        input = tape.features;
      } else if (tape.masks[i - 1].size() > 0) {
        input = tape.dense_out[i - 1].cwiseProduct(tape.masks[i - 1]);
      } else {
        input = tape.dense_out[i - 1];
      }
      Eigen::Map<Vec>(dparams->data() + d.bias_offset, d.out) += dx.rowwise().sum();
    }
    Mat prev;
    if constexpr (std::is_same_v<S, float>) {
      if (bf16) {
        bf16_.dense_backward(*amx_, i, dx, input, &prev,
                             dparams != nullptr ? dparams->data() : nullptr);
        dx = std::move(prev);
        continue;
      }
    }
    if (dparams != nullptr) {
      Eigen::Map<RowMat> dW(dparams->data() + d.weight_offset, d.out, d.in);
      dW.noalias() += dx * input.transpose();
    }
    prev = W.transpose() * dx;
    dx = std::move(prev);
  }
  const int V = arch_.views;
  const std::ptrdiff_t M = static_cast<std::ptrdiff_t>(N) * V;
  const std::ptrdiff_t view_in = static_cast<std::ptrdiff_t>(arch_.channels_per_view) *
                                 arch_.resolution * arch_.resolution;
  if (dinput != nullptr) dinput->resize(arch_.input_size(), N);
  // One thread's scratch: the fp32 engine's buffers, or the bf16 path's with
  // its weight-gradient accumulators.
  struct ThreadState {
    Scratch fp32;
    Bf16Path::Scratch bf16;
    AlignedBuffer<float> acc;
    Vec grad;
    bool started = false;
  };
  auto start = [&](ThreadState* t) {
    if (t->started) return;
    t->started = true;
    if (dparams != nullptr) t->grad = Vec::Zero(plan_.parameters);
    if (bf16) {
      if constexpr (std::is_same_v<S, float>) {
        if (dparams != nullptr) {
          t->acc.resize(static_cast<std::size_t>(bf16_.accumulator_size()));
          std::fill_n(t->acc.data(), t->acc.size(), 0.f);
        }
      }
      return;
    }
    t->fp32.a.assign(plan_.scratch_size, S(0));
    t->fp32.b.assign(plan_.scratch_size, S(0));
    if (dparams != nullptr) {
      t->fp32.dout_t.assign(plan_.dout_t_size, S(0));
      t->fp32.dwt.assign(plan_.dwt_size, S(0));
    }
  };
  auto run = [&](std::ptrdiff_t m, ThreadState* t, bool parallel) {
    const std::ptrdiff_t n = m / V, v = m % V;
    S* draw = dinput != nullptr ? dinput->col(n).data() + v * view_in : nullptr;
    S* grad = dparams != nullptr ? t->grad.data() : nullptr;
    const S* dfeatures = dx.col(n).data() + v * plan_.view_features;
    if constexpr (std::is_same_v<S, float>) {
      if (bf16) {
        bf16_.backward_image(*amx_, tape.images.data() + m * bf16_.tape_bytes(),
                             tape.features.col(n).data() + v * plan_.view_features, dfeatures,
                             draw, grad, dparams != nullptr ? t->acc.data() : nullptr, &t->bf16,
                             parallel);
        return;
      }
    }
    backward_image(tape.arenas.get() + m * plan_.arena_size, dfeatures, draw, grad, &t->fp32,
                   parallel);
  };
  const std::ptrdiff_t whole = whole_images(M, dparams != nullptr);
  const int threads = whole > 0 ? omp_get_max_threads() : 1;
  // Thread-private gradients, summed at the end in thread order: the result
  // depends on the thread count only (training resumes exactly).
  std::vector<ThreadState> state(threads);
  if (whole > 0) {
#pragma omp parallel num_threads(threads)
    {
      ThreadState* t = &state[omp_get_thread_num()];
      start(t);
#pragma omp for schedule(static)
      for (std::ptrdiff_t m = 0; m < whole; ++m) run(m, t, false);
    }
  }
  if (whole < M) {
    start(&state[0]);
    for (std::ptrdiff_t m = whole; m < M; ++m) run(m, &state[0], true);
  }
  if (dparams != nullptr) {
    for (ThreadState& t : state) {
      if (!t.started) continue;  // a thread the runtime did not start
      *dparams += t.grad;
      if constexpr (std::is_same_v<S, float>) {
        if (bf16) {
          bf16_.add_weight_gradients(t.acc.data(), dparams->data());
          continue;
        }
      }
      // Conv weight gradients come back from the transposed layout.
      for (const ConvStage& st : plan_.conv) {
        add_transposed_weight_gradient(t.fp32.dwt.data() + st.dwt_offset, st.geo.co,
                                       st.geo.ci * st.geo.k * st.geo.k,
                                       dparams->data() + st.weight_offset);
      }
    }
  }
}

template class Engine<float>;
template class Engine<double>;

}  // namespace spatialrel::nn
