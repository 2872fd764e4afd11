// The metric network G_W of Jund et al. 2018 (paper Sec. IV-A, Fig. 4;
// docs/method.md §4): a sibling network that maps the three depth projections
// of a scene to an embedding; the distance between two scenes is the
// Euclidean distance of their embeddings.
//
// Input convention (docs/method.md §2): one scene is views * channels_per_view
// planes of resolution x resolution RAW projection values (object depth +
// 100, empty pixels 0), in the order [U0 o_m, U0 o_n, U1 o_m, U1 o_n, U2 o_m,
// U2 o_n], row-major within a plane. A batch is a matrix with one scene per
// column (input_size() rows). The network itself applies the normalisation
// value * input_scale + input_offset, so every input gradient it returns is
// with respect to the raw projection values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/projection.hpp"

namespace spatialrel {

// The arithmetic of the network's convolutions and dense layers.
//  kFp32: fp32 throughout (the FMA kernels for generic x86-64, AVX2 or
//    AVX-512).
//  kBf16: the convolutions (forward, input and weight gradients) and the
//    dense layers multiply bf16 operands (8-bit significand, relative
//    rounding error up to 2^-8 per operand) with fp32 accumulation on the
//    CPU's AMX tiles; biases, max-pooling, ELU, dropout, the loss, the
//    gradients' sums and the weights themselves stay fp32. Where the CPU or
//    the operating system lacks AMX, or SPATIALREL_ISA is below "amx", it
//    runs as kFp32 (Network::effective_precision says which).
enum class Precision { kFp32, kBf16 };
// The library's default (bf16 against fp32: docs/results/precision.md).
inline constexpr Precision kDefaultPrecision = Precision::kBf16;
// "fp32" / "bf16".
const char* to_string(Precision precision);
// Parses "fp32" or "bf16"; false (and *precision unchanged) otherwise.
bool parse_precision(const std::string& text, Precision* precision);

// One entry of an architecture's layer list.
struct LayerSpec {
  enum class Type {
    kConv,     // 2-D convolution, stride 1, SAME padding, square kernel
    kElu,      // ELU, alpha = 1
    kMaxPool,  // 2x2 max-pooling, stride 2, SAME (ceil) border
    kDense,    // fully connected
    kDropout,  // inverted dropout, active in training only
  };
  Type type = Type::kConv;
  int units = 0;    // conv: filters; dense: outputs
  int kernel = 0;   // conv: kernel size
  double rate = 0;  // dropout: probability of dropping a unit

  static LayerSpec Conv(int filters, int kernel) { return {Type::kConv, filters, kernel, 0}; }
  static LayerSpec Elu() { return {Type::kElu, 0, 0, 0}; }
  static LayerSpec MaxPool() { return {Type::kMaxPool, 0, 0, 0}; }
  static LayerSpec Dense(int units) { return {Type::kDense, units, 0, 0}; }
  static LayerSpec Dropout(double rate) { return {Type::kDropout, 0, 0, rate}; }
  bool operator==(const LayerSpec& o) const {
    return type == o.type && units == o.units && kernel == o.kernel && rate == o.rate;
  }
  bool operator!=(const LayerSpec& o) const { return !(*this == o); }
};

// The network as data. `view_layers` is the sub-network applied to every
// view with shared weights: blocks of Conv, optionally followed by Elu, then
// optionally MaxPool. The views' outputs are concatenated (view-major, then
// channel, row, column) and `fusion_layers` follow: blocks of Dense,
// optionally Elu, optionally Dropout. The last Dense gives the embedding.
struct NetworkArchitecture {
  int resolution = 100;
  int views = 3;
  int channels_per_view = 2;
  std::vector<LayerSpec> view_layers;
  std::vector<LayerSpec> fusion_layers;
  double input_scale = 1.0 / 255.0;
  double input_offset = -0.0138672649823;  // minus the reference code's data mean

  // The paper's network (docs/method.md §4): conv 32@10, 42@8, 64@6, 64@4, 128@4
  // each with ELU and max-pooling, conv 128@4 and 128@2 with ELU, then dense
  // 64 with ELU and dropout 0.5. Other resolutions keep the same layers.
  static NetworkArchitecture Paper(int resolution = 100);

  bool IsValid(std::string* why) const;
  int input_channels() const { return views * channels_per_view; }
  std::ptrdiff_t input_size() const {
    return static_cast<std::ptrdiff_t>(input_channels()) * resolution * resolution;
  }
  // Output size of the last Dense (0 for an invalid architecture).
  int embedding_size() const;
  // Multiply-adds x 2 of one scene's forward pass.
  double forward_flops() const;
  // One line per layer, e.g. "conv 32@10x10 100x100 -> 100x100".
  std::string Describe() const;

