// The sibling network's forward and backward passes, templated on the scalar
// so that the gradient tests run this very code in double precision
// (the public Network uses Engine<float>).
//
// Execution: every view of every scene is one "image" that runs through the
// conv stages in the padded layouts of kernels.hpp. With many images each
// OpenMP thread takes whole images (no synchronisation inside a pass);
// with few (imitation, batch 1) the images run one after another and every
// convolution is split over the threads instead.
//
// Precision::kBf16 runs the same passes through engine_bf16.hpp (float
// engines only, where amx_kernels() offers the tiles); everything else
// falls back to the fp32 kernels.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "nn/amx.hpp"
#include "nn/engine_bf16.hpp"
#include "nn/plan.hpp"

namespace spatialrel::nn {

template <typename S>
class Engine {
 public:
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;

  // Activations of one forward pass (see ForwardTape).
  struct Tape {
    int scenes = 0;
    std::unique_ptr<S[]> arenas;  // images x plan.arena_size
    std::ptrdiff_t capacity = 0;  // values allocated in arenas (reused by later passes)
    Mat features;                 // plan.features x scenes
    std::vector<Mat> dense_out;   // per dense stage, after ELU, before dropout
    std::vector<Mat> masks;       // per dense stage: dropout scale (empty: none)
    Precision precision = Precision::kFp32;  // of the pass that filled it
    AlignedBuffer<std::uint8_t> images;       // bf16 passes: images x tape_bytes()
  };

  // Throws OptionsError for an invalid architecture. Parameters are zero.
  explicit Engine(const NetworkArchitecture& arch);

  // Whether a remainder of fewer images than threads is split over the
  // threads (see whole_images() in engine.cpp). The results are the same
  // either way; kAlways / kNever exist for tests and measurements.
  enum class SplitPolicy { kAuto, kAlways, kNever };
  void set_split_policy(SplitPolicy p) { split_ = p; }

  const NetworkArchitecture& architecture() const { return arch_; }
  const Plan& plan() const { return plan_; }
  const Bf16Path& bf16_path() const { return bf16_; }
  const Vec& parameters() const { return params_; }
  // Replaces the parameters and repacks the conv weights.
  void set_parameters(const Vec& p);
  // Gaussian weights with variance 2.1 / fan_in, zero biases.
  void initialize(std::uint64_t seed);

  // Embeddings (embedding x N) of N scene columns. With a tape the
  // activations are kept for backward(); `dropout_seed` non-null turns the
  // dropout layers on (training). The columns get the dropout masks of
  // columns [dropout_column, dropout_column + N) of a pass over a whole
  // batch, so a batch passed in blocks is masked as when passed at once.
  Mat forward(const Eigen::Ref<const Mat>& scenes, Tape* tape, const std::uint64_t* dropout_seed,
              Precision precision = Precision::kFp32, std::ptrdiff_t dropout_column = 0) const;

  // The precision a request runs as: kBf16 for float engines with AMX
  // kernels, kFp32 otherwise.
  Precision effective(Precision requested) const;
  // Replaces the AMX kernels (null: none, bf16 falls back to fp32), for the
  // tests of the fallback. Not thread-safe (like set_parameters).
  void set_amx_kernels(const AmxKernels* kernels);
  // From dL/d(embeddings) of the tape's pass: dL/d(raw scenes) into *dinput
  // (resized; null to skip) and dL/dparameters ADDED to *dparams (null to
  // skip, which also skips every weight-gradient computation).
  void backward(const Tape& tape, const Eigen::Ref<const Mat>& dembedding, Mat* dinput,
                Vec* dparams) const;

 private:
  std::ptrdiff_t whole_images(std::ptrdiff_t images, bool weight_gradients) const;
  void forward_image(const S* raw, S* arena, S* features, bool parallel) const;
  // Scratch of one thread's backward pass; weight gradients accumulate in
  // `dparams` (biases) and `dwt` (conv weights, transposed).
  struct Scratch {
    std::vector<S> a, b, dout_t;
    std::vector<S> dwt;
  };
  void backward_image(const S* arena, const S* dfeatures, S* draw, S* dparams, Scratch* s,
                      bool parallel) const;

  NetworkArchitecture arch_;
  Plan plan_;
  Vec params_;
  std::vector<S> packed_;  // forward and flipped conv weights, see plan
  SplitPolicy split_ = SplitPolicy::kAuto;
  const AmxKernels* amx_ = nullptr;  // float engines: amx_kernels()
  Bf16Path bf16_;                    // built and packed while amx_ is set
};

}  // namespace spatialrel::nn
