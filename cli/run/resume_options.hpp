#pragma once
// `longstream run --resume OUT`: the run continues with the options it was started with,
// read from its checkpoint (run_checkpoint.hpp). Options given beside --resume must agree
// with them (--quiet aside); a conflicting one is a usage error naming both values.
#include <optional>
#include <string>
#include <vector>

#include "io/options/args.hpp"

namespace longstream::cli {

// The folder after --resume (or --resume=), removed from `args`; nullopt without it.
std::optional<std::string> take_resume_folder(std::vector<std::string>& args, const std::string& usage);

// The run's saved options, checked against those given now (throws io::UsageError).
std::vector<std::string> resumed_arguments(const io::ArgParser& parser, const std::vector<std::string>& saved,
                                           const std::vector<std::string>& given);

}  // namespace longstream::cli
