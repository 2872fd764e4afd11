#include <algorithm>
#include <cmath>
#include <sstream>

#include "nn/plan.hpp"
#include "spatialrel/network.hpp"

namespace spatialrel {

NetworkArchitecture NetworkArchitecture::Paper(int resolution) {
  NetworkArchitecture a;
  a.resolution = resolution;
  const int filters[] = {32, 42, 64, 64, 128, 128, 128};
  const int kernels[] = {10, 8, 6, 4, 4, 4, 2};
  for (int i = 0; i < 7; ++i) {
    a.view_layers.push_back(LayerSpec::Conv(filters[i], kernels[i]));
    a.view_layers.push_back(LayerSpec::Elu());
    if (i < 5) a.view_layers.push_back(LayerSpec::MaxPool());
  }
  a.fusion_layers = {LayerSpec::Dense(64), LayerSpec::Elu(), LayerSpec::Dropout(0.5)};
  return a;
}

bool NetworkArchitecture::IsValid(std::string* why) const {
  nn::Plan plan;
  std::string reason;
  const bool ok = nn::compile_plan(*this, &plan, &reason);
  if (!ok && why != nullptr) *why = reason;
  return ok;
}

int NetworkArchitecture::embedding_size() const {
  nn::Plan plan;
  if (!nn::compile_plan(*this, &plan, nullptr)) return 0;
  return plan.dense.back().out;
}

double NetworkArchitecture::forward_flops() const {
  nn::Plan plan;
  if (!nn::compile_plan(*this, &plan, nullptr)) return 0;
  double f = 0;
  for (const auto& s : plan.conv) f += static_cast<double>(s.geo.flops());
  f *= views;
  for (const auto& d : plan.dense) f += 2.0 * d.in * d.out;
  return f;
}

std::string NetworkArchitecture::Describe() const {
  std::ostringstream s;
  s << "input " << views << " views x " << channels_per_view << " channels of " << resolution
    << "x" << resolution << "\n";
  nn::Plan plan;
  std::string why;
  if (!nn::compile_plan(*this, &plan, &why)) return s.str() + "invalid: " + why + "\n";
  for (const auto& c : plan.conv) {
    s << "conv " << c.geo.co << "@" << c.geo.k << "x" << c.geo.k << " " << c.geo.H << "x"
      << c.geo.W << (c.elu ? " elu" : "") << (c.pool ? " maxpool" : "") << " -> " << c.out_h
      << "x" << c.out_w << "\n";
  }
  s << "concat " << plan.features << "\n";
  for (const auto& d : plan.dense) {
    s << "dense " << d.in << " -> " << d.out << (d.elu ? " elu" : "");
    if (d.dropout > 0) s << " dropout " << d.dropout;
    s << "\n";
  }
  return s.str();
}

bool NetworkArchitecture::operator==(const NetworkArchitecture& o) const {
  return resolution == o.resolution && views == o.views &&
         channels_per_view == o.channels_per_view && view_layers == o.view_layers &&
         fusion_layers == o.fusion_layers && input_scale == o.input_scale &&
         input_offset == o.input_offset;
}

namespace nn {

namespace {
bool fail(std::string* why, const std::string& m) {
  if (why != nullptr) *why = m;
  return false;
}
}  // namespace

bool prefer_channel_vector(const ConvGeometry& geo, int outputs) {
  const int block = conv_co_block(outputs);
  const double direct = static_cast<double>(geo.positions) * ((outputs + block - 1) / block * block);
  const double cv = static_cast<double>(geo.H) * geo.W * co_stride(outputs);
  return cv < 0.98 * direct;
}

bool compile_plan(const NetworkArchitecture& a, Plan* plan, std::string* why) {
  *plan = Plan();
  // Limits keep every size comfortably inside int and guard model files.
  if (a.resolution < 1 || a.resolution > 4096) return fail(why, "resolution must be in [1, 4096]");
  if (a.views < 1 || a.views > 16) return fail(why, "views must be in [1, 16]");
  if (a.channels_per_view < 1 || a.channels_per_view > 64)
    return fail(why, "channels_per_view must be in [1, 64]");
  if (!std::isfinite(a.input_scale) || !std::isfinite(a.input_offset) || a.input_scale == 0)
    return fail(why, "input_scale must be finite and non-zero, input_offset finite");
  if (a.view_layers.empty() || a.view_layers.front().type != LayerSpec::Type::kConv)
    return fail(why, "view_layers must start with a conv layer");
  int h = a.resolution, w = a.resolution, c = a.channels_per_view;
  std::ptrdiff_t params = 0, packed = 0, arena = 0, scratch = 0, dout_t = 0, dwt = 0;
  for (std::size_t i = 0; i < a.view_layers.size(); ++i) {
    const LayerSpec& l = a.view_layers[i];
    if (l.type != LayerSpec::Type::kConv) {
      return fail(why, "view layer " + std::to_string(i) +
                           ": expected conv (an elu or maxpool must follow a conv)");
    }
    if (l.units < 1 || l.units > 4096) return fail(why, "conv filters must be in [1, 4096]");
    if (l.kernel < 1 || l.kernel > 31) return fail(why, "conv kernel must be in [1, 31]");
    ConvStage s;
    s.geo = ConvGeometry(c, l.units, l.kernel, h, w);
    if (i + 1 < a.view_layers.size() && a.view_layers[i + 1].type == LayerSpec::Type::kElu) {
      s.elu = true;
      ++i;
    }
    if (i + 1 < a.view_layers.size() && a.view_layers[i + 1].type == LayerSpec::Type::kMaxPool) {
      s.pool = true;
      ++i;
    }
    s.out_h = s.pool ? pooled_size(h) : h;
    s.out_w = s.pool ? pooled_size(w) : w;
    s.weight_offset = params;
    params += static_cast<std::ptrdiff_t>(s.geo.co) * s.geo.ci * s.geo.k * s.geo.k;
    s.bias_offset = params;
    params += s.geo.co;
    s.cv_forward = prefer_channel_vector(s.geo, s.geo.co);
    s.cv_backward = prefer_channel_vector(s.geo, s.geo.ci);
    s.packed_offset = packed;
    packed += s.cv_forward ? packed_transposed_size(s.geo.co, s.geo.ci, s.geo.k)
                           : packed_conv_size(s.geo.co, s.geo.ci, s.geo.k);
    s.packed_flip_offset = packed;
    packed += s.cv_backward ? packed_transposed_size(s.geo.ci, s.geo.co, s.geo.k)
                            : packed_conv_size(s.geo.ci, s.geo.co, s.geo.k);
    s.arena_in = arena;
    arena += s.geo.ci * s.geo.in_plane;
    s.arena_out = arena;
    arena += s.geo.co * s.geo.positions;
    scratch = std::max({scratch, s.geo.co * s.geo.in_plane, s.geo.ci * s.geo.positions});
    dout_t = std::max(dout_t, s.geo.dout_t_size());
    s.dwt_offset = dwt;
    dwt += static_cast<std::ptrdiff_t>(s.geo.ci) * s.geo.k * s.geo.k * co_stride(s.geo.co);
    plan->conv.push_back(s);
    h = s.out_h;
    w = s.out_w;
    c = s.geo.co;
  }
  plan->view_features = static_cast<std::ptrdiff_t>(c) * h * w;
  const std::ptrdiff_t features = plan->view_features * a.views;
  if (features > (1 << 26)) return fail(why, "concatenated features too large");
  plan->features = static_cast<int>(features);
  if (a.fusion_layers.empty() || a.fusion_layers.front().type != LayerSpec::Type::kDense)
    return fail(why, "fusion_layers must start with a dense layer");
  int in = plan->features;
  for (std::size_t i = 0; i < a.fusion_layers.size(); ++i) {
    const LayerSpec& l = a.fusion_layers[i];
    if (l.type != LayerSpec::Type::kDense) {
      return fail(why, "fusion layer " + std::to_string(i) +
                           ": expected dense (an elu or dropout must follow a dense)");
    }
    if (l.units < 1 || l.units > 65536) return fail(why, "dense units must be in [1, 65536]");
    DenseStage d;
    d.in = in;
    d.out = l.units;
    if (i + 1 < a.fusion_layers.size() && a.fusion_layers[i + 1].type == LayerSpec::Type::kElu) {
      d.elu = true;
      ++i;
    }
    if (i + 1 < a.fusion_layers.size() &&
        a.fusion_layers[i + 1].type == LayerSpec::Type::kDropout) {
      d.dropout = a.fusion_layers[i + 1].rate;
      if (!(d.dropout >= 0 && d.dropout < 1)) return fail(why, "dropout rate must be in [0, 1)");
      ++i;
    }
    d.weight_offset = params;
    params += static_cast<std::ptrdiff_t>(d.in) * d.out;
    d.bias_offset = params;
    params += d.out;
    plan->dense.push_back(d);
    in = d.out;
  }
  if (params > (std::ptrdiff_t(1) << 31)) return fail(why, "too many parameters");
  plan->parameters = params;
  plan->packed_size = packed;
  plan->arena_size = arena;
  plan->scratch_size = scratch;
  plan->dout_t_size = dout_t;
  plan->dwt_size = dwt;
  return true;
}

}  // namespace nn
}  // namespace spatialrel
