#include "cli.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iomanip>

#include <unistd.h>
#include <iostream>
#include <sstream>

#include "spatialrel/error.hpp"

namespace spatialrel::cli {

Args::Args(int argc, char** argv) : program_(argc > 0 ? argv[0] : "spatialrel") {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
    } else if (a == "-o") {
      args_.push_back("--output");  // the customary short form
    } else {
      args_.push_back(a);
    }
  }
}

std::optional<std::string> Args::value(const std::string& name) {
  const std::string dashed = "--" + name;
  std::optional<std::string> result;
  for (std::size_t i = 0; i < args_.size();) {
    if (args_[i] == dashed) {
      if (i + 1 >= args_.size()) throw UsageError(dashed + " needs a value");
      result = args_[i + 1];
      args_.erase(args_.begin() + static_cast<long>(i), args_.begin() + static_cast<long>(i) + 2);
    } else if (args_[i].rfind(dashed + "=", 0) == 0) {
      result = args_[i].substr(dashed.size() + 1);
      args_.erase(args_.begin() + static_cast<long>(i));
    } else {
      ++i;
    }
  }
  return result;
}

std::string Args::value_or(const std::string& name, const std::string& fallback) {
  auto v = value(name);
  return v ? *v : fallback;
}

double Args::number_or(const std::string& name, double fallback) {
  auto v = value(name);
  if (!v) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0') throw UsageError("--" + name + ": '" + *v + "' is not a number");
  return d;
}

long Args::integer_or(const std::string& name, long fallback) {
  auto v = value(name);
  if (!v) return fallback;
  char* end = nullptr;
  const long n = std::strtol(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0') throw UsageError("--" + name + ": '" + *v + "' is not an integer");
  return n;
}

std::optional<std::vector<double>> Args::numbers(const std::string& name, std::size_t count) {
  auto v = value(name);
  if (!v) return std::nullopt;
  std::vector<double> out;
  std::stringstream ss(*v);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0') {
      throw UsageError("--" + name + ": '" + item + "' is not a number");
    }
    out.push_back(d);
  }
  if (out.size() != count) {
    throw UsageError("--" + name + " takes " + std::to_string(count) +
                     " comma-separated numbers, got '" + *v + "'");
  }
  return out;
}

bool Args::flag(const std::string& name) {
  const std::string dashed = "--" + name;
  bool found = false;
  for (std::size_t i = 0; i < args_.size();) {
    if (args_[i] == dashed) {
      found = true;
      args_.erase(args_.begin() + static_cast<long>(i));
    } else {
      ++i;
    }
  }
  return found;
}

std::vector<std::string> Args::positionals(std::size_t min, std::size_t max) {
  for (const auto& a : args_) {
    if (a.size() > 1 && a[0] == '-' && a != "-") throw UsageError("unknown option " + a);
  }
  if (args_.size() < min || args_.size() > max) {
    throw UsageError(min == max ? "expected " + std::to_string(min) + " file argument(s)"
                                : "expected " + std::to_string(min) + " to " +
                                      std::to_string(max) + " file arguments");
  }
  return args_;
}

namespace {
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  std::ostringstream out;
  if (s >= 3600) {
    out << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << "m";
  } else if (s >= 60) {
    out << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  } else {
    out << s << "s";
  }
  return out.str();
}

ProgressBar::ProgressBar(std::string label, long total, double log_seconds)
    : label_(std::move(label)),
      total_(std::max(1L, total)),
      log_seconds_(log_seconds),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(now_seconds()) {}

void ProgressBar::update(long done, const std::string& status) {
  const double t = now_seconds();
  if (!tty_ && t - last_print_ < log_seconds_ && done < total_) return;
  if (tty_ && t - last_print_ < 0.1 && done < total_) return;
  last_print_ = t;
  constexpr int kWidth = 28;
  const double frac = std::min(1.0, static_cast<double>(done) / static_cast<double>(total_));
  const int filled = static_cast<int>(frac * kWidth);
  std::ostringstream line;
  line << label_ << " [" << std::string(filled, '#') << std::string(kWidth - filled, '.') << "] "
       << done << "/" << total_ << " " << status;
  if (tty_) {
    std::cerr << "\r" << line.str() << "\x1b[K" << std::flush;
  } else {
    std::cerr << line.str() << "\n" << std::flush;
  }
}

void ProgressBar::finish(const std::string& status) {
  std::cerr << (tty_ ? "\r\x1b[K" : "") << label_ << " done in " << format_duration(now_seconds() - start_)
            << (status.empty() ? "" : ": " + status) << "\n"
            << std::flush;
}

int run(int argc, char** argv, const std::string& usage, const std::function<int(Args&)>& body) {
  try {
    Args args(argc, argv);
    if (args.wants_help()) {
      std::cout << usage;
      return 0;
    }
    return body(args);
  } catch (const UsageError& e) {
    std::cerr << "error: " << e.what() << "\n\n" << usage;
    return 2;
  } catch (const spatialrel::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace spatialrel::cli
