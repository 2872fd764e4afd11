// Scene files and object clouds as PCD (and PLY clouds), read and written with
// PCL. PCL trusts a file's header: it sizes its buffers from POINTS and, for
// binary_compressed files, reads as many bytes as the body claims. So every
// header is parsed and checked against the real file size here first, and
// only a file whose body can hold what the header promises reaches PCL.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "core/atomic_file.hpp"
#include "geometry/cloud_io.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"

namespace spatialrel {
namespace geometry {
namespace {

namespace fs = std::filesystem;

// Headers larger than this are not headers.
constexpr std::size_t kMaxHeaderBytes = 1 << 20;
// No real cloud has more values per point (a 308-bin FPFH histogram has 308).
constexpr std::uint64_t kMaxValuesPerPoint = 1 << 16;

std::uint64_t file_size_of(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw IoError(path, "cannot determine the file size: " + ec.message());
  return size;
}

// The first bytes of a file of `size` bytes (at most kMaxHeaderBytes). The
// buffer is sized to the file: zero-filling a whole megabyte for every small
// file was most of the time of reading one (measured while fuzzing).
std::string read_prefix(const std::string& path, std::uint64_t size) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, std::string("cannot open: ") + std::strerror(errno));
  std::string bytes(static_cast<std::size_t>(std::min<std::uint64_t>(size, kMaxHeaderBytes)), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.bad()) throw IoError(path, "read failed");
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

// A short, printable excerpt of a header line for error messages.
std::string quote(const std::string& line) {
  std::string out;
  for (char c : line.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
  if (line.size() > 40) out += "...";
  return "'" + out + "'";
}

std::vector<std::string> split_words(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> words;
  for (std::string w; s >> w;) words.push_back(w);
  return words;
}

bool parse_u64(const std::string& text, std::uint64_t* value) {
  if (text.empty() || text.size() > 20) return false;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
  }
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (errno == ERANGE || *end != '\0') return false;
  *value = v;
  return true;
}

std::uint64_t parse_count(const std::string& path, const std::string& keyword,
                          const std::string& text) {
  std::uint64_t v = 0;
  if (!parse_u64(text, &v)) {
    throw FormatError(path, "PCD header: " + keyword + " " + quote(text) +
                                " is not a non-negative integer");
  }
  return v;
}

// Splits `bytes` into header lines up to and including the line starting with
// `last_keyword`; returns the offset just past that line, or npos.
std::size_t header_lines(const std::string& bytes, const std::string& last_keyword,
                         std::vector<std::string>* lines) {
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) return std::string::npos;
    std::string line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines->push_back(line);
    pos = end + 1;
    if (line.compare(0, last_keyword.size(), last_keyword) == 0) return pos;
  }
  // A last line without a newline (an empty cloud's "DATA ascii" at EOF).
  if (pos < bytes.size() && bytes.size() < kMaxHeaderBytes &&
      bytes.compare(pos, last_keyword.size(), last_keyword) == 0) {
    lines->push_back(bytes.substr(pos));
    return bytes.size();
  }
  return std::string::npos;
}

enum class PcdData { kAscii, kBinary, kCompressed };

struct PcdHeader {
  std::vector<std::string> fields;
  std::uint64_t points = 0;
  PcdData data = PcdData::kAscii;
};

// PCL's ASCII parser reads a word that is no number as 0 and wraps integers
// that overflow their field (257 in a uint8 label becomes 1), and a short line
// shifts every later value. So the body is checked here, line by line: the
// first `points` non-empty lines must hold one number per value, each fitting
// its field's type.
void check_ascii_body(const std::string& path, std::size_t data_offset, std::uint64_t points,
                      const std::vector<std::string>& fields,
                      const std::vector<std::uint64_t>& sizes, const std::vector<char>& types,
                      const std::vector<std::uint64_t>& counts) {
  // Per value: the field it belongs to.
  std::vector<std::size_t> field_of;
  for (std::size_t f = 0; f < fields.size(); ++f) field_of.insert(field_of.end(), counts[f], f);
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(data_offset));
  if (!in) throw IoError(path, "cannot read the point data");
  std::uint64_t line_no = 0, seen = 0;
  std::string line;
  std::vector<std::string> words;
  while (seen < points && std::getline(in, line)) {
    ++line_no;
    words.clear();
    std::size_t i = 0;
    while (true) {
      i = line.find_first_not_of(" \t\r", i);
      if (i == std::string::npos) break;
      const std::size_t j = line.find_first_of(" \t\r", i);
      words.push_back(line.substr(i, j == std::string::npos ? std::string::npos : j - i));
      if (j == std::string::npos) break;
      i = j;
    }
    if (words.empty()) continue;
    const std::string where = "ASCII PCD point " + std::to_string(seen) + " (data line " +
                              std::to_string(line_no) + ")";
    if (words.size() != field_of.size()) {
      throw FormatError(path, where + " has " + std::to_string(words.size()) +
                                  " values, the header says " + std::to_string(field_of.size()));
    }
    for (std::size_t k = 0; k < words.size(); ++k) {
      const std::size_t f = field_of[k];
      char* end = nullptr;
      const double v = std::strtod(words[k].c_str(), &end);
      if (end == words[k].c_str() || *end != '\0') {
        throw FormatError(path, where + ": " + quote(words[k]) + " is not a number");
      }
      if (types[f] == 'F') continue;
      // Integer fields: the value must be a whole number within the type.
      const double bits = 8.0 * static_cast<double>(sizes[f]);
      const double lo = types[f] == 'U' ? 0.0 : -std::ldexp(1.0, static_cast<int>(bits) - 1);
      const double hi = types[f] == 'U' ? std::ldexp(1.0, static_cast<int>(bits)) - 1
                                        : std::ldexp(1.0, static_cast<int>(bits) - 1) - 1;
      if (!(v >= lo && v <= hi) || v != std::floor(v)) {
        throw FormatError(path, where + ": " + quote(words[k]) + " does not fit field '" +
                                    fields[f] + "' (" + std::string(1, types[f]) +
                                    std::to_string(sizes[f]) + ")");
      }
    }
    ++seen;
  }
  if (in.bad()) throw IoError(path, "read failed");
  if (seen < points) {
    throw FormatError(path, "truncated ASCII PCD: header promises " + std::to_string(points) +
                                " points, the body holds " + std::to_string(seen));
  }
}

