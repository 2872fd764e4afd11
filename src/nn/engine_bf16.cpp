#include "nn/engine_bf16.hpp"

#include <algorithm>
#include <cstring>

#include "spatialrel/error.hpp"

namespace spatialrel::nn {

namespace {

using Index = std::ptrdiff_t;

Index round_to(Index n, Index m) { return (n + m - 1) / m * m; }

// fp32 -> bf16, rounded to nearest even (the inputs are finite): adding
// 0x7FFF plus the lowest kept bit to the dropped half carries into the kept
// half exactly when the dropped part exceeds one half, or equals it and the
// kept part is odd. The same rounding as VCVTNEPS2BF16 in kernels_amx.cpp.
bf16 to_bf16(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof(u));
  u += 0x7FFFu + ((u >> 16) & 1u);
  return static_cast<bf16>(u >> 16);
}

// Packs the K x N matrix get(k, n) into B tiles [K / 32][N / 16] (amx.hpp):
// tile row r holds rows 2r and 2r + 1 of its 32 x 16 block, interleaved.
template <typename Get>
void pack_b(int K, int N, const Get& get, bf16* out) {
  const int ntiles = N / kTileN;
  for (int kb = 0; kb < K / kTileK; ++kb) {
    for (int t = 0; t < ntiles; ++t) {
      bf16* tile = out + (static_cast<Index>(kb) * ntiles + t) * kTileValues;
      for (int r = 0; r < 16; ++r)
        for (int n = 0; n < kTileN; ++n)
          for (int e = 0; e < 2; ++e)
            tile[r * 32 + 2 * n + e] = to_bf16(get(kb * kTileK + 2 * r + e, t * kTileN + n));
    }
  }
}

Index packed_forward_size(const Bf16Stage& s) {
  return static_cast<Index>(s.k) * s.chunks_fwd * s.ntiles_fwd * kTileValues;
}
Index packed_backward_size(const Bf16Stage& s) {
  return static_cast<Index>(s.k) * s.chunks_bwd * s.ntiles_bwd * kTileValues;
}

// The forward convolution's B operand: kernel row ky, run index j = kx * ci
// + c of the CL input, output o: w(o, c, ky, kx); zero past the run and for
// the padding outputs.
void pack_conv_forward(const Bf16Stage& s, const float* w, bf16* out) {
  const int run = s.chunks_fwd * kTileK, k = s.k;
  pack_b(k * run, s.ntiles_fwd * kTileN,
         [&](int kk, int o) -> float {
           const int ky = kk / run, j = kk % run;
           if (j >= k * s.ci || o >= s.co) return 0.f;
           const int kx = j / s.ci, c = j % s.ci;
           return w[((static_cast<Index>(o) * s.ci + c) * k + ky) * k + kx];
         },
         out);
}

// The input-gradient convolution (dL/din = dL/dout correlated with the
// kernel rotated by 180 degrees, in and out channels swapped): kernel row
// ky, run index j = kx * co + o of the CL output gradient, output c:
// w(o, c, k - 1 - ky, k - 1 - kx).
void pack_conv_backward(const Bf16Stage& s, const float* w, bf16* out) {
  const int run = s.chunks_bwd * kTileK, k = s.k;
  pack_b(k * run, s.ntiles_bwd * kTileN,
         [&](int kk, int c) -> float {
           const int ky = kk / run, j = kk % run;
           if (j >= k * s.co || c >= s.ci) return 0.f;
           const int kx = j / s.co, o = j % s.co;
           return w[((static_cast<Index>(o) * s.ci + c) * k + (k - 1 - ky)) * k + (k - 1 - kx)];
         },
         out);
}

Bf16DenseStage make_dense_stage(int in, int out) {
  Bf16DenseStage d;
  d.in = in;
  d.out = out;
  d.in_k = static_cast<int>(round_to(in, kTileK));
  d.in_n = static_cast<int>(round_to(in, kTileN));
  d.out_k = static_cast<int>(round_to(out, kTileK));
  d.out_n = static_cast<int>(round_to(out, kTileN));
  return d;
}
Index dense_forward_size(const Bf16DenseStage& d) { return static_cast<Index>(d.in_k) * d.out_n; }
Index dense_backward_size(const Bf16DenseStage& d) { return static_cast<Index>(d.out_k) * d.in_n; }

// W (out x in, row-major) as the B operand of z^T = x^T W^T (K = in) and of
// dx^T = dz^T W (K = out).
void pack_dense(const Bf16DenseStage& d, const float* w, bf16* fwd, bf16* bwd) {
  pack_b(d.in_k, d.out_n,
         [&](int i, int o) { return i < d.in && o < d.out ? w[static_cast<Index>(o) * d.in + i] : 0.f; },
         fwd);
  pack_b(d.out_k, d.in_n,
         [&](int o, int i) { return i < d.in && o < d.out ? w[static_cast<Index>(o) * d.in + i] : 0.f; },
         bwd);
}

// Rows of a row-major bf16 matrix (m x ld) from the columns of `x` (each
// `n` values, zero-padded to ld); rows past x.cols() are zero.
void rows_from_columns(const AmxKernels& K, const Eigen::MatrixXf& x, int m, int ld,
                       AlignedBuffer<bf16>* a) {
  a->resize(static_cast<std::size_t>(m) * ld);
  std::fill_n(a->data(), a->size(), bf16(0));
  for (Index j = 0; j < x.cols(); ++j) K.to_bf16(x.col(j).data(), x.rows(), a->data() + j * ld);
}

void dense_forward_packed(const AmxKernels& K, const Bf16DenseStage& d, const bf16* fwd,
                          const Eigen::MatrixXf& x, Eigen::MatrixXf* z) {
  SPATIALREL_CHECK(x.rows() == d.in, "dense input size");
  const int n = static_cast<int>(x.cols());
  const int m = static_cast<int>(round_to(std::max(n, 1), kTileM));
  AlignedBuffer<bf16> a;
  rows_from_columns(K, x, m, d.in_k, &a);
  AlignedBuffer<float> c(static_cast<std::size_t>(m) * d.out_n);
  AmxGemmArgs g;
  g.a = a.data();
  g.lda = d.in_k;
  g.b = fwd;
  g.m = m;
  g.n = d.out_n;
  g.k = d.in_k;
  g.c = c.data();
  g.ldc = d.out_n;
  K.gemm(g);
  z->resize(d.out, n);
  for (int j = 0; j < n; ++j)
    std::copy_n(c.data() + static_cast<Index>(j) * d.out_n, d.out, z->col(j).data());
}

void dense_backward_packed(const AmxKernels& K, const Bf16DenseStage& d, const bf16* bwd,
                           const Eigen::MatrixXf& dz, const Eigen::MatrixXf& x,
                           Eigen::MatrixXf* dx, float* dw) {
  const int n = static_cast<int>(dz.cols());
  SPATIALREL_CHECK(dz.rows() == d.out, "dense gradient shape");
  SPATIALREL_CHECK(dw == nullptr || (x.rows() == d.in && x.cols() == n), "dense input shape");
  if (dx != nullptr) {
    // dx^T (n x in) = dz^T (n x out) W (out x in).
    const int m = static_cast<int>(round_to(std::max(n, 1), kTileM));
    AlignedBuffer<bf16> a;
    rows_from_columns(K, dz, m, d.out_k, &a);
    AlignedBuffer<float> c(static_cast<std::size_t>(m) * d.in_n);
    AmxGemmArgs g;
    g.a = a.data();
    g.lda = d.out_k;
    g.b = bwd;
    g.m = m;
    g.n = d.in_n;
    g.k = d.out_k;
    g.c = c.data();
    g.ldc = d.in_n;
    K.gemm(g);
    dx->resize(d.in, n);
    for (int j = 0; j < n; ++j)
      std::copy_n(c.data() + static_cast<Index>(j) * d.in_n, d.in, dx->col(j).data());
  }
  if (dw != nullptr) {
    // dW (out x in) = dz (out x n) x^T (n x in): K runs over the batch.
    const int kn = static_cast<int>(round_to(std::max(n, 1), kTileK));
    AlignedBuffer<bf16> a(static_cast<std::size_t>(d.out_n) * kn);
    std::fill_n(a.data(), a.size(), bf16(0));
    for (int o = 0; o < d.out; ++o)
      for (int j = 0; j < n; ++j) a.data()[static_cast<Index>(o) * kn + j] = to_bf16(dz(o, j));
    AlignedBuffer<bf16> b(static_cast<std::size_t>(kn) * d.in_n);
    pack_b(kn, d.in_n, [&](int j, int i) { return j < n && i < d.in ? x(i, j) : 0.f; }, b.data());
    AlignedBuffer<float> c(static_cast<std::size_t>(d.out_n) * d.in_n);
    AmxGemmArgs g;
    g.a = a.data();
    g.lda = kn;
    g.b = b.data();
    g.m = d.out_n;
    g.n = d.in_n;
    g.k = kn;
    g.c = c.data();
    g.ldc = d.in_n;
    K.gemm(g);
    for (int o = 0; o < d.out; ++o)
      for (int i = 0; i < d.in; ++i)
        dw[static_cast<Index>(o) * d.in + i] += c.data()[static_cast<Index>(o) * d.in_n + i];
  }
}

// Adds one stage's accumulators (AmxWeightGradArgs) to dL/dw in the
// parameter order w(o, c, ky, kx).
void add_stage_weight_gradients(const Bf16Stage& s, const float* acc, float* dw) {
  const int k = s.k;
  const int rows = s.channel_groups ? 16 : k;
  for (int g = 0; g < s.groups; ++g) {
    for (int t = 0; t < s.ntiles_fwd; ++t) {
      const float* block = acc + (static_cast<Index>(g) * s.ntiles_fwd + t) * 256;
      for (int r = 0; r < rows; ++r) {
        int c, ky, kx;
        if (s.channel_groups) {
          c = 16 * (g % s.cgroups) + r;
          ky = (g / s.cgroups) / k;
          kx = (g / s.cgroups) % k;
        } else {
          c = g / k;
          ky = g % k;
          kx = r;
        }
        if (c >= s.ci) continue;
        for (int j = 0; j < kTileN; ++j) {
          const int o = t * kTileN + j;
          if (o >= s.co) break;
          dw[((static_cast<Index>(o) * s.ci + c) * k + ky) * k + kx] += block[r * kTileN + j];
        }
      }
    }
  }
}

}  // namespace

