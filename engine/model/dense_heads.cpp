#include "engine/model/dense_heads.hpp"

#include "engine/model/dpt_head.hpp"

namespace longstream::model {

DenseOutputs build_dense_heads(GraphBuilder& b, const FrameGeometry& geo, const AggregatorOutput& agg, int64_t frames,
                               const graph::Tensor& scale, bool trace) {
  DptInput in = dpt_input(b.config(), geo, agg, frames, scale);
  in.trace = trace;
  DptPosTables pe;  // shared by both heads: uploaded once
  DptOutput depth = build_dpt_head(b, "depth_head", in, &pe);
  DptOutput points = build_dpt_head(b, "point_head", in, &pe);
  DenseOutputs out;
  out.depth = depth.values.reshape(graph::Shape{frames, geo.height, geo.width});
  out.depth_conf = depth.conf;
  out.points = points.values;
  out.points_conf = points.conf;
  return out;
}

}  // namespace longstream::model