// Where PCL's own header reader would take the body to start, so that the
// header checked here is the header PCL reads. PCL's reader (pcl 1.13,
// PCDReader::readHeader) takes a line by the prefix of its first word, skips
// empty lines and comments, stops at the first line it does not recognise -
// a line of blanks included - and does not stop at DATA: body bytes after it
// that happen to start with a keyword ("COLUMNS", "SIZE", "POINTS", ...)
// redefine the cloud. The fuzz targets found both ways to make PCL read a
// layout other than the one checked here, and PCL then read past its buffer.
// Returns the body offset PCL would use, or npos when PCL's header would
// differ from the one ending at `data_offset`.
std::size_t pcl_body_offset(const std::string& prefix, std::uint64_t file_size,
                            std::size_t data_offset) {
  const auto starts = [](const std::string& word, const char* keyword) {
    return word.compare(0, std::strlen(keyword), keyword) == 0;
  };
  std::size_t pos = 0, body = std::string::npos;
  while (pos < prefix.size()) {
    const std::size_t end = prefix.find('\n', pos);
    const std::size_t next = end == std::string::npos ? prefix.size() : end + 1;
    if (end == std::string::npos && prefix.size() < file_size) return std::string::npos;  // beyond what was read
    const std::string line = prefix.substr(pos, next - pos - (end == std::string::npos ? 0 : 1));
    pos = next;
    if (line.empty()) continue;
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (starts(word, "#") || starts(word, "VERSION") || starts(word, "VIEWPOINT")) continue;
    const bool layout = starts(word, "FIELDS") || starts(word, "COLUMNS") || starts(word, "SIZE") ||
                        starts(word, "TYPE") || starts(word, "COUNT") || starts(word, "WIDTH") ||
                        starts(word, "HEIGHT") || starts(word, "POINTS");
    if (layout || starts(word, "DATA")) {
      // A line that changes the layout, or a second DATA, after the DATA line.
      if (body != std::string::npos) return std::string::npos;
      if (starts(word, "DATA")) body = pos;
      continue;
    }
    break;
  }
  return body == data_offset ? body : std::string::npos;
}

// The keyword values of a PCD header as written, before they are checked
// against each other and against the file's size.
struct PcdKeywords {
  std::vector<std::string> fields;
  std::vector<std::uint64_t> sizes, counts;
  std::vector<char> types;
  std::uint64_t width = 0, height = 1, points = 0;
  bool has_width = false, has_points = false, has_data = false;
  PcdData data = PcdData::kAscii;
};

// The bytes of one point and its number of values, from SIZE and COUNT.
struct PcdPointLayout {
  std::uint64_t bytes = 0;
  std::uint64_t values = 0;
};

PcdData parse_pcd_encoding(const std::string& path, const std::string& word) {
  if (word == "ascii") return PcdData::kAscii;
  if (word == "binary") return PcdData::kBinary;
  if (word == "binary_compressed") return PcdData::kCompressed;
  throw FormatError(path, "PCD header: unknown DATA encoding " + quote(word));
}

// FIELDS (or COLUMNS), SIZE, TYPE and COUNT: one entry per field. A second
// FIELDS line replaces the first; the entries of every SIZE, TYPE and COUNT
// line are collected, and check_pcd_fields compares the lengths.
void parse_pcd_field_line(const std::string& path, const std::string& key,
                          const std::vector<std::string>& args, PcdKeywords* kw) {
  if (key == "FIELDS" || key == "COLUMNS") {
    kw->fields = args;
  } else if (key == "SIZE") {
    for (const auto& a : args) kw->sizes.push_back(parse_count(path, "SIZE", a));
  } else if (key == "TYPE") {
    for (const auto& a : args) {
      if (a.size() != 1) throw FormatError(path, "PCD header: TYPE " + quote(a) + " is not I, U or F");
      kw->types.push_back(a[0]);
    }
  } else {  // COUNT
    for (const auto& a : args) kw->counts.push_back(parse_count(path, "COUNT", a));
  }
}

