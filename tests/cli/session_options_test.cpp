// The session options run and the bench share: defaults, parsing, and bad values as
// usage errors naming the option; and a retired option pointing to its new name.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io/options/args.hpp"
#include "io/options/session_options.hpp"

namespace longstream::testing {
namespace {

io::ParsedArgs parse(const io::ArgParser& parser, std::vector<std::string> words) {
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  return parser.parse(int(argv.size()), argv.data());
}

io::ArgParser run_like_parser() {
  io::ArgParser p("longstream test", "");
  io::add_procedure_options(p);
  io::add_session_options(p);
  return p;
}

TEST(SessionOptions, DefaultsAreTheOfficialRelease) {
  auto o = io::session_options(parse(run_like_parser(), {}));
  EXPECT_EQ(o.mode, stream::SessionMode::BatchRefresh);
  EXPECT_EQ(o.attention, stream::AttentionMode::Causal);
  EXPECT_EQ(o.window, 48);
  EXPECT_EQ(o.keyframe_stride, 8);
  EXPECT_EQ(o.refresh, 4);
  EXPECT_EQ(o.max_cache_frames, 0);  // the session's 64
  EXPECT_TRUE(o.dense_outputs);
}

TEST(SessionOptions, ValuesAreRead) {
  auto o = io::session_options(parse(run_like_parser(), {"--mode", "streaming", "--attention", "window", "--window",
                                                          "5", "--keyframe-stride", "4", "--refresh", "0",
                                                          "--max-cache-frames", "7", "--poses-only"}));
  EXPECT_EQ(o.mode, stream::SessionMode::Streaming);
  EXPECT_EQ(o.attention, stream::AttentionMode::Window);
  EXPECT_EQ(o.window, 5);
  EXPECT_EQ(o.keyframe_stride, 4);
  EXPECT_EQ(o.refresh, 0);
  EXPECT_EQ(o.max_cache_frames, 7);
  EXPECT_FALSE(o.dense_outputs);
}

TEST(SessionOptions, BadValuesAreUsageErrorsNamingTheOption) {
  const auto parser = run_like_parser();
  struct Case {
    std::vector<std::string> args;
    std::string option;
  } cases[] = {
      {{"--mode", "fast"}, "--mode"},
      {{"--attention", "sideways"}, "--attention"},
      {{"--refresh", "1"}, "--refresh"},                                 // batch needs >= 2
      {{"--mode", "streaming", "--refresh", "-2"}, "--refresh"},
      {{"--mode", "streaming", "--attention", "window", "--window", "1"}, "--window"},
      {{"--keyframe-stride", "0"}, "--keyframe-stride"},
      {{"--mode", "streaming", "--max-cache-frames", "-1"}, "--max-cache-frames"},
      {{"--window", "many"}, "--window"},
  };
  for (const auto& c : cases) {
    try {
      io::session_options(parse(parser, c.args));
      ADD_FAILURE() << c.args[1] << ": no error";
    } catch (const io::UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(c.option), std::string::npos) << e.what();
      EXPECT_NE(e.usage().find("usage: longstream test"), std::string::npos) << e.usage();
    }
  }
}

TEST(ArgParser, RetiredOptionSaysWhatReplacesIt) {
  io::ArgParser p("longstream test", "");
  p.option("--input-size", "HxW", "model input").retired("--size", "--size is now --input-size HxW");
  EXPECT_EQ(p.usage().find("--size"), std::string::npos) << p.usage();
  EXPECT_EQ(p.help().find("--size"), std::string::npos);
  EXPECT_EQ(parse(p, {"--input-size", "28x42"}).get("--input-size"), "28x42");
  for (std::vector<std::string> args : {std::vector<std::string>{"--size", "28x42"}, {"--size=28x42"}}) {
    try {
      parse(p, args);
      ADD_FAILURE() << "no error";
    } catch (const io::UsageError& e) {
      EXPECT_EQ(std::string(e.what()), "--size is now --input-size HxW");
    }
  }
}

}  // namespace
}  // namespace longstream::testing
