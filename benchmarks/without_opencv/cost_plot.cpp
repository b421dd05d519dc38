// The cost-vs-length plot in a build without OpenCV: there is none. longstream-bench
// refuses --plot before it runs anything (cost_plot_available()).
#include <stdexcept>

#include "benchmarks/cost_plot.hpp"

namespace longstream::bench {

bool cost_plot_available() { return false; }

void write_cost_plot(const std::string& path, const std::vector<CostCurve>&, const std::string&) {
  throw std::runtime_error("--plot " + path + ": this build has no image support (-DLONGSTREAM_WITH_OPENCV=OFF)");
}

}  // namespace longstream::bench