// The keywords of every header line, in order; a line that is no keyword PCL
// knows, or a one-value keyword with another number of values, is refused.
PcdKeywords parse_pcd_keywords(const std::string& path, const std::vector<std::string>& lines) {
  PcdKeywords kw;
  for (const std::string& line : lines) {
    const auto words = split_words(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string& key = words[0];
    const std::vector<std::string> args(words.begin() + 1, words.end());
    const bool one_value = args.size() == 1;
    if (key == "VERSION" || key == "VIEWPOINT") {
      // Not needed here; PCL interprets them.
    } else if (key == "FIELDS" || key == "COLUMNS" || key == "SIZE" || key == "TYPE" || key == "COUNT") {
      parse_pcd_field_line(path, key, args, &kw);
    } else if (key == "WIDTH" && one_value) {
      kw.width = parse_count(path, "WIDTH", args[0]);
      kw.has_width = true;
    } else if (key == "HEIGHT" && one_value) {
      kw.height = parse_count(path, "HEIGHT", args[0]);
    } else if (key == "POINTS" && one_value) {
      kw.points = parse_count(path, "POINTS", args[0]);
      kw.has_points = true;
    } else if (key == "DATA" && one_value) {
      kw.has_data = true;
      kw.data = parse_pcd_encoding(path, args[0]);
    } else {
      throw FormatError(path, "not a PCD file: unexpected header line " + quote(line));
    }
  }
  return kw;
}

// Every field has a type PCL reads and a COUNT in range, and the lists agree
// in length (a missing COUNT line means one value per field, as in PCL).
PcdPointLayout check_pcd_fields(const std::string& path, PcdKeywords* kw) {
  if (kw->fields.empty()) throw FormatError(path, "PCD header has no FIELDS line");
  const std::size_t nf = kw->fields.size();
  if (kw->counts.empty()) kw->counts.assign(nf, 1);
  if (kw->sizes.size() != nf || kw->types.size() != nf || kw->counts.size() != nf) {
    throw FormatError(path, "PCD header: FIELDS, SIZE, TYPE and COUNT list different numbers of "
                            "entries");
  }
  PcdPointLayout layout;
  for (std::size_t i = 0; i < nf; ++i) {
    const std::uint64_t s = kw->sizes[i];
    const std::uint64_t count = kw->counts[i];
    const char t = kw->types[i];
    const bool ok = (s == 1 || s == 2 || s == 4 || s == 8) &&
                    (t == 'I' || t == 'U' || (t == 'F' && (s == 4 || s == 8)));
    if (!ok) {
      throw FormatError(path, "PCD header: field '" + kw->fields[i] + "' has unsupported type " +
                                  std::string(1, t) + std::to_string(s));
    }
    if (count == 0 || count > kMaxValuesPerPoint) {
      throw FormatError(path, "PCD header: field '" + kw->fields[i] + "' has COUNT " +
                                  std::to_string(count));
    }
    layout.bytes += s * count;
    layout.values += count;
    // Bounds every product of the body checks (points < 2^32, point size
    // < 2^20).
    if (layout.values > kMaxValuesPerPoint) {
      throw FormatError(path, "PCD header: more than " + std::to_string(kMaxValuesPerPoint) +
                                  " values per point");
    }
  }
  return layout;
}

// WIDTH x HEIGHT, the number of points PCL reads: below 2^32 (PCL stores it
// in 32 bits) and equal to POINTS when the header has that line.
std::uint64_t check_pcd_point_count(const std::string& path, const PcdKeywords& kw) {
  if (!kw.has_width) throw FormatError(path, "PCD header has no WIDTH line");
  constexpr std::uint64_t kU32 = std::numeric_limits<std::uint32_t>::max();
  const std::uint64_t width = kw.width, height = kw.height;
  if (width > kU32 || height > kU32 || (height != 0 && width > kU32 / height)) {
    throw FormatError(path, "PCD header promises WIDTH " + std::to_string(width) +
                                " x HEIGHT " + std::to_string(height) +
                                " points, more than a PCD file can hold (2^32 - 1)");
  }
  const std::uint64_t wh = width * height;
  if (kw.has_points && kw.points != wh) {
    throw FormatError(path, "PCD header: POINTS " + std::to_string(kw.points) +
                                " differs from WIDTH x HEIGHT = " + std::to_string(wh));
  }
  return wh;
}

// A binary_compressed body starts with two 32-bit sizes, compressed and
// uncompressed; PCL allocates and reads by them, so both must match the
// header and the file.
void check_compressed_sizes(const std::string& path, const std::string& prefix,
                            std::size_t data_offset, std::uint64_t body, std::uint64_t points,
                            std::uint64_t point_size, const std::string& promise) {
  if (points == 0) return;
  if (body < 8) {
    throw FormatError(path, "truncated binary_compressed PCD: the body is " +
                                std::to_string(body) + " bytes, too short for its sizes");
  }
  std::uint32_t packed = 0, unpacked = 0;
  if (data_offset + 8 > prefix.size()) throw FormatError(path, "PCD header too long");
  std::memcpy(&packed, prefix.data() + data_offset, 4);
  std::memcpy(&unpacked, prefix.data() + data_offset + 4, 4);
  if (static_cast<std::uint64_t>(unpacked) != points * point_size) {
    throw FormatError(path, "corrupt binary_compressed PCD: " + promise +
                                " but the body unpacks to " + std::to_string(unpacked) +
                                " bytes");
  }
  if (packed > body - 8) {
    throw FormatError(path, "truncated binary_compressed PCD: the body claims " +
                                std::to_string(packed) + " compressed bytes but holds " +
                                std::to_string(body - 8));
  }
  // LZF expands one 3-byte back-reference to at most 264 bytes.
  if (static_cast<std::uint64_t>(unpacked) > 100ull * packed + 1024) {
    throw FormatError(path, "corrupt binary_compressed PCD: " + std::to_string(packed) +
                                " compressed bytes cannot hold " + std::to_string(unpacked));
  }
}

// Does the body hold what the header promises? (Checked with divisions so
// that no product can overflow.)
void check_pcd_body(const std::string& path, const std::string& prefix, std::uint64_t file_size,
                    std::size_t data_offset, const PcdKeywords& kw, std::uint64_t points,
                    const PcdPointLayout& layout) {
  const std::uint64_t body = file_size - data_offset;
  const std::string promise = "header promises " + std::to_string(points) + " points of " +
                              std::to_string(layout.bytes) + " bytes";
  switch (kw.data) {
    case PcdData::kBinary:
      if (points > body / layout.bytes) {
        throw FormatError(path, "truncated binary PCD: " + promise + " but the body has only " +
                                    std::to_string(body) + " bytes");
      }
      break;
    case PcdData::kCompressed:
      check_compressed_sizes(path, prefix, data_offset, body, points, layout.bytes, promise);
      break;
    case PcdData::kAscii:
      // Every value takes at least one character and one separator.
      if (points > 0 && points > (body + 1) / (2 * layout.values)) {
        throw FormatError(path, "truncated ASCII PCD: header promises " +
                                    std::to_string(points) + " points of " +
                                    std::to_string(layout.values) + " values but the body has only " +
                                    std::to_string(body) + " bytes");
      }
      check_ascii_body(path, data_offset, points, kw.fields, kw.sizes, kw.types, kw.counts);
      break;
  }
}

// Parses and checks a PCD header (v0.5 to v0.7) against the size of the file.
PcdHeader check_pcd_header(const std::string& path) {
  const std::uint64_t size = file_size_of(path);
  if (size == 0) throw FormatError(path, "file is empty, not a PCD file");
  const std::string prefix = read_prefix(path, size);
  std::vector<std::string> lines;
  const std::size_t data_offset = header_lines(prefix, "DATA", &lines);

  PcdKeywords kw = parse_pcd_keywords(path, lines);
  if (!kw.has_data || data_offset == std::string::npos) {
    throw FormatError(path, "not a PCD file: no DATA line in the header");
  }
  if (pcl_body_offset(prefix, size, data_offset) != data_offset) {
    throw FormatError(path, "PCD header: a blank line within the header, or body bytes after the "
                            "DATA line that read as another header line (PCL would read the file "
                            "differently)");
  }
  const PcdPointLayout layout = check_pcd_fields(path, &kw);
  PcdHeader h;
  h.points = check_pcd_point_count(path, kw);
  check_pcd_body(path, prefix, size, data_offset, kw, h.points, layout);
  h.fields = kw.fields;
  h.data = kw.data;
  return h;
}

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  for (const auto& f : cloud.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::size_t field_bytes(std::uint8_t datatype) {
  using F = pcl::PCLPointField;
  switch (datatype) {
    case F::INT8: case F::UINT8: return 1;
    case F::INT16: case F::UINT16: return 2;
    case F::INT32: case F::UINT32: case F::FLOAT32: return 4;
    case F::INT64: case F::UINT64: case F::FLOAT64: return 8;
    default: return 0;
  }
}

template <typename T>
double load_as(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return static_cast<double>(v);
}

double value_at(const std::uint8_t* p, std::uint8_t datatype) {
  using F = pcl::PCLPointField;
  switch (datatype) {
    case F::INT8: return load_as<std::int8_t>(p);
    case F::UINT8: return load_as<std::uint8_t>(p);
    case F::INT16: return load_as<std::int16_t>(p);
    case F::UINT16: return load_as<std::uint16_t>(p);
    case F::INT32: return load_as<std::int32_t>(p);
    case F::UINT32: return load_as<std::uint32_t>(p);
    case F::INT64: return load_as<std::int64_t>(p);
    case F::UINT64: return load_as<std::uint64_t>(p);
    case F::FLOAT32: return load_as<float>(p);
    case F::FLOAT64: return load_as<double>(p);
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

// Copies the named fields out of a PCL cloud, converting any numeric type.
CloudData extract(const std::string& path, const pcl::PCLPointCloud2& cloud, bool with_label,
                  const std::string& what) {
  const std::uint64_t n = static_cast<std::uint64_t>(cloud.width) * cloud.height;
  if (cloud.is_bigendian) throw FormatError(path, "big-endian point data is not supported");
  if (cloud.point_step == 0 || cloud.data.size() / cloud.point_step < n) {
    throw FormatError(path, "the point data is shorter than the header promises");
  }
  std::vector<std::string> names = {"x", "y", "z"};
  if (with_label) names.push_back("label");
  std::vector<const pcl::PCLPointField*> fields;
  for (const auto& name : names) {
    const pcl::PCLPointField* f = find_field(cloud, name);
    if (f == nullptr) {
      std::string have;
      for (const auto& g : cloud.fields) have += (have.empty() ? "" : " ") + g.name;
      throw FormatError(path, "has no field '" + name + "' (fields: " + have + "); " + what);
    }
    const std::size_t bytes = field_bytes(f->datatype);
    if (bytes == 0 || f->count < 1 || f->offset + bytes > cloud.point_step) {
      throw FormatError(path, "field '" + name + "' has an unsupported type or layout");
    }
    fields.push_back(f);
  }
  CloudData out;
  out.xyz.resize(3, static_cast<Eigen::Index>(n));
  if (with_label) out.labels.resize(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint8_t* point = cloud.data.data() + i * cloud.point_step;
    for (int k = 0; k < 3; ++k) {
      out.xyz(k, static_cast<Eigen::Index>(i)) =
          static_cast<float>(value_at(point + fields[k]->offset, fields[k]->datatype));
    }
    if (with_label) out.labels[i] = value_at(point + fields[3]->offset, fields[3]->datatype);
  }
  return out;
}

// Builds a PCL cloud of float x y z and optionally uint32 label.
pcl::PCLPointCloud2 make_cloud(const std::string& path, const Eigen::Matrix3Xf& xyz,
                               const std::vector<std::uint32_t>* labels) {
  const auto n = static_cast<std::uint64_t>(xyz.cols());
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw DataError(path, "too many points for a PCD file");
  }
  pcl::PCLPointCloud2 cloud;
  const char* names[] = {"x", "y", "z", "label"};
  const int nfields = labels ? 4 : 3;
  for (int k = 0; k < nfields; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = static_cast<std::uint32_t>(4 * k);
    f.datatype = k < 3 ? pcl::PCLPointField::FLOAT32 : pcl::PCLPointField::UINT32;
    f.count = 1;
    cloud.fields.push_back(f);
  }
  cloud.width = static_cast<std::uint32_t>(n);
  cloud.height = 1;
  cloud.point_step = static_cast<std::uint32_t>(4 * nfields);
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.is_bigendian = false;
  cloud.data.resize(static_cast<std::size_t>(cloud.row_step));
  for (std::uint64_t i = 0; i < n; ++i) {
    std::uint8_t* p = cloud.data.data() + i * cloud.point_step;
    std::memcpy(p, xyz.col(static_cast<Eigen::Index>(i)).data(), 12);
    if (labels) std::memcpy(p + 12, &(*labels)[i], 4);
  }
  return cloud;
}

// --- PLY headers --------------------------------------------------------------

std::uint64_t ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" ||
      t == "float32") {
    return 4;
  }
  if (t == "double" || t == "float64") return 8;
  return 0;
}

bool ply_float_type(const std::string& t) {
  return t == "float" || t == "float32" || t == "double" || t == "float64";
}

bool ply_signed_integer_type(const std::string& t) {
  return t == "char" || t == "int8" || t == "short" || t == "int16" || t == "int" || t == "int32";
}

// One element of a PLY header and what its properties take in the body.
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t fixed_bytes = 0;  // scalar properties, plus the count of each list
  std::uint64_t values = 0;       // minimum number of ASCII values per element
  bool lists = false;
  std::vector<std::uint64_t> list_count_sizes;  // per property: 0 scalar, else the count's bytes
  // Per property, for the binary walk: the scalar's (or the list items')
  // bytes, and whether the list's count is a signed type.
  std::vector<std::uint64_t> value_sizes;
  std::vector<bool> signed_counts;
  std::vector<std::string> property_names;
};