  bool operator==(const NetworkArchitecture& o) const;
  bool operator!=(const NetworkArchitecture& o) const { return !(*this == o); }
};

// The loss on a triplet (anchor, positive, negative) with embedding
// distances d+ = |e_a - e_p|, d- = |e_a - e_n|, averaged over the batch.
struct LossOptions {
  enum class Type {
    // Paper eq. (4): C = 1/2 d+^2 + 1/2 max(0, margin - d-)^2. It bounds the
    // distances, so one imitation step size fits every trained model.
    kPaperHinge,
    // The reference code's softmax-ratio loss (Hoffer et al. 2015,
    // docs/method.md §5): with (p+, p-) = softmax(d+, d-), C = (p+ - p- + 1)^2.
    kSoftmaxRatio,
  };
  Type type = Type::kPaperHinge;
  double margin = 1.0;
  // Which triplets of a batch of 3 * T columns the loss averages over:
  //  kGiven: the T triplets (anchor, positive, negative) as laid out
  //    (docs/method.md §5);
  //  kAllInBatch: every (a, p, n) of columns with label[a] == label[p],
  //    a != p, label[n] != label[a] ("batch all", Hermans et al. 2017). With
  //    N = 3T columns of L balanced labels the same N forward and backward
  //    passes carry about N^3 / L triplets instead of T (at T = 32 and seven
  //    classes about 95,000 instead of 32), which is what makes training on
  //    two cores affordable. Needs the columns' labels.
  enum class Triplets { kGiven, kAllInBatch };
  Triplets triplets = Triplets::kGiven;
  bool IsValid(std::string* why) const;
};

struct TripletStats {
  int triplets = 0;
  double loss = 0;
  double mean_positive_distance = 0;
  double mean_negative_distance = 0;
  double accuracy = 0;  // share of triplets with d+ < d-
};

// Loss of a batch of triplets and its gradient with respect to the
// embeddings. `embeddings` holds 3 * T columns: anchor, positive, negative of
// triplet 0, then triplet 1, ... `gradient` (may be null) gets dC/de, same
// shape.
TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXf& embeddings,
                          Eigen::MatrixXf* gradient);
TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXd& embeddings,
                          Eigen::MatrixXd* gradient);
// The same for options.triplets == kAllInBatch (or kGiven, which ignores
// `labels`): `labels` has one entry per column. A column whose label no
// other column shares is only ever a negative (the trainer gives randomly
// transformed negatives such labels). Throws DataError when the batch holds
// no triplet.
TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXf& embeddings,
                          const std::vector<int>& labels, Eigen::MatrixXf* gradient);
TripletStats triplet_loss(const LossOptions& options, const Eigen::MatrixXd& embeddings,
                          const std::vector<int>& labels, Eigen::MatrixXd* gradient);

// Activations of one forward pass, kept for an input gradient. Opaque;
// filled by Network::embed(scenes, &tape).
class ForwardTape {
 public:
  ForwardTape();
  ~ForwardTape();
  ForwardTape(ForwardTape&&) noexcept;
  ForwardTape& operator=(ForwardTape&&) noexcept;
  struct Impl;

 private:
  friend class Network;
  std::unique_ptr<Impl> impl_;
};

// The sibling network with its weights and the moving mean of training
// distances. All const member functions are safe to call from several
// threads at once (each call has its own workspace; there is no global
// mutable state). Parallelism inside a call uses OpenMP (OMP_NUM_THREADS).
class Network {
 public:
  // The paper's architecture at 100 x 100, initialised with seed 1.
  Network();
  // Weights Gaussian with variance 2.1 / fan_in (docs/method.md §4), biases 0,
  // from a generator seeded with `seed` (deterministic on every platform).
  // Throws OptionsError for an invalid architecture.
  explicit Network(const NetworkArchitecture& architecture, std::uint64_t seed = 1);
  Network(const Network&);
  Network& operator=(const Network&);
  Network(Network&&) noexcept;
  Network& operator=(Network&&) noexcept;
  ~Network();

  const NetworkArchitecture& architecture() const;
  std::ptrdiff_t parameter_count() const;
  // All weights and biases, layer by layer (conv: weights in
  // [out][in][ky][kx] order, then biases; dense: weights [out][in], biases).
  const Eigen::VectorXf& parameters() const;
  void set_parameters(const Eigen::VectorXf& parameters);

