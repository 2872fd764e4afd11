// The one error policy of spatialrel (README, "Errors"):
//
//  * Bad input that reaches the library through its API - a file that is
//    missing, unreadable, truncated or corrupt, data that is empty, NaN or
//    otherwise unusable, options out of range - raises one of the typed
//    exceptions below. Each carries the file it concerns (when there is one)
//    and a one-line description of the problem; what() is "file: problem".
//  * Options structs also offer IsValid(std::string* why) so callers can check
//    before they construct anything.
//  * A broken internal invariant (a bug in spatialrel, never the caller's
//    input) raises InternalError through SPATIALREL_CHECK.
//
// The command-line tools catch spatialrel::Error, print what() on one line
// and exit with status 1 (2 for usage errors).
#pragma once

#include <stdexcept>
#include <string>

namespace spatialrel {

enum class ErrorKind {
  kIo,        // the file cannot be opened, read or written
  kFormat,    // the file's content is truncated, corrupt or not supported
  kData,      // the data is readable but unusable (empty, NaN, zero extent...)
  kOptions,   // an Options struct or argument is out of range
  kInternal,  // a broken invariant inside spatialrel
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, std::string path, std::string problem);

  ErrorKind kind() const noexcept { return kind_; }
  // The file the error concerns; empty when it concerns no file.
  const std::string& path() const noexcept { return path_; }
  // The problem alone, without the file name.
  const std::string& problem() const noexcept { return problem_; }

 private:
  ErrorKind kind_;
  std::string path_;
  std::string problem_;
};

// The file system refused: missing file, a directory, no permission, disk full.
class IoError : public Error {
 public:
  IoError(std::string path, std::string problem)
      : Error(ErrorKind::kIo, std::move(path), std::move(problem)) {}
};

// The bytes are there but do not form a valid file of the expected kind.
class FormatError : public Error {
 public:
  FormatError(std::string path, std::string problem)
      : Error(ErrorKind::kFormat, std::move(path), std::move(problem)) {}
};

// The content parses but cannot be used (empty object, NaN, zero extent...).
// `path` may be empty when the data did not come from a file.
class DataError : public Error {
 public:
  DataError(std::string path, std::string problem)
      : Error(ErrorKind::kData, std::move(path), std::move(problem)) {}
  explicit DataError(std::string problem) : DataError(std::string(), std::move(problem)) {}
};

// An option or argument outside its documented range.
class OptionsError : public Error {
 public:
  explicit OptionsError(std::string problem)
      : Error(ErrorKind::kOptions, std::string(), std::move(problem)) {}
};

class InternalError : public Error {
 public:
  explicit InternalError(std::string problem)
      : Error(ErrorKind::kInternal, std::string(), std::move(problem)) {}
};

namespace detail {
[[noreturn]] void check_failed(const char* condition, const char* file, int line,
                               const std::string& message);
}  // namespace detail

}  // namespace spatialrel

// Asserts an internal invariant; a failure is a bug in spatialrel.
#define SPATIALREL_CHECK(condition, message)                                         \
  do {                                                                             \
    if (!(condition)) {                                                            \
      ::spatialrel::detail::check_failed(#condition, __FILE__, __LINE__, (message)); \
    }                                                                              \
  } while (false)