struct PlyHeader {
  std::string format;  // ascii, binary_little_endian or binary_big_endian
  std::vector<PlyElement> elements;
};

// The header is text, and its last line is "end_header" alone: assimp's PLY
// reader (5.2.5) never returns from a file whose "end_header" is followed by
// a vertical tab (found by fuzz/fuzz_load_object_ply.cpp). Control characters
// are refused, and bytes outside ASCII are allowed in comments only: a format
// line with 0xff bytes in it and a second format line after it was read as
// ASCII by assimp and as binary here, and assimp then allocated 7.5 GB for a
// 500-byte file (found by fuzz/fuzz_load_object_ply.cpp).
void check_ply_header_text(const std::string& path, const std::vector<std::string>& lines) {
  if (lines.back() != "end_header") {
    throw FormatError(path, "PLY header: the last line is " + quote(lines.back()) +
                                ", not 'end_header'");
  }
  for (const std::string& line : lines) {
    const bool comment = line.rfind("comment", 0) == 0 || line.rfind("obj_info", 0) == 0;
    for (char c : line) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 32 && c != '\t') throw FormatError(path, "PLY header: control character in " + quote(line));
      if (u >= 127 && !comment) throw FormatError(path, "PLY header: a byte outside ASCII in " + quote(line));
    }
  }
}

// The format line comes right after the magic, once, and the readers behind
// this check must agree on it.
void check_ply_format_line(const std::string& path, const std::vector<std::string>& lines) {
  const auto w = lines.size() > 1 ? split_words(lines[1]) : std::vector<std::string>{};
  if (w.size() != 3 || w[0] != "format" ||
      (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian") ||
      w[2].find_first_not_of("0123456789.") != std::string::npos) {
    throw FormatError(path, "PLY header: the second line must be 'format ascii|binary_little_endian|"
                            "binary_big_endian <version>', not " +
                                quote(lines.size() > 1 ? lines[1] : std::string()));
  }
}

// "element NAME COUNT", a name not declared before: two elements of one name
// (two "vertex" lists) corrupted assimp's heap (a bad free in ~Importer;
// found by fuzz/fuzz_load_object_ply.cpp).
PlyElement parse_ply_element(const std::string& path, const std::vector<std::string>& w,
                             const std::vector<PlyElement>& elements) {
  PlyElement e;
  e.name = w[1];
  std::uint64_t count = 0;
  if (!parse_u64(w[2], &count)) {
    throw FormatError(path, "PLY header: element count " + quote(w[2]) + " is not an integer");
  }
  e.count = count;
  for (const PlyElement& other : elements) {
    if (other.name == e.name) {
      throw FormatError(path, "PLY header: element '" + e.name + "' is declared twice");
    }
  }
  return e;
}

// "property list COUNT_TYPE ITEM_TYPE NAME" or "property TYPE NAME", added
// to the element `e` it follows.
void parse_ply_property(const std::string& path, const std::string& line,
                        const std::vector<std::string>& w, PlyElement* e) {
  if (w.size() == 5 && w[1] == "list") {
    const std::uint64_t cs = ply_type_size(w[2]);
    if (cs == 0 || ply_type_size(w[3]) == 0) {
      throw FormatError(path, "PLY header: unknown list type in " + quote(line));
    }
    // A list's size is a count: a floating-point size type made assimp read
    // float bits as a count and allocate 32 GB (found by
    // fuzz/fuzz_load_object_ply.cpp).
    if (ply_float_type(w[2])) {
      throw FormatError(path, "PLY header: the size of a list must be an integer type in " +
                                  quote(line));
    }
    e->fixed_bytes += cs;
    e->values += 1;
    e->lists = true;
    e->list_count_sizes.push_back(cs);
    e->value_sizes.push_back(ply_type_size(w[3]));
    e->signed_counts.push_back(ply_signed_integer_type(w[2]));
    e->property_names.push_back(w[4]);
  } else if (w.size() == 3 && ply_type_size(w[1]) != 0) {
    e->fixed_bytes += ply_type_size(w[1]);
    e->values += 1;
    e->list_count_sizes.push_back(0);
    e->value_sizes.push_back(ply_type_size(w[1]));
    e->signed_counts.push_back(false);
    e->property_names.push_back(w[2]);
  } else {
    throw FormatError(path, "PLY header: cannot parse " + quote(line));
  }
}

// The format, the elements and their properties, in the header's order. A
// property belongs to the element before it; any other line is refused.
PlyHeader parse_ply_header(const std::string& path, const std::vector<std::string>& lines) {
  PlyHeader h;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto w = split_words(lines[i]);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info" || w[0] == "end_header") continue;
    if (w[0] == "format") {
      if (i != 1) throw FormatError(path, "PLY header: a second format line " + quote(lines[i]));
      h.format = w[1];
    } else if (w[0] == "element" && w.size() == 3) {
      h.elements.push_back(parse_ply_element(path, w, h.elements));
    } else if (w[0] == "property" && !h.elements.empty()) {
      parse_ply_property(path, lines[i], w, &h.elements.back());
    } else {
      throw FormatError(path, "PLY header: unexpected line " + quote(lines[i]));
    }
  }
  return h;
}

// The smallest body that can hold every element the header announces, and
// the counts of the vertex and face elements.
PlyInfo check_ply_element_sizes(const std::string& path, const std::vector<PlyElement>& elements,
                                bool ascii, std::uint64_t body) {
  std::uint64_t need = 0;
  PlyInfo info;
  for (const PlyElement& e : elements) {
    // An element without properties takes no bytes, so no file size bounds
    // its count; PCL's reader loops over all of them (a 200-byte file with
    // 10^16 such elements never finished; found by fuzz/fuzz_load_object_ply.cpp).
    if (e.values == 0 && e.count > 0) {
      throw FormatError(path, "PLY header: element '" + e.name + "' has no properties");
    }
    const std::uint64_t per = ascii ? 2 * std::max<std::uint64_t>(e.values, 1) : e.fixed_bytes;
    if (per > 0 && e.count > (body + 1) / per) {
      throw FormatError(path, "truncated PLY: header promises " + std::to_string(e.count) + " " +
                                  e.name + " elements but the body has only " +
                                  std::to_string(body) + " bytes");
    }
    need += e.count * per;
    if (need > body + 1) {
      throw FormatError(path, "truncated PLY: the body (" + std::to_string(body) +
                                  " bytes) cannot hold the elements the header promises");
    }
    if (e.name == "vertex") {
      info.vertices = e.count;
      info.vertex_lists = e.lists;
      info.vertex_properties = e.property_names;
    }
    if (e.name == "face") info.faces = e.count;
  }
  return info;
}

// A mesh goes to assimp, whose reader knows the elements "vertex" and "face"
// and reads an ASCII body of any other element out of step: with "vertez" in
// place of "vertex" it read a coordinate as a face's vertex count and
// allocated 10 GB (found by fuzz/fuzz_load_object_ply.cpp). An ASCII mesh
// holds exactly these two elements; a binary body is read in step whatever
// its elements (IoTest.BinaryPlyMeshesInBothByteOrders has an "edge" element).
void check_ply_mesh_elements(const std::string& path, const std::vector<PlyElement>& elements,
                             bool ascii, const PlyInfo& info) {
  if (info.faces == 0) return;
  for (const PlyElement& e : elements) {
    if (ascii && e.name != "vertex" && e.name != "face") {
      throw FormatError(path, "PLY mesh: element '" + e.name +
                                  "' is not read (an ASCII mesh holds the elements 'vertex' and 'face' only)");
    }
  }
  if (info.vertices == 0) throw FormatError(path, "PLY mesh: faces but no vertex element");
}

// An ASCII list whose count is a huge number made assimp's reader try to
// allocate gigabytes for a 300-byte file (found by
// fuzz/fuzz_load_object_ply.cpp). assimp reads one element per line, so the
// body is checked the same way: each line holds exactly the numbers its
// element announces, and every list count fits its type.
void check_ply_ascii_body(const std::string& path, std::size_t body_offset,
                          const std::vector<PlyElement>& elements) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(body_offset));
  // `word` lives across lines: a failed read leaves it as it was, and the
  // error message quotes it.
  std::string line, word;
  // The whole word must be the number: an embedded NUL ends strtod's view
  // of it, not assimp's.
  const auto is_number = [](const std::string& w) {
    char* end = nullptr;
    std::strtod(w.c_str(), &end);
    return !w.empty() && end == w.c_str() + w.size();
  };
  for (const PlyElement& e : elements) {
    for (std::uint64_t k = 0; k < e.count; ++k) {
      const std::string where = e.name + " element " + std::to_string(k);
      if (!std::getline(in, line)) throw FormatError(path, "truncated PLY: the body ends before " + where);
      std::istringstream words(line);
      for (const std::uint64_t count_size : e.list_count_sizes) {
        if (!(words >> word) || !is_number(word)) {
          throw FormatError(path, "PLY: " + where + " has too few values or " + quote(word) +
                                      " is not a number");
        }
        if (count_size == 0) continue;
        std::uint64_t n = 0;
        const std::uint64_t limit = count_size >= 4 ? 0xffffffffu : (1ull << (8 * count_size)) - 1;
        if (!parse_u64(word, &n) || n > limit) {
          throw FormatError(path, "PLY: list size " + quote(word) + " in " + where +
                                      " does not fit its type");
        }
        for (std::uint64_t j = 0; j < n; ++j) {
          if (!(words >> word) || !is_number(word)) {
            throw FormatError(path, "PLY: the list of " + where + " is shorter than its size " +
                                        std::to_string(n) + " or holds a non-number");
          }
        }
      }
      if (words >> word) throw FormatError(path, "PLY: " + where + " has more values than announced");
    }
  }
}