Bf16Stage make_bf16_stage(const ConvGeometry& g, bool elu, bool pool) {
  Bf16Stage s;
  s.ci = g.ci;
  s.co = g.co;
  s.k = g.k;
  s.H = g.H;
  s.W = g.W;
  s.Wp = g.Wp;
  s.pad_before = g.pad_before;
  s.pad_after = g.pad_after;
  s.elu = elu;
  s.pool = pool;
  s.out_h = pool ? pooled_size(g.H) : g.H;
  s.out_w = pool ? pooled_size(g.W) : g.W;
  // Room after the padded image for the reads past it: up to 31 values
  // after a kernel row in the convolutions, 31 positions after the last one
  // in the weight gradient (see amx.hpp).
  s.plane = round_to(static_cast<Index>(g.Hp) * g.Wp + g.k + 64, 32);
  s.positions = round_to(static_cast<Index>(g.H) * g.Wp, 32);
  s.chunks_fwd = static_cast<int>(round_to(g.k * g.ci, kTileK) / kTileK);
  s.ntiles_fwd = static_cast<int>(round_to(g.co, kTileN) / kTileN);
  s.chunks_bwd = static_cast<int>(round_to(g.k * g.co, kTileK) / kTileK);
  s.ntiles_bwd = static_cast<int>(round_to(g.ci, kTileN) / kTileN);
  // Tap groups of the weight gradient: 16 channels at one (ky, kx), or the
  // k columns at one (c, ky) - whichever needs fewer tile products (with
  // two input channels and k = 10, 20 instead of 100).
  const int cgroups = static_cast<int>(round_to(g.ci, 16) / 16);
  const Index channel_tiles = static_cast<Index>(cgroups) * g.k * g.k;
  const Index column_tiles = static_cast<Index>(g.ci) * g.k;
  s.channel_groups = g.k > 16 || channel_tiles <= column_tiles;
  if (s.channel_groups) {
    s.cgroups = cgroups;
    s.groups = cgroups * g.k * g.k;
    s.planes = 16 * cgroups;
  } else {
    s.cgroups = 0;
    s.groups = g.ci * g.k;
    s.planes = g.ci;
  }
  return s;
}

