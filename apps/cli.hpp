// A small flag parser shared by the command-line tools, and the one place that
// turns exceptions into exit codes: 0 success, 1 error (spatialrel::Error or
// any other exception, printed on one line), 2 usage error.
#pragma once

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace spatialrel::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  Args(int argc, char** argv);

  const std::string& program() const { return program_; }
  bool wants_help() const { return help_; }

  // --name VALUE or --name=VALUE; removes it from the list. "-o" is read as
  // "--output" everywhere. Repeated flags:
  // the last wins.
  std::optional<std::string> value(const std::string& name);
  std::string value_or(const std::string& name, const std::string& fallback);
  double number_or(const std::string& name, double fallback);
  long integer_or(const std::string& name, long fallback);
  // Parses "a,b,c" into numbers; throws UsageError on a wrong count.
  std::optional<std::vector<double>> numbers(const std::string& name, std::size_t count);
  // A switch without value (--name); removes it.
  bool flag(const std::string& name);
  // What is left after all flags were taken; throws UsageError on any
  // remaining --flag and unless min <= count <= max.
  std::vector<std::string> positionals(std::size_t min, std::size_t max);

 private:
  std::string program_;
  std::vector<std::string> args_;
  bool help_ = false;
};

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

// Runs `body` with parsed arguments; prints `usage` for --help / -h and on
// usage errors. Returns the process exit code.
int run(int argc, char** argv, const std::string& usage, const std::function<int(Args&)>& body);

}  // namespace spatialrel::cli
