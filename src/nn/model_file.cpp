#include "spatialrel/model_file.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "core/atomic_file.hpp"
#include "nn/plan.hpp"
#include "spatialrel/error.hpp"

namespace spatialrel {

namespace {

constexpr char kMagic[8] = {'S', 'R', 'N', 'E', 'T', 'M', 'D', 'L'};
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8;
constexpr std::size_t kChecksumBytes = 8;
constexpr std::size_t kMaxFileBytes = std::size_t(8) << 30;
constexpr std::uint32_t kMaxString = 1u << 20;
constexpr std::uint32_t kMaxLayers = 1024;
constexpr std::uint32_t kMaxSettings = 1u << 16;

std::uint64_t fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

class Writer {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f64(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, 8);
    u64(b);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    out_ += s;
  }
  void floats(const Eigen::VectorXf& v) {
    u64(static_cast<std::uint64_t>(v.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      std::uint32_t b;
      std::memcpy(&b, &v[i], 4);
      u32(b);
    }
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

// Reads the payload; every read checks the remaining size first, so a
// corrupt count can never cause a huge allocation or a read past the end.
class Reader {
 public:
  Reader(const std::string& path, const char* data, std::size_t n)
      : path_(path), p_(data), end_(data + n) {}
  [[noreturn]] void fail(const std::string& what) const { throw FormatError(path_, what); }
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }
  void need(std::size_t n, const char* what) const {
    if (left() < n) fail(std::string("truncated payload while reading ") + what);
  }
  std::uint8_t u8(const char* what) {
    need(1, what);
    return static_cast<std::uint8_t>(*p_++);
  }
  std::uint32_t u32(const char* what) {
    need(4, what);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(static_cast<unsigned char>(p_[i])) << (8 * i);
    p_ += 4;
    return v;
  }
  std::uint64_t u64(const char* what) {
    need(8, what);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= std::uint64_t(static_cast<unsigned char>(p_[i])) << (8 * i);
    p_ += 8;
    return v;
  }
  std::int32_t i32(const char* what) { return static_cast<std::int32_t>(u32(what)); }
  double f64(const char* what) {
    const std::uint64_t b = u64(what);
    double v;
    std::memcpy(&v, &b, 8);
    return v;
  }
  std::string str(const char* what) {
    const std::uint32_t n = u32(what);
    if (n > kMaxString) fail(std::string(what) + " longer than 1 MiB");
    need(n, what);
    std::string s(p_, n);
    p_ += n;
    return s;
  }
  Eigen::VectorXf floats(const char* what) {
    const std::uint64_t n = u64(what);
    if (n > left() / 4) fail(std::string("truncated payload: ") + what + " count exceeds the file");
    Eigen::VectorXf v(static_cast<Eigen::Index>(n));
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::uint32_t b = u32(what);
      std::memcpy(&v[static_cast<Eigen::Index>(i)], &b, 4);
    }
    return v;
  }

 private:
  std::string path_;
  const char* p_;
  const char* end_;
};

void write_layers(Writer& w, const std::vector<LayerSpec>& layers) {
  w.u32(static_cast<std::uint32_t>(layers.size()));
  for (const LayerSpec& l : layers) {
    w.u32(static_cast<std::uint32_t>(l.type));
    w.i32(l.units);
    w.i32(l.kernel);
    w.f64(l.rate);
  }
}

std::vector<LayerSpec> read_layers(Reader& r) {
  const std::uint32_t n = r.u32("layer count");
  if (n > kMaxLayers) r.fail("implausible layer count " + std::to_string(n));
  std::vector<LayerSpec> layers(n);
  for (LayerSpec& l : layers) {
    const std::uint32_t t = r.u32("layer type");
    if (t > static_cast<std::uint32_t>(LayerSpec::Type::kDropout))
      r.fail("unknown layer type " + std::to_string(t));
    l.type = static_cast<LayerSpec::Type>(t);
    l.units = r.i32("layer units");
    l.kernel = r.i32("layer kernel");
    l.rate = r.f64("layer rate");
  }
  return layers;
}

// The projection block (version 2; the metric span from version 3). The
// resolution is the architecture's and is not stored twice.
void write_projection(Writer& w, const ProjectionOptions& p) {
  w.f64(p.depth_bias);
  w.f64(p.extent_quantum);
  w.u32(static_cast<std::uint32_t>(p.gradient_kernel));
  w.i32(p.gradient_kernel_size);
  w.f64(p.empty_threshold);
  w.f64(p.image_axis_gain);
  w.u8(p.differentiate_normalization ? 1 : 0);
  w.f64(p.metric_span);
}

ProjectionOptions read_projection(Reader& r, int resolution, std::uint32_t version) {
  ProjectionOptions p;
  p.resolution = resolution;
  p.depth_bias = static_cast<float>(r.f64("projection depth bias"));
  p.extent_quantum = r.f64("projection extent quantum");
  const std::uint32_t kernel = r.u32("projection gradient kernel");
  if (kernel > static_cast<std::uint32_t>(GradientKernel::kSobel))
    r.fail("unknown gradient kernel " + std::to_string(kernel));
  p.gradient_kernel = static_cast<GradientKernel>(kernel);
  p.gradient_kernel_size = r.i32("projection gradient kernel size");
  p.empty_threshold = static_cast<float>(r.f64("projection empty threshold"));
  p.image_axis_gain = static_cast<float>(r.f64("projection image-axis gain"));
  const std::uint8_t differentiate = r.u8("projection normalisation flag");
  if (differentiate > 1) r.fail("invalid projection normalisation flag");
  p.differentiate_normalization = differentiate == 1;
  if (version >= 3) p.metric_span = r.f64("projection metric span");
  std::string why;
  if (!p.IsValid(&why)) r.fail("invalid projection options: " + why);
  return p;
}

// Version 1 kept the projection's forward settings as strings.
ProjectionOptions projection_from_v1_settings(const Reader& r, int resolution,
                                              std::map<std::string, std::string>* settings) {
  ProjectionOptions p;
  p.resolution = resolution;
  auto take = [&](const char* key, auto* value) {
    const auto it = settings->find(key);
    if (it == settings->end()) return;
    try {
      std::size_t used = 0;
      const double v = std::stod(it->second, &used);
      if (used != it->second.size()) throw std::invalid_argument(key);
      *value = static_cast<std::remove_pointer_t<decltype(value)>>(v);
    } catch (const std::exception&) {
      r.fail(std::string("setting ") + key + " is not a number: '" + it->second.substr(0, 40) + "'");
    }
    settings->erase(it);
  };
  take("projection.depth_bias", &p.depth_bias);
  take("projection.extent_quantum", &p.extent_quantum);
  const auto res = settings->find("projection.resolution");
  if (res != settings->end()) {
    if (res->second != std::to_string(resolution))
      r.fail("setting projection.resolution = " + res->second.substr(0, 40) +
             " differs from the network's resolution " + std::to_string(resolution));
    settings->erase(res);
  }
  std::string why;
  if (!p.IsValid(&why)) r.fail("invalid projection settings: " + why);
  return p;
}

}  // namespace

void save_model(const std::string& path, const ModelFile& m) {
  Writer w;
  const NetworkArchitecture& a = m.network.architecture();
  std::string why;
  if (!m.projection.IsValid(&why)) throw DataError(path, "projection options: " + why);
  if (m.projection.resolution != a.resolution) {
    throw DataError(path, "the projection's resolution (" + std::to_string(m.projection.resolution) +
                              ") differs from the network's (" + std::to_string(a.resolution) + ")");
  }
  w.i32(a.resolution);
  w.i32(a.views);
  w.i32(a.channels_per_view);
  w.f64(a.input_scale);
  w.f64(a.input_offset);
  write_layers(w, a.view_layers);
  write_layers(w, a.fusion_layers);
  write_projection(w, m.projection);
  w.u32(static_cast<std::uint32_t>(m.settings.size()));
  for (const auto& [k, v] : m.settings) {
    if (k.size() > kMaxString || v.size() > kMaxString)
      throw DataError(path, "setting '" + k.substr(0, 40) + "' longer than 1 MiB");
    w.str(k);
    w.str(v);
  }
  w.str(m.training.dataset);
  w.u64(m.training.iterations);
  w.u64(m.training.seed);
  w.f64(m.network.distance_mean());
  w.u64(m.network.distance_mean_updates());
  w.floats(m.network.parameters());
  w.u8(m.optimizer.has_value() ? 1 : 0);
  if (m.optimizer) {
    const OptimizerOptions& o = m.optimizer->options();
    w.u32(static_cast<std::uint32_t>(o.type));
    for (double x : {o.learning_rate, o.min_learning_rate, o.sgdr_period_multiplier, o.momentum,
                     o.weight_decay, o.weight_decay_floor, o.adam_beta1, o.adam_beta2,
                     o.adam_epsilon})
      w.f64(x);
    w.i32(o.sgdr_period);
    w.u64(m.optimizer->steps());
    w.floats(m.optimizer->first_moment());
    w.floats(m.optimizer->second_moment());
  }
  const std::string payload = std::move(w.bytes());
  Writer file;
  file.bytes().append(kMagic, 8);
  file.u32(ModelFile::kFormatVersion);
  file.u32(0);
  file.u64(payload.size());
  file.bytes() += payload;
  file.u64(fnv1a(file.bytes().data(), file.bytes().size()));
  core::write_file_atomically(path, file.bytes());
}

ModelFile load_model(const std::string& path) {
  const std::string bytes = core::read_file(path, kMaxFileBytes);
  if (bytes.size() < kHeaderBytes + kChecksumBytes) {
    if (bytes.size() >= 8 && std::memcmp(bytes.data(), kMagic, 8) != 0)
      throw FormatError(path, "not a spatialrel model file (bad magic)");
    throw FormatError(path, "truncated model file (" + std::to_string(bytes.size()) + " bytes)");
  }
  if (std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw FormatError(path, "not a spatialrel model file (bad magic)");
  Reader header(path, bytes.data() + 8, kHeaderBytes - 8);
  const std::uint32_t version = header.u32("version");
  if (version < 1 || version > ModelFile::kFormatVersion) {
    throw FormatError(path, "unsupported model format version " + std::to_string(version) +
                                " (this build reads versions 1 to " +
                                std::to_string(ModelFile::kFormatVersion) + ")");
  }
  header.u32("reserved");
  const std::uint64_t payload_size = header.u64("payload size");
  const std::size_t actual = bytes.size() - kHeaderBytes - kChecksumBytes;
  if (payload_size != actual) {
    throw FormatError(path, payload_size > actual
                                ? "truncated model file (header announces " +
                                      std::to_string(payload_size) + " payload bytes, " +
                                      std::to_string(actual) + " present)"
                                : "model file has trailing bytes after the payload");
  }
  Reader tail(path, bytes.data() + bytes.size() - kChecksumBytes, kChecksumBytes);
  if (tail.u64("checksum") != fnv1a(bytes.data(), bytes.size() - kChecksumBytes))
    throw FormatError(path, "checksum mismatch (the file is corrupt)");

  Reader r(path, bytes.data() + kHeaderBytes, actual);
  NetworkArchitecture a;
  a.resolution = r.i32("resolution");
  a.views = r.i32("views");
  a.channels_per_view = r.i32("channels per view");
  a.input_scale = r.f64("input scale");
  a.input_offset = r.f64("input offset");
  a.view_layers = read_layers(r);
  a.fusion_layers = read_layers(r);
  std::string why;
  nn::Plan plan;
  if (!nn::compile_plan(a, &plan, &why)) r.fail("invalid architecture: " + why);
  ProjectionOptions projection;
  if (version >= 2) projection = read_projection(r, a.resolution, version);

  std::map<std::string, std::string> settings;
  const std::uint32_t n_settings = r.u32("settings count");
  if (n_settings > kMaxSettings) r.fail("implausible settings count");
  for (std::uint32_t i = 0; i < n_settings; ++i) {
    std::string k = r.str("setting key");
    settings[k] = r.str("setting value");
  }
  if (version == 1) projection = projection_from_v1_settings(r, a.resolution, &settings);
  TrainingMetadata training;
  training.dataset = r.str("dataset name");
  training.iterations = r.u64("iterations");
  training.seed = r.u64("seed");
  const double mean = r.f64("distance mean");
  const std::uint64_t updates = r.u64("distance mean updates");
  if (!(std::isfinite(mean) && mean > 0)) r.fail("invalid distance mean");
  const Eigen::VectorXf params = r.floats("weights");
  if (params.size() != plan.parameters) {
    r.fail("wrong architecture: " + std::to_string(params.size()) +
           " weights stored, the architecture needs " + std::to_string(plan.parameters));
  }
  if (!params.allFinite()) r.fail("non-finite weight");
  ModelFile m{Network(a, 0), std::move(settings), std::move(training), std::nullopt, projection};
  m.network.set_parameters(params);
  m.network.set_distance_mean(mean, updates);
  const std::uint8_t has_optimizer = r.u8("optimizer flag");
  if (has_optimizer > 1) r.fail("invalid optimizer flag");
  if (has_optimizer == 1) {
    OptimizerOptions o;
    const std::uint32_t type = r.u32("optimizer type");
    if (type > static_cast<std::uint32_t>(OptimizerOptions::Type::kAdam))
      r.fail("unknown optimizer type " + std::to_string(type));
    o.type = static_cast<OptimizerOptions::Type>(type);
    for (double* x : {&o.learning_rate, &o.min_learning_rate, &o.sgdr_period_multiplier,
                      &o.momentum, &o.weight_decay, &o.weight_decay_floor, &o.adam_beta1,
                      &o.adam_beta2, &o.adam_epsilon})
      *x = r.f64("optimizer options");
    o.sgdr_period = r.i32("optimizer period");
    if (!o.IsValid(&why)) r.fail("invalid optimizer options: " + why);
    const std::uint64_t steps = r.u64("optimizer steps");
    const Eigen::VectorXf first = r.floats("optimizer state");
    const Eigen::VectorXf second = r.floats("optimizer state");
    Optimizer opt(o, plan.parameters);
    try {
      opt.set_state(steps, first, second);
    } catch (const DataError& e) {
      r.fail(e.problem());
    }
    m.optimizer = std::move(opt);
  }
  if (r.left() != 0) r.fail("unexpected bytes after the last section");
  return m;
}

ModelFile load_model(const std::string& path, const NetworkArchitecture& expected) {
  ModelFile m = load_model(path);
  if (m.network.architecture() != expected) {
    throw FormatError(path, "wrong architecture: the file holds\n" +
                                m.network.architecture().Describe() + "expected\n" +
                                expected.Describe());
  }
  return m;
}

}  // namespace spatialrel