Bf16Path::Bf16Path(const NetworkArchitecture& arch, const Plan& plan)
    : resolution_(arch.resolution),
      channels_(arch.channels_per_view),
      input_scale_(static_cast<float>(arch.input_scale)),
      input_offset_(static_cast<float>(arch.input_offset)) {
  Index packed = 0, tape = 0, acc = 0;
  for (const ConvStage& cs : plan.conv) {
    Bf16Stage s = make_bf16_stage(cs.geo, cs.elu, cs.pool);
    s.weight_offset = cs.weight_offset;
    s.bias_offset = cs.bias_offset;
    s.packed_fwd = packed;
    packed += packed_forward_size(s);
    s.packed_bwd = packed;
    packed += packed_backward_size(s);
    s.tape_in = tape;
    tape += round_to(s.plane * s.ci * static_cast<Index>(sizeof(bf16)), 64);
    if (s.pool) {
      s.tape_argmax = tape;
      tape += round_to(static_cast<Index>(s.out_h) * s.out_w * s.co, 64);
    }
    s.acc_offset = acc;
    acc += static_cast<Index>(s.groups) * s.ntiles_fwd * 256;
    conv_.push_back(s);
  }
  for (const DenseStage& ds : plan.dense) {
    Bf16DenseStage d = make_dense_stage(ds.in, ds.out);
    d.weight_offset = ds.weight_offset;
    d.packed_fwd = packed;
    packed += dense_forward_size(d);
    d.packed_bwd = packed;
    packed += dense_backward_size(d);
    dense_.push_back(d);
  }
  packed_.resize(static_cast<std::size_t>(packed));
  tape_bytes_ = tape;
  acc_size_ = acc;
}

