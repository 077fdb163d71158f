#pragma once
// A process's state between steps, in a file it alone reads back after a restart.
// One "key<TAB>kind<TAB>value" line per entry; numbers are written as hexadecimal floats
// so that a restored double is bit for bit the one saved (a restart must change nothing).
// A save goes to a temporary file renamed over the old one: a crash mid-save leaves the
// previous checkpoint whole.
#include <map>
#include <string>
#include <vector>

namespace gei::io {

class CheckpointWriter {
 public:
  void put(const std::string& key, double v);
  void put(const std::string& key, long long v);
  void put(const std::string& key, int v) { put(key, static_cast<long long>(v)); }
  void put(const std::string& key, bool v) { put(key, static_cast<long long>(v ? 1 : 0)); }
  // Text without tabs or line breaks (names, statuses); throws std::invalid_argument otherwise.
  void put(const std::string& key, const std::string& v);
  void put(const std::string& key, const std::vector<double>& v);
  // Throws gei::InputError naming the file when it cannot be written.
  void save(const std::string& path) const;
  // The lines as save() writes them (for an in-memory copy).
  std::string text() const;

 private:
  void add(const std::string& key, const char* kind, const std::string& value);
  std::map<std::string, std::string> lines_;  // key -> "kind\tvalue"
};

class CheckpointReader {
 public:
  // Throws gei::InputError naming the file and line when it is missing or malformed.
  static CheckpointReader load(const std::string& path);
  static CheckpointReader parse(const std::string& text, const std::string& origin);

  bool has(const std::string& key) const { return entries_.count(key) > 0; }
  // Each throws gei::InputError naming the origin and the key when it is absent or of another kind.
  double number(const std::string& key) const;
  long long integer(const std::string& key) const;
  bool flag(const std::string& key) const { return integer(key) != 0; }
  std::string text(const std::string& key) const;
  std::vector<double> numbers(const std::string& key) const;
  const std::string& origin() const { return origin_; }

 private:
  struct Entry {
    std::string kind, value;
  };
  const Entry& entry(const std::string& key, const char* kind) const;
  std::string origin_;
  std::map<std::string, Entry> entries_;
};

}  // namespace gei::io
