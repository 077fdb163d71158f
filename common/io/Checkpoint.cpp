#include "common/io/Checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/core/Error.h"

namespace gei::io {
namespace {
constexpr const char* kHeader = "gei-checkpoint";

// FNV-1a, 64 bits, in hexadecimal: enough to tell a torn record from a whole one.
std::string checksum(const std::string& s) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// The whole record in one write from offset 0 (mode 0666 less the process's umask).
void writeAll(const std::string& path, const std::string& record, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC, 0666);
  if (fd < 0) throw InputError(path + ": cannot write the checkpoint (" + std::strerror(errno) + ")");
  const ssize_t n = ::pwrite(fd, record.data(), record.size(), 0);
  const int write_errno = errno;
  ::close(fd);
  if (n != static_cast<ssize_t>(record.size()))
    throw InputError(path + ": writing the checkpoint failed (" + (n < 0 ? std::strerror(write_errno) : "short write") + ")");
}

std::string hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}
double parseDouble(const std::string& s, const std::string& where) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    throw InputError(where + ": '" + s + "' is not a number");
  return v;
}
}  // namespace

void CheckpointWriter::add(const std::string& key, const char* kind, const std::string& value) {
  if (key.empty() || key.find_first_of("\t\n\r") != std::string::npos)
    throw std::invalid_argument("checkpoint key '" + key + "' is empty or holds a tab or line break");
  lines_[key] = std::string(kind) + "\t" + value;
}

void CheckpointWriter::put(const std::string& key, double v) { add(key, "f", hex(v)); }
void CheckpointWriter::put(const std::string& key, long long v) { add(key, "i", std::to_string(v)); }
void CheckpointWriter::put(const std::string& key, const std::string& v) {
  if (v.find_first_of("\t\n\r") != std::string::npos)
    throw std::invalid_argument("checkpoint text for '" + key + "' holds a tab or line break");
  add(key, "s", v);
}
void CheckpointWriter::put(const std::string& key, const std::vector<double>& v) {
  std::string s = std::to_string(v.size());
  for (double x : v) s += " " + hex(x);
  add(key, "v", s);
}

std::string CheckpointWriter::text() const {
  std::string out;
  for (const auto& [key, line] : lines_) out += key + "\t" + line + "\n";
  return out;
}

void CheckpointWriter::save(const std::string& path) const {
  const std::string body = text();
  const std::string record = std::string(kHeader) + " " + std::to_string(body.size()) + " " + checksum(body) + "\n" + body;
  if (record.size() <= kInPlaceBytes) {
    writeAll(path, record, O_WRONLY | O_CREAT);
    return;
  }
  const std::string tmp = path + ".tmp";
  writeAll(tmp, record, O_WRONLY | O_CREAT | O_TRUNC);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot replace the checkpoint (" + ec.message() + ")");
}

CheckpointReader CheckpointReader::load(const std::string& path) {
  std::ifstream in(path);
  if (!in || !std::filesystem::is_regular_file(path)) throw InputError(path + ": cannot read the checkpoint (not a readable file)");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string file = ss.str();
  const auto eol = file.find('\n');
  std::istringstream header(file.substr(0, eol));
  std::string tag, sum;
  long long bytes = -1;
  header >> tag >> bytes >> sum;
  if (eol == std::string::npos || tag != kHeader || bytes < 0 || sum.empty())
    throw InputError(path + ": not a checkpoint (expected a first line '" + kHeader + " <bytes> <checksum>')");
  const std::string body = file.substr(eol + 1, static_cast<size_t>(bytes));
  if (body.size() != static_cast<size_t>(bytes) || checksum(body) != sum)
    throw InputError(path + ": the checkpoint is torn or altered (its " + std::to_string(bytes) +
                     " bytes do not match the header's checksum)");
  return parse(body, path);
}

CheckpointReader CheckpointReader::parse(const std::string& text, const std::string& origin) {
  CheckpointReader r;
  r.origin_ = origin;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    const auto a = line.find('\t');
    const auto b = a == std::string::npos ? a : line.find('\t', a + 1);
    if (b == std::string::npos)
      throw InputError(locate(origin, n, "expected 'key<TAB>kind<TAB>value', got '" + line.substr(0, 80) + "'"));
    const std::string kind = line.substr(a + 1, b - a - 1);
    if (kind != "f" && kind != "i" && kind != "s" && kind != "v")
      throw InputError(locate(origin, n, "kind '" + kind + "' is none of f, i, s, v"));
    r.entries_[line.substr(0, a)] = {kind, line.substr(b + 1)};
  }
  return r;
}

const CheckpointReader::Entry& CheckpointReader::entry(const std::string& key, const char* kind) const {
  const auto it = entries_.find(key);
  if (it == entries_.end()) throw InputError(origin_ + ": no '" + key + "' in the checkpoint");
  if (it->second.kind != kind)
    throw InputError(origin_ + ": '" + key + "' is of kind " + it->second.kind + ", expected " + kind);
  return it->second;
}

double CheckpointReader::number(const std::string& key) const {
  return parseDouble(entry(key, "f").value, origin_ + ": " + key);
}

long long CheckpointReader::integer(const std::string& key) const {
  const auto& v = entry(key, "i").value;
  try {
    size_t used = 0;
    const long long x = std::stoll(v, &used);
    if (used == v.size()) return x;
  } catch (const std::exception&) {
  }
  throw InputError(origin_ + ": " + key + ": '" + v + "' is not an integer");
}

std::string CheckpointReader::text(const std::string& key) const { return entry(key, "s").value; }

std::vector<double> CheckpointReader::numbers(const std::string& key) const {
  std::istringstream in(entry(key, "v").value);
  long long n = -1;
  in >> n;
  if (!in || n < 0) throw InputError(origin_ + ": " + key + ": expected a count first");
  std::vector<double> v;
  v.reserve(static_cast<size_t>(n));
  std::string tok;
  while (in >> tok) v.push_back(parseDouble(tok, origin_ + ": " + key));
  if (static_cast<long long>(v.size()) != n)
    throw InputError(origin_ + ": " + key + ": " + std::to_string(v.size()) + " values, the count says " + std::to_string(n));
  return v;
}

}  // namespace gei::io