void Bf16Path::set_parameters(const float* params) {
  for (const Bf16Stage& s : conv_) {
    pack_conv_forward(s, params + s.weight_offset, packed_.data() + s.packed_fwd);
    pack_conv_backward(s, params + s.weight_offset, packed_.data() + s.packed_bwd);
  }
  for (const Bf16DenseStage& d : dense_)
    pack_dense(d, params + d.weight_offset, packed_.data() + d.packed_fwd,
               packed_.data() + d.packed_bwd);
}

void Bf16Path::forward_image(const AmxKernels& K, const float* params, const float* raw,
                             std::uint8_t* image, float* features, Scratch* s,
                             bool parallel) const {
  const Bf16Stage& first = conv_.front();
  {
    // Normalise (docs/method.md §2) into the first CL plane; the SAME border
    // is 0 in the normalised image, as in the fp32 engine.
    bf16* x = reinterpret_cast<bf16*>(image + first.tape_in);
    std::fill_n(x, first.plane * first.ci, bf16(0));
    const int R = resolution_;
    for (int c = 0; c < first.ci; ++c)
      for (int y = 0; y < R; ++y)
        for (int xx = 0; xx < R; ++xx)
          x[((static_cast<Index>(y) + first.pad_before) * first.Wp + xx + first.pad_before) * first.ci + c] =
              to_bf16(raw[(static_cast<Index>(c) * R + y) * R + xx] * input_scale_ + input_offset_);
  }
  for (std::size_t l = 0; l < conv_.size(); ++l) {
    const Bf16Stage& st = conv_[l];
    s->f32a.resize(static_cast<std::size_t>(st.positions) * st.ntiles_fwd * kTileN);
    AmxConvArgs a;
    a.in = reinterpret_cast<const bf16*>(image + st.tape_in);
    a.channels = st.ci;
    a.row = st.Wp;
    a.kernel = st.k;
    a.chunks = st.chunks_fwd;
    a.weights = packed_.data() + st.packed_fwd;
    a.ntiles = st.ntiles_fwd;
    a.out = s->f32a.data();
    a.positions = st.positions;
    a.parallel = parallel;
    K.conv(a);
    AmxForwardPostArgs p;
    p.conv = s->f32a.data();
    p.cstride = st.ntiles_fwd * kTileN;
    p.row = st.Wp;
    p.height = st.H;
    p.width = st.W;
    p.channels = st.co;
    p.bias = params + st.bias_offset;
    p.elu = st.elu;
    p.pool = st.pool;
    if (l + 1 < conv_.size()) {
      const Bf16Stage& n = conv_[l + 1];
      p.next = reinterpret_cast<bf16*>(image + n.tape_in);
      std::fill_n(p.next, n.plane * n.ci, bf16(0));
      p.next_row = n.Wp;
      p.next_pad = n.pad_before;
    } else {
      p.features = features;
    }
    if (st.pool) p.argmax = image + st.tape_argmax;
    K.forward_post(p);
  }
}

