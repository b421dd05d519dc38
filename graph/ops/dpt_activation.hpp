#pragma once
// The output activation of a DPT head in one pass: splits a [..., D] preactivation into
// D-1 activated, metric-scaled value channels and one activated confidence channel.
#include <string>

#include "graph/graph.hpp"

namespace longstream::graph::ops {

enum class DptActivation : uint32_t { Linear = 0, Exp = 1, InvLog = 2, ExpP1 = 3 };

// "linear", "exp", "inv_log", "expp1" (the config's activation names); throws otherwise.
DptActivation dpt_activation_from_name(const std::string& name);

struct DptActivated {
  Tensor values;  // preactivation shape with the last dim D-1: act(x) * scale
  Tensor conf;    // preactivation shape without the last dim: conf_act(x)
};

// x: [..., D], D >= 2, f32. scale: a one-element device tensor, or invalid for 1.
DptActivated dpt_activation(Graph& g, const Tensor& x, DptActivation act, DptActivation conf_act,
                                     const Tensor& scale = {});

}  // namespace longstream::graph::ops
