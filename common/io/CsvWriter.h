#pragma once
// A CSV file written row by row and flushed after each batch, so that a crash loses
// nothing already recorded. Numbers are printed with a fixed, locale-free format so that
// two identical runs give byte-identical files.
#include <fstream>
#include <string>
#include <vector>

namespace gei::io {

class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  // Appends to a file a resumed run wrote before: its rows of steps after `through_step`
  // (first column) are dropped first, so that the steps done again are not there twice.
  // Throws std::runtime_error when the file's header is not `header`.
  CsvWriter(const std::string& path, const std::vector<std::string>& header, int through_step);
  CsvWriter& operator<<(const std::string& v);
  CsvWriter& operator<<(const char* v) { return *this << std::string(v); }
  CsvWriter& operator<<(double v);
  CsvWriter& operator<<(long long v);
  CsvWriter& operator<<(int v) { return *this << static_cast<long long>(v); }
  CsvWriter& operator<<(bool v) { return *this << static_cast<long long>(v ? 1 : 0); }
  void endRow();
  void flush() { out_.flush(); }
  const std::string& path() const { return path_; }

 private:
  void sep();
  std::string path_;
  std::ofstream out_;
  bool row_started_ = false;
};

// Fixed-format number for CSV/JSON: up to 6 decimals, trailing zeros trimmed.
std::string formatNumber(double v);

}  // namespace gei::io