void Bf16Path::backward_image(const AmxKernels& K, const std::uint8_t* image,
                              const float* features, const float* dfeatures, float* draw,
                              float* dparams, float* acc, Scratch* s, bool parallel) const {
  const bool weights = acc != nullptr;
  const int L = static_cast<int>(conv_.size());
  // dL/d(block output) of the stage being processed.
  const float* dnext = dfeatures;
  Index dn_row = conv_.back().out_w, dn_col = 1,
        dn_channel = static_cast<Index>(conv_.back().out_h) * conv_.back().out_w;
  AlignedBuffer<float>* out_buffer = &s->f32a;
  for (int l = L - 1; l >= 0; --l) {
    const Bf16Stage& st = conv_[l];
    const bool input_gradient = l > 0 || draw != nullptr;
    s->g.resize(static_cast<std::size_t>(st.plane) * st.co);
    AmxBackwardPrepArgs b;
    b.height = st.H;
    b.width = st.W;
    b.channels = st.co;
    b.elu = st.elu;
    b.pool = st.pool;
    b.dnext = dnext;
    b.dn_row = dn_row;
    b.dn_col = dn_col;
    b.dn_channel = dn_channel;
    if (l + 1 < L) {
      const Bf16Stage& n = conv_[l + 1];
      b.out16 = reinterpret_cast<const bf16*>(image + n.tape_in);
      b.out16_row = n.Wp;
      b.out16_pad = n.pad_before;
    } else {
      b.out32 = features;
    }
    if (st.pool) b.argmax = image + st.tape_argmax;
    b.g = s->g.data();
    b.row = st.Wp;
    b.g_pad = st.pad_after;
    b.g_size = st.plane * st.co;
    if (weights) {
      s->pairs.resize(static_cast<std::size_t>(st.positions) * st.ntiles_fwd * kTileN);
      b.pairs = s->pairs.data();
      b.pair_positions = st.positions;
      b.pair_ntiles = st.ntiles_fwd;
      b.dbias = dparams + st.bias_offset;
    }
    K.backward_prep(b);
    if (weights) {
      s->planar.resize(static_cast<std::size_t>(st.planes) * st.plane);
      K.cl_to_planar(reinterpret_cast<const bf16*>(image + st.tape_in), st.ci, st.plane, st.planes,
                     st.plane, s->planar.data());
      AmxWeightGradArgs w;
      w.in = s->planar.data();
      w.plane = st.plane;
      w.row = st.Wp;
      w.kernel = st.k;
      w.channel_groups = st.channel_groups;
      w.groups = st.groups;
      w.cgroups = st.cgroups;
      w.dout = s->pairs.data();
      w.ntiles = st.ntiles_fwd;
      w.positions = st.positions;
      w.acc = acc + st.acc_offset;
      w.parallel = parallel;
      K.weight_grad(w);
    }
    if (!input_gradient) break;
    out_buffer->resize(static_cast<std::size_t>(st.positions) * st.ntiles_bwd * kTileN);
    AmxConvArgs a;
    a.in = s->g.data();
    a.channels = st.co;
    a.row = st.Wp;
    a.kernel = st.k;
    a.chunks = st.chunks_bwd;
    a.weights = packed_.data() + st.packed_bwd;
    a.ntiles = st.ntiles_bwd;
    a.out = out_buffer->data();
    a.positions = st.positions;
    a.parallel = parallel;
    K.conv(a);
    dnext = out_buffer->data();
    dn_col = static_cast<Index>(st.ntiles_bwd) * kTileN;
    dn_row = st.Wp * dn_col;
    dn_channel = 1;
    out_buffer = out_buffer == &s->f32a ? &s->f32b : &s->f32a;
  }
  if (draw != nullptr) {
    const int R = resolution_;
    for (int c = 0; c < channels_; ++c)
      for (int y = 0; y < R; ++y)
        for (int x = 0; x < R; ++x)
          draw[(static_cast<Index>(c) * R + y) * R + x] =
              dnext[y * dn_row + x * dn_col + c] * input_scale_;
  }
}

