#include "engine/model/dpt_head.hpp"

#include <cmath>
#include <stdexcept>

#include "engine/tables/uv_pos_embed.hpp"
#include "graph/ops/conv.hpp"
#include "graph/ops/dpt_activation.hpp"
#include "graph/ops/elementwise.hpp"
#include "graph/ops/linear.hpp"
#include "graph/ops/norm.hpp"
#include "graph/ops/pointwise.hpp"

namespace longstream::model {

namespace ops = graph::ops;
using graph::Shape;
using graph::Tensor;

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("DPT head: " + message);
}

// [C, rows, cols] -> [rows * cols, C] at `row0` of a [total_rows, C] table (zeros elsewhere).
void place_hwc(const std::vector<float>& chw, int64_t C, int64_t plane, std::vector<float>& table, int64_t row0) {
  for (int64_t c = 0; c < C; ++c)
    for (int64_t i = 0; i < plane; ++i) table[size_t((row0 + i) * C + c)] = chw[size_t(c * plane + i)];
}

bool same_geometry(const DptPosTables& t, const DptInput& in) {
  return t.tokens_per_frame == in.tokens_per_frame && t.patch_start == in.patch_start && t.patch_h == in.patch_h &&
         t.patch_w == in.patch_w && t.image_h == in.image_h && t.image_w == in.image_w;
}

DptPosTables make_tables(GraphBuilder& b, const DptInput& in) {
  const auto& cfg = b.config();
  DptPosTables t{in.tokens_per_frame, in.patch_start, in.patch_h, in.patch_w, in.image_h, in.image_w, {}, {}};
  const double aspect = double(in.image_w) / double(in.image_h);
  const float ratio = float(cfg.dpt_pos_embed_ratio);
  const int64_t n = in.patch_h * in.patch_w;
  for (int oc : cfg.dpt_out_channels) {
    std::vector<float> table(size_t(in.tokens_per_frame * oc), 0.0f);
    place_hwc(tables::uv_pos_embed_scaled(size_t(oc), size_t(in.patch_h), size_t(in.patch_w), aspect, ratio), oc, n,
              table, in.patch_start);
    t.taps.push_back(b.table("dpt_pe_" + std::to_string(oc), Shape{in.tokens_per_frame, oc}, table));
  }
  const int64_t cc = cfg.dpt_features / 2, plane = in.image_h * in.image_w;
  std::vector<float> full(size_t(plane * cc));
  place_hwc(tables::uv_pos_embed_scaled(size_t(cc), size_t(in.image_h), size_t(in.image_w), aspect, ratio), cc, plane,
            full, 0);
  t.full = b.table("dpt_pe_full", Shape{plane, cc}, full);
  return t;
}

void check_input(const weights::ModelConfig& cfg, const DptInput& in) {
  require(in.taps.size() == cfg.dpt_layers.size() && cfg.dpt_out_channels.size() == 4,
          "expects " + std::to_string(cfg.dpt_layers.size()) + " taps (dpt_layers), got " + std::to_string(in.taps.size()));
  require(in.frames >= 1 && in.patch_h >= 1 && in.patch_w >= 1, "empty frame or patch grid");
  require(in.patch_start >= 0 && in.patch_start + in.patch_h * in.patch_w <= in.tokens_per_frame,
          "patches [" + std::to_string(in.patch_start) + ", +" + std::to_string(in.patch_h * in.patch_w) +
              ") do not fit in " + std::to_string(in.tokens_per_frame) + " tokens per frame");
  require(in.image_h == in.patch_h * cfg.patch_size && in.image_w == in.patch_w * cfg.patch_size,
          "image " + std::to_string(in.image_h) + "x" + std::to_string(in.image_w) + " is not the patch grid times " +
              std::to_string(cfg.patch_size));
  const int64_t D = 2 * int64_t{cfg.embed_dim};
  for (const Tensor& t : in.taps)
    require(t.valid() && t.numel() == in.frames * in.tokens_per_frame * D && t.shape.last() == D,
            "tap " + t.shape.str() + " is not [frames * P, 2C] = [" + std::to_string(in.frames * in.tokens_per_frame) +
                ", " + std::to_string(D) + "]");
  require(!in.scale.valid() || in.scale.numel() == 1, "scale must have one element");
  require(cfg.dpt_pos_embed, "dpt_pos_embed=false is not supported");
  require(cfg.dpt_pos_embed_omega0 == 100.0, "dpt_pos_embed_omega0 must be 100");
}

// Builds one head's ops; `trace` collects frame 0's stages.
class HeadBuilder {
 public:
  HeadBuilder(GraphBuilder& b, const std::string& head, const DptInput& in, const DptPosTables& pe)
      : b_(b), g_(b.graph()), cfg_(b.config()), p_(head + "."), head_(head), in_(in), pe_(pe) {}