  // Inference: embeddings (embedding_size() x N) of N scenes, dropout off.
  Eigen::MatrixXf embed(const Eigen::Ref<const Eigen::MatrixXf>& scenes,
                        Precision precision = kDefaultPrecision) const;
  // The same, keeping the activations in `tape` for input_gradient(). A
  // tape reused over calls (one per thread) keeps its memory.
  Eigen::MatrixXf embed(const Eigen::Ref<const Eigen::MatrixXf>& scenes, ForwardTape* tape,
                        Precision precision = kDefaultPrecision) const;
  // The embedding of one projected scene (Projector::project), keeping the
  // activations in `tape` when it is not null. Throws DataError unless the
  // projection has the network's resolution and 6 channels (3 views x 2).
  Eigen::VectorXf embed(const Projection& projection, ForwardTape* tape = nullptr,
                        Precision precision = kDefaultPrecision) const;
  // dL/d(raw scenes) (input_size() x N) from dL/d(embeddings) of the tape's
  // pass, in the precision of that pass. Computes no weight gradients (the
  // imitator's entry point).
  Eigen::MatrixXf input_gradient(const ForwardTape& tape,
                                 const Eigen::Ref<const Eigen::MatrixXf>& dembeddings) const;

  // Training: forward with dropout (mask drawn from `dropout_seed`), the
  // loss on 3 * T scene columns (anchor, positive, negative, ...) and the
  // gradient of the mean loss with respect to parameters() in `gradient`.
  // `workspace` (optional) is a tape whose memory is reused from call to
  // call (about 3 MiB per view image at 100 x 100 in fp32, 0.5 MiB in bf16).
  // `labels` (one per column) is needed for loss.triplets == kAllInBatch.
  TripletStats triplet_gradient(const Eigen::Ref<const Eigen::MatrixXf>& triplets,
                                const LossOptions& loss, std::uint64_t dropout_seed,
                                Eigen::VectorXf* gradient, ForwardTape* workspace = nullptr,
                                const std::vector<int>* labels = nullptr,
                                Precision precision = kDefaultPrecision) const;

  // The two halves of triplet_gradient for data-parallel training (train()
  // in training.hpp), where the loss needs the embeddings of every column of
  // a step but each process or thread passes a block of them:
  // forward_train runs the training forward pass (dropout on) of columns
  // [first_column, first_column + N) of a step, with the dropout masks those
  // columns get in triplet_gradient over the whole step (same dropout_seed),
  // keeping the activations in `tape`; parameter_gradient ADDS
  // dL/dparameters of that pass, from dL/d(its embeddings), to *gradient
  // (parameter_count() values). Throws DataError when the tape was not
  // filled by forward_train of this network or the shapes do not fit.
  Eigen::MatrixXf forward_train(const Eigen::Ref<const Eigen::MatrixXf>& scenes,
                                std::uint64_t dropout_seed, std::ptrdiff_t first_column,
                                ForwardTape* tape, Precision precision = kDefaultPrecision) const;
  void parameter_gradient(const ForwardTape& tape,
                          const Eigen::Ref<const Eigen::MatrixXf>& dembeddings,
                          Eigen::VectorXf* gradient) const;

  // The moving mean of training distances (d+ and d- averaged,
  // docs/method.md §4); 1 before any update. Imitation divides distances by it.
  double distance_mean() const;
  std::uint64_t distance_mean_updates() const;
  // mean <- momentum * mean + (1 - momentum) * batch_mean; the first update
  // sets mean = batch_mean.
  void update_distance_mean(double batch_mean, double momentum);
  void set_distance_mean(double mean, std::uint64_t updates);
  // |a - b| / distance_mean().
  double normalized_distance(const Eigen::Ref<const Eigen::VectorXf>& a,
                             const Eigen::Ref<const Eigen::VectorXf>& b) const;

  // Name of the kernel set a precision runs on: for kFp32 "avx512", "avx2"
  // or "generic", the best the CPU supports, or lower if the environment
  // variable SPATIALREL_ISA (generic|avx2|avx512|amx) says so (read once);
  // for kBf16 "amx-bf16", or the fp32 set where bf16 falls back.
  static const char* kernel_isa(Precision precision = Precision::kFp32);
  // What a requested precision runs as on this machine: kBf16 only where
  // the AMX kernels are available.
  static Precision effective_precision(Precision requested);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialrel
