#include "cli.hpp"

#include <chrono>
#include <ctime>
#include <fstream>
#include <thread>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>

#include <unistd.h>
#include <iostream>
#include <sstream>
#include <system_error>

#include "core/atomic_file.hpp"
#include "spatialrel_commit.inc"  // SPATIALREL_COMMIT, written at build time
#include "spatialrel/error.hpp"
#include "spatialrel/network.hpp"

namespace spatialrel::cli {

namespace {

// The help of a tool: its synopsis first, then CLI11's lists of arguments
// and flags.
class HelpFormatter : public CLI::Formatter {
 public:
  explicit HelpFormatter(std::string synopsis) : synopsis_(std::move(synopsis)) {
    column_width(34);
    label("Positionals", "Arguments");
    label("REQUIRED", "(required)");
  }
  std::string make_help(const CLI::App* app, std::string name, CLI::AppFormatMode mode) const override {
    std::ostringstream out;
    out << "usage: " << name << " " << synopsis_ << "\n\n";
    if (!app->get_description().empty()) out << app->get_description() << "\n";
    out << make_positionals(app) << make_groups(app, mode);
    if (!app->get_footer().empty()) out << "\n" << app->get_footer() << "\n";
    return out.str();
  }

 private:
  std::string synopsis_;
};

bool starts_negative(const std::string& s) {
  const auto i = s.find_first_not_of(" \t");
  return i != std::string::npos && s[i] == '-';
}

}  // namespace

const CLI::Validator kNonNegative(
    [](std::string& s) { return starts_negative(s) ? "must not be negative" : std::string(); }, "",
    "non-negative");

const CLI::Validator kPositive(
    [](std::string& s) {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      return starts_negative(s) || (end != s.c_str() && !(v > 0)) ? "must be positive" : std::string();
    },
    "", "positive");

App::App(const std::string& name, const std::string& synopsis, const std::string& description)
    : CLI::App(description, name) {
  formatter(std::make_shared<HelpFormatter>(synopsis));
  option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)->always_capture_default();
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

int run(App& app, int argc, char** argv, const std::function<int()>& body) {
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) {  // --help
        std::cout << app.help();
        return 0;
      }
      throw UsageError(e.what());
    }
    return body();
  } catch (const UsageError& e) {
    std::cerr << "error: " << e.what() << "\n(" << app.get_name() << " --help lists the flags)\n";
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

// The bundled model lies at SPATIALREL_BUNDLED_MODEL relative to this
// program's folder: <prefix>/share/spatialrel/models/default.srm beside
// <prefix>/bin after installation, and the build copies it to the same place
// relative to the build's tools (apps/CMakeLists.txt), so no path of the
// machine that built the tool is compiled into it.
std::string bundled_model_path() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) {
    throw spatialrel::IoError("/proc/self/exe", "cannot locate this program to find the bundled "
                                                "model (" + ec.message() + "); pass --model FILE");
  }
  const std::filesystem::path model = (self.parent_path() / SPATIALREL_BUNDLED_MODEL).lexically_normal();
  if (!std::filesystem::exists(model, ec)) {
    throw spatialrel::IoError(model.string(), "the bundled model is not installed beside this "
                                              "program; pass --model FILE");
  }
  return model.string();
}

void write_text_file(const std::string& path, const std::string& text) {
  spatialrel::core::write_file_atomically(path, text);
}

std::string provenance(int argc, char** argv) {
  std::ostringstream out;
  out << "# command:";
  // The program's own name without its folder (a path of the machine).
  for (int i = 0; i < argc; ++i) out << " " << (i == 0 ? std::filesystem::path(argv[0]).filename().string() : argv[i]);
  out << "\n# commit: " << SPATIALREL_COMMIT << "\n";
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  out << "# date: " << date << "\n";
  std::string cpu = "unknown";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  out << "# cpu: " << cpu << ", " << std::thread::hardware_concurrency() << " hardware threads, kernels "
      << Network::kernel_isa(Precision::kFp32) << " (fp32), " << Network::kernel_isa(Precision::kBf16) << " (bf16)\n";
  return out.str();
}

}  // namespace spatialrel::cli
