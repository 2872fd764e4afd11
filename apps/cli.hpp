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

// Runs `body` with parsed arguments; prints `usage` for --help / -h and on
// usage errors. Returns the process exit code.
int run(int argc, char** argv, const std::string& usage, const std::function<int(Args&)>& body);

}  // namespace spatialrel::cli
