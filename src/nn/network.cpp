#include "spatialrel/network.hpp"

#include <algorithm>
#include <cmath>

#include "nn/engine.hpp"
#include "nn/amx.hpp"
#include "nn/kernels.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel {

const char* to_string(Precision precision) {
  return precision == Precision::kBf16 ? "bf16" : "fp32";
}

bool parse_precision(const std::string& text, Precision* precision) {
  if (text == "fp32") {
    *precision = Precision::kFp32;
  } else if (text == "bf16") {
    *precision = Precision::kBf16;
  } else {
    return false;
  }
  return true;
}

struct ForwardTape::Impl {
  const void* network = nullptr;  // the Network::Impl that filled it
  nn::Engine<float>::Tape tape;
};

ForwardTape::ForwardTape() : impl_(std::make_unique<Impl>()) {}
ForwardTape::~ForwardTape() = default;
ForwardTape::ForwardTape(ForwardTape&&) noexcept = default;
ForwardTape& ForwardTape::operator=(ForwardTape&&) noexcept = default;

struct Network::Impl {
  explicit Impl(const NetworkArchitecture& a) : engine(a) {}
  nn::Engine<float> engine;
  double distance_mean = 1.0;
  std::uint64_t distance_updates = 0;
};

Network::Network() : Network(NetworkArchitecture::Paper()) {}

Network::Network(const NetworkArchitecture& architecture, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(architecture)) {
  impl_->engine.initialize(seed);
}