void Bf16Path::add_weight_gradients(const float* acc, float* dparams) const {
  for (const Bf16Stage& s : conv_)
    add_stage_weight_gradients(s, acc + s.acc_offset, dparams + s.weight_offset);
}

void Bf16Path::dense_forward(const AmxKernels& K, int i, const Eigen::MatrixXf& x,
                             Eigen::MatrixXf* z) const {
  const Bf16DenseStage& d = dense_[static_cast<std::size_t>(i)];
  dense_forward_packed(K, d, packed_.data() + d.packed_fwd, x, z);
}

void Bf16Path::dense_backward(const AmxKernels& K, int i, const Eigen::MatrixXf& dz,
                              const Eigen::MatrixXf& x, Eigen::MatrixXf* dx,
                              float* dparams) const {
  const Bf16DenseStage& d = dense_[static_cast<std::size_t>(i)];
  dense_backward_packed(K, d, packed_.data() + d.packed_bwd, dz, x, dx,
                        dparams != nullptr ? dparams + d.weight_offset : nullptr);
}

// ------------------------------------------------------------ test wrappers

void conv2d_forward_bf16(const AmxKernels& K, const ConvGeometry& g, const float* in,
                         const float* w, const float* b, float* out) {
  const Bf16Stage s = make_bf16_stage(g, false, false);
  AlignedBuffer<bf16> x(static_cast<std::size_t>(s.plane) * s.ci), packed(packed_forward_size(s));
  std::fill_n(x.data(), x.size(), bf16(0));
  for (int c = 0; c < s.ci; ++c)
    for (int y = 0; y < s.H; ++y)
      for (int xx = 0; xx < s.W; ++xx)
        x.data()[((static_cast<Index>(y) + s.pad_before) * s.Wp + xx + s.pad_before) * s.ci + c] =
            to_bf16(in[(static_cast<Index>(c) * s.H + y) * s.W + xx]);
  pack_conv_forward(s, w, packed.data());
  AlignedBuffer<float> res(static_cast<std::size_t>(s.positions) * s.ntiles_fwd * kTileN);
  AmxConvArgs a;
  a.in = x.data();
  a.channels = s.ci;
  a.row = s.Wp;
  a.kernel = s.k;
  a.chunks = s.chunks_fwd;
  a.weights = packed.data();
  a.ntiles = s.ntiles_fwd;
  a.out = res.data();
  a.positions = s.positions;
  K.conv(a);
  // Bias and the planar fp32 output through the engine's post-processing.
  AmxForwardPostArgs p;
  p.conv = res.data();
  p.cstride = s.ntiles_fwd * kTileN;
  p.row = s.Wp;
  p.height = s.H;
  p.width = s.W;
  p.channels = s.co;
  p.bias = b;
  p.features = out;
  K.forward_post(p);
}

