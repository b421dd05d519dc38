#pragma once
// Elementwise binary ops. `b` either matches `a` or is broadcast: its element count
// must divide a's (e.g. a per-channel [C] vector against [T, C]).
#include "graph/graph.hpp"

namespace longstream::graph::ops {

Tensor add(Graph& g, const Tensor& a, const Tensor& b, Tensor out = {});
Tensor mul(Graph& g, const Tensor& a, const Tensor& b, Tensor out = {});

}  // namespace longstream::graph::ops
