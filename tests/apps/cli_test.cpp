// cli.hpp, in-process: the conventions every tool gets from cli::App and the
// mapping of outcomes to exit codes and messages in cli::run.
#include "cli.hpp"

#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "spatialrel/error.hpp"

namespace spatialrel::cli {
namespace {

using ::testing::HasSubstr;

struct Outcome {
  int code = -1;
  std::string out, err;
};

// Runs `body` through cli::run with `words` as the command line (after the
// program name), capturing what it prints.
Outcome run_with(App& app, std::vector<std::string> words, const std::function<int()>& body) {
  words.insert(words.begin(), app.get_name());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  std::ostringstream out, err;
  auto* old_out = std::cout.rdbuf(out.rdbuf());
  auto* old_err = std::cerr.rdbuf(err.rdbuf());
  Outcome o;
  o.code = run(app, static_cast<int>(argv.size()), argv.data(), body);
  std::cout.rdbuf(old_out);
  std::cerr.rdbuf(old_err);
  o.out = out.str();
  o.err = err.str();
  return o;
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(Cli, HelpShowsTheSynopsisTheDescriptionAndEveryFlagWithItsDefault) {
  App app("tool", "IN -o OUT [options]", "Does one thing well.");
  std::string in, out;
  double spacing = 0.002;
  app.add_option("IN", in, "input file")->required();
  app.add_option("-o,--output", out, "output file")->required();
  app.add_option("--spacing", spacing, "sampling distance");
  bool ran = false;
  for (const char* help : {"--help", "-h"}) {
    const Outcome o = run_with(app, {help}, [&] { ran = true; return 0; });
    EXPECT_EQ(o.code, 0);
    EXPECT_FALSE(ran) << "the body runs only after a successful parse";
    EXPECT_EQ(o.out.rfind("usage: tool IN -o OUT [options]\n", 0), 0u) << o.out;
    EXPECT_THAT(o.out, HasSubstr("Does one thing well."));
    EXPECT_THAT(o.out, HasSubstr("-o,--output"));
    EXPECT_THAT(o.out, HasSubstr("--spacing FLOAT=0.002"));
    EXPECT_EQ(o.err, "");
  }
}

TEST(Cli, ARepeatedFlagKeepsItsLastValueAndEqualsSignsWork) {
  App app("tool", "[options]", "");
  int n = 0;
  std::string name;
  app.add_option("--n", n, "");
  app.add_option("--name", name, "");
  const Outcome o = run_with(app, {"--n", "1", "--name=a", "--n=7", "--name", "b"}, [] { return 0; });
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(n, 7);
  EXPECT_EQ(name, "b");
}

TEST(Cli, UsageErrorsExitWithTwoAndNameTheProblem) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"in", "--bogus"}, "--bogus"},           // unknown flag
      {{"in", "extra"}, "extra"},               // surplus argument
      {{}, "IN"},                               // missing argument
      {{"in", "--count", "x"}, "--count"},      // not a number
      {{"in", "--count", "-1"}, "negative"},    // kNonNegative
      {{"in", "--size", "0"}, "positive"},      // kPositive
      {{"in", "--count"}, "--count"},           // flag without its value
  };
  for (const auto& [words, expect] : cases) {
    App app("tool", "IN [options]", "");
    std::string in;
    unsigned count = 0;
    double size = 1;
    app.add_option("IN", in, "")->required();
    app.add_option("--count", count, "")->check(kNonNegative);
    app.add_option("--size", size, "")->check(kPositive);
    bool ran = false;
    const Outcome o = run_with(app, words, [&] { ran = true; return 0; });
    SCOPED_TRACE(::testing::PrintToString(words));
    EXPECT_EQ(o.code, 2);
    EXPECT_FALSE(ran);
    EXPECT_EQ(o.err.rfind("error: ", 0), 0u) << o.err;
    EXPECT_THAT(o.err, HasSubstr(expect));
    EXPECT_EQ(o.out, "");
  }
}

TEST(Cli, ExitCodesOfTheBody) {
  App app("tool", "", "");
  EXPECT_EQ(run_with(app, {}, [] { return 0; }).code, 0);
  EXPECT_EQ(run_with(app, {}, [] { return 130; }).code, 130);

  Outcome o = run_with(app, {}, []() -> int { throw UsageError("give either --a or --b"); });
  EXPECT_EQ(o.code, 2);
  EXPECT_THAT(o.err, HasSubstr("error: give either --a or --b"));

  // A spatialrel::Error: one line naming the file and the problem.
  o = run_with(app, {}, []() -> int { throw FormatError("scene.pcd", "truncated body"); });
  EXPECT_EQ(o.code, 1);
  EXPECT_EQ(o.err, "error: scene.pcd: truncated body\n");

  o = run_with(app, {}, []() -> int { throw std::runtime_error("something else"); });
  EXPECT_EQ(o.code, 1);
  EXPECT_EQ(lines(o.err), 1);
  EXPECT_THAT(o.err, HasSubstr("something else"));

  o = run_with(app, {}, []() -> int { throw std::bad_alloc(); });
  EXPECT_EQ(o.code, 1);
  EXPECT_EQ(o.err, "error: out of memory\n");
}

TEST(Cli, FormatDuration) {
  EXPECT_EQ(format_duration(12.4), "12s");
  EXPECT_EQ(format_duration(185), "3m05s");
  EXPECT_EQ(format_duration(3725), "1h02m");
  EXPECT_EQ(format_duration(-1), "?");
  EXPECT_EQ(format_duration(std::nan("")), "?");
}

}  // namespace
}  // namespace spatialrel::cli