void conv2d_backward_bf16(const AmxKernels& K, const ConvGeometry& g, const float* in,
                          const float* w, const float* dout, float* din, float* dw, float* db) {
  const Bf16Stage s = make_bf16_stage(g, false, false);
  const Index hw = static_cast<Index>(s.H) * s.W;
  AlignedBuffer<bf16> x(static_cast<std::size_t>(s.plane) * s.ci);
  std::fill_n(x.data(), x.size(), bf16(0));
  for (int c = 0; c < s.ci; ++c)
    for (int y = 0; y < s.H; ++y)
      for (int xx = 0; xx < s.W; ++xx)
        x.data()[((static_cast<Index>(y) + s.pad_before) * s.Wp + xx + s.pad_before) * s.ci + c] =
            to_bf16(in[c * hw + static_cast<Index>(y) * s.W + xx]);
  AlignedBuffer<bf16> gcl(static_cast<std::size_t>(s.plane) * s.co);
  AlignedBuffer<bf16> pairs(static_cast<std::size_t>(s.positions) * s.ntiles_fwd * kTileN);
  std::fill_n(db, s.co, 0.f);
  AmxBackwardPrepArgs b;
  b.height = s.H;
  b.width = s.W;
  b.channels = s.co;
  b.dnext = dout;
  b.dn_row = s.W;
  b.dn_col = 1;
  b.dn_channel = hw;
  b.g = gcl.data();
  b.row = s.Wp;
  b.g_pad = s.pad_after;
  b.g_size = s.plane * s.co;
  b.pairs = pairs.data();
  b.pair_positions = s.positions;
  b.pair_ntiles = s.ntiles_fwd;
  b.dbias = db;
  K.backward_prep(b);
  AlignedBuffer<bf16> planar(static_cast<std::size_t>(s.planes) * s.plane);
  K.cl_to_planar(x.data(), s.ci, s.plane, s.planes, s.plane, planar.data());
  AlignedBuffer<float> acc(static_cast<std::size_t>(s.groups) * s.ntiles_fwd * 256);
  std::fill_n(acc.data(), acc.size(), 0.f);
  AmxWeightGradArgs wa;
  wa.in = planar.data();
  wa.plane = s.plane;
  wa.row = s.Wp;
  wa.kernel = s.k;
  wa.channel_groups = s.channel_groups;
  wa.groups = s.groups;
  wa.cgroups = s.cgroups;
  wa.dout = pairs.data();
  wa.ntiles = s.ntiles_fwd;
  wa.positions = s.positions;
  wa.acc = acc.data();
  K.weight_grad(wa);
  std::fill_n(dw, static_cast<Index>(s.co) * s.ci * s.k * s.k, 0.f);
  add_stage_weight_gradients(s, acc.data(), dw);
  if (din == nullptr) return;
  AlignedBuffer<bf16> packed(packed_backward_size(s));
  pack_conv_backward(s, w, packed.data());
  AlignedBuffer<float> res(static_cast<std::size_t>(s.positions) * s.ntiles_bwd * kTileN);
  AmxConvArgs a;
  a.in = gcl.data();
  a.channels = s.co;
  a.row = s.Wp;
  a.kernel = s.k;
  a.chunks = s.chunks_bwd;
  a.weights = packed.data();
  a.ntiles = s.ntiles_bwd;
  a.out = res.data();
  a.positions = s.positions;
  K.conv(a);
  const Index cs = static_cast<Index>(s.ntiles_bwd) * kTileN;
  for (int c = 0; c < s.ci; ++c)
    for (int y = 0; y < s.H; ++y)
      for (int xx = 0; xx < s.W; ++xx)
        din[c * hw + static_cast<Index>(y) * s.W + xx] =
            res.data()[(static_cast<Index>(y) * s.Wp + xx) * cs + c];
}

Eigen::MatrixXf dense_forward_bf16(const AmxKernels& K, const Eigen::MatrixXf& w,
                                   const Eigen::MatrixXf& x) {
  const Bf16DenseStage d = make_dense_stage(static_cast<int>(w.cols()), static_cast<int>(w.rows()));
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> wr = w;
  AlignedBuffer<bf16> fwd(dense_forward_size(d)), bwd(dense_backward_size(d));
  pack_dense(d, wr.data(), fwd.data(), bwd.data());
  Eigen::MatrixXf z;
  dense_forward_packed(K, d, fwd.data(), x, &z);
  return z;
}

void dense_backward_bf16(const AmxKernels& K, const Eigen::MatrixXf& w, const Eigen::MatrixXf& x,
                         const Eigen::MatrixXf& dz, Eigen::MatrixXf* dx, Eigen::MatrixXf* dw) {
  const Bf16DenseStage d = make_dense_stage(static_cast<int>(w.cols()), static_cast<int>(w.rows()));
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> wr = w;
  AlignedBuffer<bf16> fwd(dense_forward_size(d)), bwd(dense_backward_size(d));
  pack_dense(d, wr.data(), fwd.data(), bwd.data());
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> g =
      Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(d.out, d.in);
  dense_backward_packed(K, d, bwd.data(), dz, x, dx, dw != nullptr ? g.data() : nullptr);
  if (dw != nullptr) *dw = g;
}

}  // namespace spatialrel::nn