// The same for a binary body: a list count is read from the file, and a
// count of 10^9 in a 400-byte file made assimp's reader allocate for it
// (found by fuzz/fuzz_load_object_ply.cpp). The body is walked element by
// element; every list must fit in the bytes that remain, and a signed count
// must not be negative. The walk is linear in the body's size.
void check_ply_binary_lists(const std::string& path, std::size_t body_offset, std::uint64_t body,
                            const std::vector<PlyElement>& elements, bool big_endian) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(body_offset));
  std::uint64_t left = body;
  unsigned char bytes[8];
  const auto skip = [&](std::uint64_t n, const std::string& where) {
    if (n > left) throw FormatError(path, "truncated PLY: the body ends inside " + where);
    in.seekg(static_cast<std::streamoff>(n), std::ios::cur);
    left -= n;
  };
  for (const PlyElement& e : elements) {
    if (!e.lists) {  // fixed size: checked by check_ply_element_sizes
      skip(e.count * e.fixed_bytes, "the " + e.name + " elements");
      continue;
    }
    for (std::uint64_t k = 0; k < e.count; ++k) {
      for (std::size_t p = 0; p < e.list_count_sizes.size(); ++p) {
        const std::uint64_t cs = e.list_count_sizes[p];
        if (cs == 0) {
          skip(e.value_sizes[p], e.name + " element " + std::to_string(k));
          continue;
        }
        const std::string where = "the list of " + e.name + " element " + std::to_string(k);
        if (cs > left || !in.read(reinterpret_cast<char*>(bytes), static_cast<std::streamsize>(cs))) {
          throw FormatError(path, "truncated PLY: the body ends inside " + where);
        }
        left -= cs;
        std::uint64_t n = 0;
        for (std::uint64_t b = 0; b < cs; ++b) {
          const unsigned char byte = bytes[big_endian ? b : cs - 1 - b];
          n = (n << 8) | byte;
        }
        if (e.signed_counts[p] && (n >> (8 * cs - 1)) != 0) {
          throw FormatError(path, "PLY: " + where + " has a negative size");
        }
        if (e.value_sizes[p] != 0 && n > left / e.value_sizes[p]) {
          throw FormatError(path, "PLY: " + where + " announces " + std::to_string(n) +
                                      " values, more than the " + std::to_string(left) +
                                      " bytes left in the file hold");
        }
        skip(n * e.value_sizes[p], where);
      }
    }
  }
}

}  // namespace

CloudData read_pcd_cloud(const std::string& path, bool with_label) {
  core::require_regular_file(path);
  const PcdHeader header = check_pcd_header(path);
  const std::string what = with_label ? "a scene file needs x y z label" : "a cloud needs x y z";
  if (header.points == 0) {
    // Still report a missing field first: it says more about the file.
    for (const char* name : {"x", "y", "z"}) {
      if (std::find(header.fields.begin(), header.fields.end(), name) == header.fields.end()) {
        throw FormatError(path, std::string("has no field '") + name + "'; " + what);
      }
    }
    return CloudData{};
  }
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  int rc = -1;
  try {
    pcl::PCDReader reader;
    rc = reader.read(path, cloud, origin, orientation, version);
  } catch (const std::bad_alloc&) {
    throw FormatError(path, "PCL ran out of memory reading the file");
  } catch (const std::exception& e) {
    throw FormatError(path, std::string("PCL could not read the file: ") + e.what());
  }
  if (rc < 0) throw FormatError(path, "corrupt or truncated PCD file (PCL could not read it)");
  if (static_cast<std::uint64_t>(cloud.width) * cloud.height != header.points) {
    throw FormatError(path, "PCL read " +
                                std::to_string(static_cast<std::uint64_t>(cloud.width) *
                                               cloud.height) +
                                " points, the header promises " + std::to_string(header.points));
  }
  return extract(path, cloud, with_label, what);
}

PlyInfo inspect_ply(const std::string& path) {
  core::require_regular_file(path);
  const std::uint64_t size = file_size_of(path);
  const std::string prefix = read_prefix(path, size);
  std::vector<std::string> lines;
  const std::size_t body_offset = header_lines(prefix, "end_header", &lines);
  if (lines.empty() || lines[0] != "ply") throw FormatError(path, "not a PLY file (no 'ply' magic)");
  if (body_offset == std::string::npos) {
    throw FormatError(path, "PLY header has no end_header line");
  }
  check_ply_header_text(path, lines);
  check_ply_format_line(path, lines);
  const PlyHeader header = parse_ply_header(path, lines);
  // A known format: check_ply_format_line.
  const bool ascii = header.format == "ascii";
  const std::uint64_t body = size - body_offset;
  const PlyInfo info = check_ply_element_sizes(path, header.elements, ascii, body);
  check_ply_mesh_elements(path, header.elements, ascii, info);
  if (ascii) {
    check_ply_ascii_body(path, body_offset, header.elements);
  } else if (std::any_of(header.elements.begin(), header.elements.end(),
                         [](const PlyElement& e) { return e.lists; })) {
    check_ply_binary_lists(path, body_offset, body, header.elements,
                           header.format == "binary_big_endian");
  }
  return info;
}

CloudData read_ply_cloud(const std::string& path) {
  const PlyInfo info = inspect_ply(path);
  // PCL's reader stores list properties of vertices in its own way and, in
  // Debian's build, aborts on an assertion when such a list does not fit
  // (found by fuzz/fuzz_load_object_ply.cpp); a point cloud has no use for
  // them.
  if (info.vertex_lists) {
    throw FormatError(path, "PLY cloud: list properties in the vertex element are not supported");
  }
  // PCL packs red, green and blue (or diffuse_red, ...) into one field that
  // a red property opens; a green or blue before any red made it write past
  // the point and abort on an assertion (found by fuzz/fuzz_load_object_ply.cpp).
  bool red = false;
  for (const std::string& name : info.vertex_properties) {
    const std::string colour = name.rfind("diffuse_", 0) == 0 ? name.substr(8) : name;
    red = red || colour == "red";
    if ((colour == "green" || colour == "blue") && !red) {
      throw FormatError(path, "PLY cloud: vertex property '" + name +
                                  "' comes before any red one (colours are read as red, green, blue)");
    }
  }
  if (info.vertices == 0) return CloudData{};
  pcl::PCLPointCloud2 cloud;
  int rc = -1;
  try {
    pcl::PLYReader reader;
    rc = reader.read(path, cloud);
  } catch (const std::bad_alloc&) {
    throw FormatError(path, "PCL ran out of memory reading the file");
  } catch (const std::exception& e) {
    throw FormatError(path, std::string("PCL could not read the file: ") + e.what());
  }
  if (rc < 0) throw FormatError(path, "corrupt or truncated PLY file (PCL could not read it)");
  if (static_cast<std::uint64_t>(cloud.width) * cloud.height != info.vertices) {
    throw FormatError(path, "PCL read a different number of vertices than the header promises");
  }
  return extract(path, cloud, false, "a cloud needs x y z");
}