Network::Network(const Network& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
Network& Network::operator=(const Network& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
Network::Network(Network&&) noexcept = default;
Network& Network::operator=(Network&&) noexcept = default;
Network::~Network() = default;

const NetworkArchitecture& Network::architecture() const { return impl_->engine.architecture(); }
std::ptrdiff_t Network::parameter_count() const { return impl_->engine.plan().parameters; }
const Eigen::VectorXf& Network::parameters() const { return impl_->engine.parameters(); }

void Network::set_parameters(const Eigen::VectorXf& p) {
  if (p.size() != parameter_count()) {
    throw DataError("set_parameters: " + std::to_string(p.size()) + " values, the network has " +
                    std::to_string(parameter_count()));
  }
  if (!p.allFinite()) throw DataError("set_parameters: non-finite parameter");
  impl_->engine.set_parameters(p);
}

Eigen::MatrixXf Network::embed(const Eigen::Ref<const Eigen::MatrixXf>& scenes,
                               Precision precision) const {
  return impl_->engine.forward(scenes, nullptr, nullptr, precision);
}

Eigen::MatrixXf Network::embed(const Eigen::Ref<const Eigen::MatrixXf>& scenes,
                               ForwardTape* tape, Precision precision) const {
  if (tape == nullptr) return embed(scenes, precision);
  tape->impl_->network = impl_.get();
  return impl_->engine.forward(scenes, &tape->impl_->tape, nullptr, precision);
}

Eigen::VectorXf Network::embed(const Projection& projection, ForwardTape* tape,
                               Precision precision) const {
  const NetworkArchitecture& a = architecture();
  if (projection.resolution() != a.resolution || a.input_channels() != Projection::kChannels) {
    throw DataError("the projection is " + std::to_string(projection.resolution()) + " px with " +
                    std::to_string(Projection::kChannels) + " channels, the network takes " +
                    std::to_string(a.resolution) + " px with " + std::to_string(a.input_channels()));
  }
  const Eigen::Map<const Eigen::VectorXf> images(projection.images().data(), a.input_size());
  return embed(images, tape, precision).col(0);
}

Eigen::MatrixXf Network::input_gradient(const ForwardTape& tape,
                                        const Eigen::Ref<const Eigen::MatrixXf>& dembeddings) const {
  const nn::Engine<float>::Tape& t = tape.impl_->tape;
  const bool filled = t.precision == Precision::kBf16 ? t.images.data() != nullptr
                                                       : t.arenas != nullptr;
  if (tape.impl_->network != impl_.get() || !filled) {
    throw DataError("input_gradient: the tape was not filled by embed() of this network");
  }
  Eigen::MatrixXf dinput;
  impl_->engine.backward(tape.impl_->tape, dembeddings, &dinput, nullptr);
  return dinput;
}

TripletStats Network::triplet_gradient(const Eigen::Ref<const Eigen::MatrixXf>& triplets,
                                       const LossOptions& loss, std::uint64_t dropout_seed,
                                       Eigen::VectorXf* gradient, ForwardTape* workspace,
                                       const std::vector<int>* labels,
                                       Precision precision) const {
  nn::Engine<float>::Tape local;
  nn::Engine<float>::Tape& tape = workspace != nullptr ? workspace->impl_->tape : local;
  if (workspace != nullptr) workspace->impl_->network = impl_.get();
  const Eigen::MatrixXf e = impl_->engine.forward(triplets, &tape, &dropout_seed, precision);
  Eigen::MatrixXf de;
  const TripletStats stats =
      labels != nullptr ? triplet_loss(loss, e, *labels, gradient != nullptr ? &de : nullptr)
                        : triplet_loss(loss, e, gradient != nullptr ? &de : nullptr);
  if (gradient != nullptr) {
    gradient->setZero(parameter_count());
    impl_->engine.backward(tape, de, nullptr, gradient);
  }
  return stats;
}

Eigen::MatrixXf Network::forward_train(const Eigen::Ref<const Eigen::MatrixXf>& scenes,
                                       std::uint64_t dropout_seed, std::ptrdiff_t first_column,
                                       ForwardTape* tape, Precision precision) const {
  SPATIALREL_CHECK(tape != nullptr, "forward_train needs a tape");
  if (first_column < 0) throw DataError("forward_train: negative first column");
  tape->impl_->network = impl_.get();
  return impl_->engine.forward(scenes, &tape->impl_->tape, &dropout_seed, precision, first_column);
}

void Network::parameter_gradient(const ForwardTape& tape,
                                 const Eigen::Ref<const Eigen::MatrixXf>& dembeddings,
                                 Eigen::VectorXf* gradient) const {
  SPATIALREL_CHECK(gradient != nullptr, "parameter_gradient needs a gradient vector");
  const nn::Engine<float>::Tape& t = tape.impl_->tape;
  const bool filled = t.precision == Precision::kBf16 ? t.images.data() != nullptr
                                                       : t.arenas != nullptr;
  if (tape.impl_->network != impl_.get() || !filled) {
    throw DataError("parameter_gradient: the tape was not filled by forward_train() of this network");
  }
  if (gradient->size() != parameter_count()) {
    throw DataError("parameter_gradient: the gradient has " + std::to_string(gradient->size()) +
                    " values, the network " + std::to_string(parameter_count()));
  }
  impl_->engine.backward(t, dembeddings, nullptr, gradient);
}

double Network::distance_mean() const { return impl_->distance_mean; }
std::uint64_t Network::distance_mean_updates() const { return impl_->distance_updates; }

void Network::update_distance_mean(double batch_mean, double momentum) {
  if (!(std::isfinite(batch_mean) && batch_mean >= 0)) {
    throw DataError("distance mean update: batch mean must be finite and >= 0");
  }
  if (!(momentum >= 0 && momentum < 1)) throw OptionsError("distance mean momentum not in [0, 1)");
  impl_->distance_mean = impl_->distance_updates == 0
                             ? batch_mean
                             : momentum * impl_->distance_mean + (1 - momentum) * batch_mean;
  impl_->distance_mean = std::max(impl_->distance_mean, 1e-12);  // stays a valid divisor
  ++impl_->distance_updates;
}

void Network::set_distance_mean(double mean, std::uint64_t updates) {
  if (!(std::isfinite(mean) && mean > 0)) throw DataError("distance mean must be finite and > 0");
  impl_->distance_mean = mean;
  impl_->distance_updates = updates;
}

double Network::normalized_distance(const Eigen::Ref<const Eigen::VectorXf>& a,
                                    const Eigen::Ref<const Eigen::VectorXf>& b) const {
  return static_cast<double>((a - b).norm()) / impl_->distance_mean;
}

const char* Network::kernel_isa(Precision precision) {
  if (precision == Precision::kBf16 && nn::amx_kernels() != nullptr) return nn::amx_kernels()->isa;
  return nn::kernels<float>().isa;
}

Precision Network::effective_precision(Precision requested) {
  return requested == Precision::kBf16 && nn::amx_kernels() != nullptr ? Precision::kBf16
                                                                        : Precision::kFp32;
}

}  // namespace spatialrel