  DptOutput build() {
    const weights::DptOutput& out_spec = head_ == "depth_head" ? cfg_.depth_head : cfg_.point_head;
    const int64_t S = in_.frames, H = in_.image_h, W = in_.image_w;
    const int64_t hidden = b_.weights().get(p_ + "scratch.output_conv2.0.weight").shape()[0];
    std::vector<Tensor> taps = project_taps();
    Tensor hidden_all = g_.transient(Shape{S * H, W, hidden});
    for (int64_t f = 0; f < S; ++f) frame(f, taps, hidden_all.rows(f * H, H));
    // The last 1x1 conv and the activation are per pixel: all frames at once.
    Tensor pre = ops::conv2d(g_, hidden_all, w("scratch.output_conv2.2.weight"), w("scratch.output_conv2.2.bias"),
                             {.relu_input = true});
    const int64_t D = pre.shape[2];
    require(D == out_spec.output_dim, head_ + " output_conv2.2 has " + std::to_string(D) + " channels, config says " +
                                          std::to_string(out_spec.output_dim));
    auto act = ops::dpt_activation(g_, pre.reshape(Shape{S, H, W, D}), ops::dpt_activation_from_name(out_spec.activation),
                                   ops::dpt_activation_from_name(out_spec.conf_activation), in_.scale);
    DptOutput out;
    out.values = act.values;
    out.conf = act.conf;
    out.preactivation = pre;
    out.preactivation_frame0 = pre.rows(0, H);
    if (in_.trace) trace("preactivation", out.preactivation_frame0);
    out.trace_frame0 = std::move(trace_);
    return out;
  }

 private:
  Tensor w(const std::string& name) { return b_.w(p_ + name); }
  bool has(const std::string& name) const { return b_.weights().has(p_ + name); }
  void trace(const std::string& stage, const Tensor& t) {
    trace_[stage] = t;
    b_.trace(head_ + "/" + stage, t);
  }
  Tensor map_of(const Tensor& rows, int64_t h, int64_t w) const {
    return rows.reshape(Shape{h, w, rows.numel() / (h * w)});
  }

  // LayerNorm (shared by the taps) and the 1x1 projections plus 0.1 PE, over every token
  // of every frame (the special tokens ride along and are never read): [S * P, oc_k].
  std::vector<Tensor> project_taps() {
    const int64_t S = in_.frames, P = in_.tokens_per_frame, ps = in_.patch_start;
    const int64_t n = in_.patch_h * in_.patch_w, D = 2 * int64_t{cfg_.embed_dim};
    std::vector<Tensor> out;
    for (size_t k = 0; k < in_.taps.size(); ++k) {
      const std::string ks = std::to_string(k);
      Tensor normed = ops::layer_norm(g_, in_.taps[k].reshape(Shape{S * P, D}), D, w("norm.weight"), w("norm.bias"),
                                      float(cfg_.dpt_norm_eps));
      Tensor proj_w = w("projects." + ks + ".weight");
      const int64_t oc = proj_w.shape[0];
      proj_w = proj_w.reshape(Shape{oc, D});
      const Tensor& table = pe_.taps[k];
      require(table.shape[1] == oc, "projects." + ks + " has " + std::to_string(oc) + " channels, dpt_out_channels says " +
                                        std::to_string(table.shape[1]));
      Tensor t;
      if (S == 1 && !in_.trace) {
        // (conv + bias) + PE in the epilogue: the same float additions as the separate add.
        t = ops::linear(g_, normed, proj_w, w("projects." + ks + ".bias"),
                        {.epilogue = ops::Epilogue::Residual, .residual = table});
      } else {
        Tensor proj = ops::linear(g_, normed, proj_w, w("projects." + ks + ".bias"));
        t = ops::add(g_, proj, table);  // table [P, oc] broadcast over the frames
        if (in_.trace) {
          trace("project" + ks + "_out", map_of(proj.rows(ps, n), in_.patch_h, in_.patch_w));
          trace("resize" + ks + "_in", map_of(t.rows(ps, n), in_.patch_h, in_.patch_w));
        }
      }
      out.push_back(t);
    }
    return out;
  }

  // resize_layers.k: transposed conv (kernel = stride), identity, or 3x3 stride-2 conv.
  Tensor resize(size_t k, const Tensor& x) {
    const std::string name = "resize_layers." + std::to_string(k);
    if (!has(name + ".weight")) return x;
    Tensor rw = w(name + ".weight");
    const int64_t oc = x.shape[2];
    if (rw.shape.rank == 2) {
      const auto s = int64_t(std::lround(std::sqrt(double(rw.shape[0] / oc))));
      require(s * s * oc == rw.shape[0], name + " is not a square transposed conv over " + std::to_string(oc) + " channels");
      return ops::conv_transpose2d(g_, x, rw, w(name + ".bias"), s);
    }
    return ops::conv2d(g_, x, rw, w(name + ".bias"), {.stride = 2, .pad = 1});
  }

  // relu(x) + conv2(relu(conv1(relu(x)))): the in-place ReLU makes the skip carry relu(x).
  Tensor rcu(const std::string& unit, const Tensor& x) {
    Tensor t = ops::conv2d(g_, x, w(unit + ".conv1.weight"), w(unit + ".conv1.bias"), {.pad = 1, .relu_input = true});
    return ops::conv2d(g_, t, w(unit + ".conv2.weight"), w(unit + ".conv2.bias"),
                       {.pad = 1, .relu_input = true, .epilogue = ops::Epilogue::ReluResidual, .residual = x});
  }

