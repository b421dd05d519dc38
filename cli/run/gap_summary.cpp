#include "cli/run/gap_summary.hpp"

namespace longstream::cli {

void add_gap_summary(nlohmann::json& summary, const std::vector<io::SourceGap>& gaps) {
  size_t reconnects = 0;
  double without_input = 0;
  nlohmann::json list = nlohmann::json::array();
  for (const io::SourceGap& g : gaps) {
    reconnects += g.resumed ? 1 : 0;
    without_input += g.duration_s;
    list.push_back({{"start_time", g.start_unix_s},
                    {"duration_s", g.duration_s},
                    {"cause", g.cause},
                    {"attempts", g.attempts},
                    {"resumed", g.resumed}});
  }
  summary["reconnects"] = reconnects;
  summary["gaps"] = std::move(list);
  summary["time_without_input_s"] = without_input;
}

}  // namespace longstream::cli