void write_pcd(const std::string& path, const Eigen::Matrix3Xf& xyz,
               const std::vector<std::uint32_t>* labels, PcdEncoding encoding) {
  if (xyz.cols() == 0) throw DataError(path, "refusing to write a cloud without points");
  SPATIALREL_CHECK(labels == nullptr || labels->size() == static_cast<std::size_t>(xyz.cols()),
                   "one label per point");
  const pcl::PCLPointCloud2 cloud = make_cloud(path, xyz, labels);
  core::AtomicFile file(path);
  int rc = -1;
  try {
    pcl::PCDWriter writer;
    switch (encoding) {
      case PcdEncoding::kAscii:
        // 9 significant digits round-trip any float exactly.
        rc = writer.writeASCII(file.temp_path(), cloud, Eigen::Vector4f::Zero(),
                               Eigen::Quaternionf::Identity(), 9);
        break;
      case PcdEncoding::kBinary:
        rc = writer.writeBinary(file.temp_path(), cloud);
        break;
      case PcdEncoding::kBinaryCompressed:
        rc = writer.writeBinaryCompressed(file.temp_path(), cloud);
        break;
    }
  } catch (const std::exception& e) {
    throw IoError(path, std::string("cannot write the PCD file: ") + e.what());
  }
  if (rc < 0) throw IoError(path, "cannot write the PCD file (disk full or no permission?)");
  file.commit();
}

}  // namespace geometry

// --- public API -----------------------------------------------------------------

double metres_per(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre: return 1.0;
    case LengthUnit::kCentimetre: return 0.01;
    case LengthUnit::kMillimetre: return 0.001;
  }
  return 1.0;
}

LengthUnit length_unit_from_name(const std::string& name) {
  if (name == "m") return LengthUnit::kMetre;
  if (name == "cm") return LengthUnit::kCentimetre;
  if (name == "mm") return LengthUnit::kMillimetre;
  throw OptionsError("unknown length unit '" + name + "' (m, cm or mm)");
}

Scene load_scene(const std::string& path, LengthUnit unit) {
  geometry::CloudData data = geometry::read_pcd_cloud(path, true);
  if (unit != LengthUnit::kMetre) data.xyz *= static_cast<float>(metres_per(unit));
  const auto n = data.xyz.cols();
  if (n == 0) throw DataError(path, "the scene file has no points");
  if (!data.xyz.allFinite()) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!data.xyz.col(i).allFinite()) {
        throw DataError(path, "point " + std::to_string(i) + " has a NaN or infinite coordinate");
      }
    }
  }
  Eigen::Index counts[2] = {0, 0};
  for (std::size_t i = 0; i < data.labels.size(); ++i) {
    const double l = data.labels[i];
    if (l != 0.0 && l != 1.0) {
      std::ostringstream v;
      v << l;
      throw DataError(path, "point " + std::to_string(i) + " has label " + v.str() +
                                "; a scene file labels its two objects 0 and 1");
    }
    ++counts[l == 1.0 ? 1 : 0];
  }
  const std::string stem = std::filesystem::path(path).stem().string();
  Scene scene;
  for (int k = 0; k < 2; ++k) {
    if (counts[k] == 0) {
      throw DataError(path, "no points with label " + std::to_string(k) +
                                "; a scene file needs both objects (labels 0 and 1)");
    }
    scene.objects[k].name = stem + "#" + std::to_string(k);
    scene.objects[k].points.resize(3, counts[k]);
  }
  Eigen::Index fill[2] = {0, 0};
  for (Eigen::Index i = 0; i < n; ++i) {
    const int k = data.labels[static_cast<std::size_t>(i)] == 1.0 ? 1 : 0;
    scene.objects[k].points.col(fill[k]++) = data.xyz.col(i);
  }
  for (int k = 0; k < 2; ++k) {
    // Centroid in double: a float sum over 10^5 points loses digits.
    const Eigen::Vector3d c = scene.objects[k].points.cast<double>().rowwise().mean();
    scene.poses[k] = Pose::Identity();
    scene.poses[k].translation = c;
    scene.objects[k].points.colwise() -= c.cast<float>();
  }
  scene.validate(path);
  check_tabletop_extent(scene, path);
  return scene;
}

void save_scene(const std::string& path, const Scene& scene, PcdEncoding encoding) {
  scene.validate(path);
  const Eigen::Index n0 = scene.objects[0].size(), n1 = scene.objects[1].size();
  Eigen::Matrix3Xf xyz(3, n0 + n1);
  xyz.leftCols(n0) = scene.world_points(0);
  xyz.rightCols(n1) = scene.world_points(1);
  std::vector<std::uint32_t> labels(static_cast<std::size_t>(n0 + n1), 0);
  std::fill(labels.begin() + n0, labels.end(), 1u);
  geometry::write_pcd(path, xyz, &labels, encoding);
}

void save_object_cloud(const std::string& path, const ObjectCloud& object,
                       PcdEncoding encoding) {
  if (object.size() == 0) throw DataError(path, "object '" + object.name + "' has no points");
  if (!object.points.allFinite()) {
    throw DataError(path, "object '" + object.name + "' has NaN or infinite coordinates");
  }
  geometry::write_pcd(path, object.points, nullptr, encoding);
}

}  // namespace spatialrel