  void frame(int64_t f, const std::vector<Tensor>& taps, const Tensor& hidden_out) {
    const int64_t P = in_.tokens_per_frame, n = in_.patch_h * in_.patch_w;
    const bool tr = in_.trace && f == 0;
    std::vector<Tensor> rn;
    for (size_t k = 0; k < taps.size(); ++k) {
      const std::string ks = std::to_string(k);
      Tensor x = map_of(taps[k].rows(f * P + in_.patch_start, n), in_.patch_h, in_.patch_w);
      Tensor r = resize(k, x);
      rn.push_back(ops::conv2d(g_, r, w("scratch.layer" + std::to_string(k + 1) + "_rn.weight"), {}, {.pad = 1}));
      if (tr) {
        trace("resize" + ks + "_out", r);
        trace("layer" + std::to_string(k + 1) + "_rn_out", rn.back());
      }
    }
    // refinenet4 (deepest, no first unit) ... refinenet1: path (+ RCU1(skip)) -> RCU2 ->
    // upsample to the next scale (2x for the last) -> 1x1 out_conv.
    Tensor path = rn[3];
    for (int r = 4; r >= 1; --r) {
      const std::string block = "scratch.refinenet" + std::to_string(r);
      Tensor s = rcu(block + ".resConfUnit2", path);
      const Tensor& next = r > 1 ? rn[size_t(r - 2)] : rn[0];
      const int64_t oh = r > 1 ? next.shape[0] : 2 * next.shape[0], ow = r > 1 ? next.shape[1] : 2 * next.shape[1];
      Tensor up = ops::upsample_bilinear(g_, s, oh, ow);
      // The next block's first unit on its skip input; its sum with this block's output
      // goes into the out_conv epilogue unless the output itself is traced.
      Tensor skip = r > 1 ? rcu("scratch.refinenet" + std::to_string(r - 1) + ".resConfUnit1", next) : Tensor{};
      if (skip.valid() && !in_.trace) {
        path = ops::conv2d(g_, up, w(block + ".out_conv.weight"), w(block + ".out_conv.bias"),
                           {.epilogue = ops::Epilogue::Residual, .residual = skip});
      } else {
        Tensor u = ops::conv2d(g_, up, w(block + ".out_conv.weight"), w(block + ".out_conv.bias"));
        if (tr) trace("refinenet" + std::to_string(r) + "_out", u);
        path = skip.valid() ? ops::add(g_, u, skip) : u;
      }
    }
    Tensor o = ops::conv2d(g_, path, w("scratch.output_conv1.weight"), w("scratch.output_conv1.bias"), {.pad = 1});
    if (tr) trace("output_conv1_out", o);
    require(o.shape[2] == pe_.full.shape[1], "output_conv1 has " + std::to_string(o.shape[2]) +
                                                 " channels, expected dpt_features / 2 = " +
                                                 std::to_string(pe_.full.shape[1]));
    Tensor up = ops::upsample_bilinear(g_, o, in_.image_h, in_.image_w);
    ops::add(g_, up, pe_.full, up);
    if (tr) trace("output_conv2_in", up);
    ops::conv2d(g_, up, w("scratch.output_conv2.0.weight"), w("scratch.output_conv2.0.bias"),
                {.pad = 1, .out = hidden_out});
  }

  GraphBuilder& b_;
  graph::Graph& g_;
  const weights::ModelConfig& cfg_;
  const std::string p_, head_;
  const DptInput& in_;
  const DptPosTables& pe_;
  std::map<std::string, Tensor> trace_;
};

}  // namespace

DptOutput build_dpt_head(GraphBuilder& b, const std::string& head, const DptInput& in, DptPosTables* shared_tables) {
  require(head == "depth_head" || head == "point_head", "unknown head '" + head + "' (depth_head or point_head)");
  check_input(b.config(), in);
  DptPosTables local;
  const DptPosTables* pe = nullptr;
  if (shared_tables && !shared_tables->taps.empty()) {
    require(same_geometry(*shared_tables, in), "shared position tables were made for another geometry");
    pe = shared_tables;
  } else {
    local = make_tables(b, in);
    if (shared_tables) *shared_tables = local;
    pe = &local;
  }
  return HeadBuilder(b, head, in, *pe).build();
}

DptInput dpt_input(const weights::ModelConfig& cfg, const FrameGeometry& geo, const AggregatorOutput& agg,
                   int64_t frames, const graph::Tensor& scale) {
  DptInput in;
  for (int layer : cfg.dpt_layers) {
    auto it = agg.layers.find(layer);
    require(it != agg.layers.end(), "aggregator layer " + std::to_string(layer) + " was not kept");
    in.taps.push_back(it->second);
  }
  in.frames = frames;
  in.tokens_per_frame = geo.tokens;
  in.patch_start = geo.patch_start;
  in.patch_h = geo.patch_h;
  in.patch_w = geo.patch_w;
  in.image_h = geo.height;
  in.image_w = geo.width;
  in.scale = scale;
  return in;
}

}  // namespace longstream::model
