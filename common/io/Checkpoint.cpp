#include "common/io/Checkpoint.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/core/Error.h"

namespace gei::io {
namespace {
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
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw InputError(tmp + ": cannot write the checkpoint");
    out << text();
    out.flush();
    if (!out) throw InputError(tmp + ": writing the checkpoint failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot replace the checkpoint (" + ec.message() + ")");
}

CheckpointReader CheckpointReader::load(const std::string& path) {
  std::ifstream in(path);
  if (!in || !std::filesystem::is_regular_file(path)) throw InputError(path + ": cannot read the checkpoint (not a readable file)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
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
