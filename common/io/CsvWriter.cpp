#include "common/io/CsvWriter.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace gei::io {

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header)
    : path_(path), out_(path) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  for (const auto& h : header) *this << h;
  endRow();
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header, int through_step) : path_(path) {
  std::string head;
  for (const auto& h : header) head += (head.empty() ? "" : ",") + h;
  std::vector<std::string> kept;
  {
    std::ifstream in(path);
    std::string line;
    if (in && std::getline(in, line)) {
      if (line != head) throw std::runtime_error(path + ": its header is not '" + head + "'; cannot resume it");
      while (std::getline(in, line)) {
        if (line.empty()) continue;
        char* end = nullptr;
        const long step = std::strtol(line.c_str(), &end, 10);
        if (end != line.c_str() && step <= through_step) kept.push_back(line);
      }
    }
  }
  out_.open(path, std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot write " + path);
  out_ << head << "\n";
  for (const auto& l : kept) out_ << l << "\n";
  out_.flush();
}

void CsvWriter::sep() {
  if (row_started_) out_ << ',';
  row_started_ = true;
}

CsvWriter& CsvWriter::operator<<(const std::string& v) {
  sep();
  if (v.find_first_of(",\"\n") != std::string::npos) {
    out_ << '"';
    for (char c : v) out_ << (c == '"' ? std::string("\"\"") : std::string(1, c));
    out_ << '"';
  } else {
    out_ << v;
  }
  return *this;
}

CsvWriter& CsvWriter::operator<<(double v) {
  sep();
  out_ << formatNumber(v);
  return *this;
}

CsvWriter& CsvWriter::operator<<(long long v) {
  sep();
  out_ << v;
  return *this;
}

void CsvWriter::endRow() {
  out_ << '\n';
  row_started_ = false;
}

std::string formatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  std::string s(buf);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

}  // namespace gei::io
