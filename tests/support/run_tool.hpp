// Runs a built command-line tool the way a user would and captures what it
// printed, for tests of exit codes, messages and output files.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace spatialrel::testing {

struct ToolResult {
  int exit_code = -1;  // -1 when the tool did not exit normally (a crash)
  std::string out, err;
};

// The whole content of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs `tool` with `args` (each passed as one word) and no standard input;
// `scratch` is a folder for the captured streams.
inline ToolResult run_tool(const std::string& tool, const std::vector<std::string>& args,
                           const std::string& scratch) {
  namespace fs = std::filesystem;
  const std::string out_file = (fs::path(scratch) / "tool_stdout.txt").string();
  const std::string err_file = (fs::path(scratch) / "tool_stderr.txt").string();
  std::string cmd = shell_quote(tool);
  for (const auto& a : args) cmd += " " + shell_quote(a);
  cmd += " < /dev/null > " + shell_quote(out_file) + " 2> " + shell_quote(err_file);
  const int status = std::system(cmd.c_str());
  ToolResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out_file);
  r.err = slurp(err_file);
  fs::remove(out_file);
  fs::remove(err_file);
  return r;
}

}  // namespace spatialrel::testing
