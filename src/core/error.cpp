#include "spatialrel/error.hpp"

namespace spatialrel {
namespace {
std::string compose(const std::string& path, const std::string& problem) {
  return path.empty() ? problem : path + ": " + problem;
}
}  // namespace

Error::Error(ErrorKind kind, std::string path, std::string problem)
    : std::runtime_error(compose(path, problem)),
      kind_(kind),
      path_(std::move(path)),
      problem_(std::move(problem)) {}

namespace detail {
void check_failed(const char* condition, const char* file, int line, const std::string& message) {
  throw InternalError(std::string("internal error (") + condition + ") at " + file + ":" +
                      std::to_string(line) + ": " + message);
}
}  // namespace detail
}  // namespace spatialrel
