// What the command-line tools share: CLI11 set up with the conventions of
// every spatialrel tool, the one place that turns exceptions into exit codes
// (0 success, 1 error, 2 usage error), a progress bar and a duration format.
//
// A tool declares its flags on a cli::App and hands the work to cli::run:
//
//   cli::App app("spatialrel_relation", "SCENE.pcd [options]", kDescription);
//   std::string scene;
//   app.add_option("SCENE.pcd", scene, "scene file")->required();
//   return cli::run(app, argc, argv, [&] { ...; return 0; });
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace spatialrel::cli {

// A usage problem found after parsing, which CLI11 cannot see (flags that
// exclude each other, an Options::IsValid refusal): exit status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// CLI11's App with the tools' conventions:
//  * --help / -h prints "usage: NAME SYNOPSIS", the description, the
//    arguments and every flag with its default, and the footer (examples);
//  * a flag given twice keeps its last value, as the hand-written parser
//    before CLI11 did (scripts append overrides to a base command);
//  * an unknown flag or a surplus argument is a usage error.
class App : public CLI::App {
 public:
  App(const std::string& name, const std::string& synopsis, const std::string& description);
};

// Rejects a negative number (the string is checked before conversion, so an
// unsigned option does not wrap -1 around to 2^64 - 1).
extern const CLI::Validator kNonNegative;
// Rejects zero and negative numbers.
extern const CLI::Validator kPositive;

// Parses argv into `app`'s options, then runs `body` and returns its status.
// --help prints the help on stdout (0). A CLI11 parse error or a UsageError
// prints "error: ..." and a pointer to --help on stderr (2). A
// spatialrel::Error or any other exception prints "error: " and what() on one
// line on stderr (1); for a spatialrel::Error what() is "file: problem".
int run(App& app, int argc, char** argv, const std::function<int()>& body);

// A progress bar on stderr for long work: redrawn in place on a terminal,
// one line every `log_seconds` otherwise (logs, CI).
class ProgressBar {
 public:
  ProgressBar(std::string label, long total, double log_seconds = 30.0);
  // Shows `done` of total with a free-form status after the bar.
  void update(long done, const std::string& status);
  // Ends the line.
  void finish(const std::string& status);

 private:
  std::string label_;
  long total_;
  double log_seconds_;
  bool tty_;
  double last_print_ = -1e30;
  double start_;
};

// "1h02m", "3m05s", "12s".
std::string format_duration(double seconds);

// Writes `text` to `path` through a temporary file beside it, renamed into
// place once complete, so a failed or interrupted run never leaves a
// half-written file: the library's own writer (core::write_file_atomically).
// Throws IoError naming `path`.
void write_text_file(const std::string& path, const std::string& text);

// The bundled model (data/models/default.srm) where the tools find it:
// <prefix>/share/spatialrel/models/default.srm beside <prefix>/bin after
// installation, the same place relative to the build's tools in a build.
// Throws IoError, with a pointer to --model, when it is not there.
std::string bundled_model_path();

// The header a benchmark tool prints above its tables, so that they can be
// pasted with their provenance: the command line, the commit the tools were
// built from (at configure time; "-dirty" with uncommitted changes), the
// date (UTC), the CPU model from /proc/cpuinfo, the cores OpenMP uses and
// the network kernels that run (fp32 and bf16). One "key: value" per line,
// each starting with "# ".
std::string provenance(int argc, char** argv);

}  // namespace spatialrel::cli
