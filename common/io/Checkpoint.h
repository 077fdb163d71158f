#pragma once
// A process's state between steps, in a file it alone reads back after a restart.
// One "key<TAB>kind<TAB>value" line per entry; numbers are written as hexadecimal floats
// so that a restored double is bit for bit the one saved (a restart must change nothing).
// The file starts with a header, "gei-checkpoint <bytes> <FNV-1a 64 of them>", so that a
// torn or altered record is told apart from a whole one, and bytes after the record (the
// tail of a longer earlier one) are ignored. A crash mid-save leaves a whole checkpoint:
// a record that fits one page is written in place, in one write at offset 0, which a
// killed process makes entirely or not at all (Linux checks for a fatal signal only between
// pages); a longer one goes to a temporary file renamed over the old one. The in-place
// write is what keeps a house's checkpoint cheap: creating and renaming a file each step
// made ext4 start the data's write-back in the house's own thread (auto_da_alloc), 40 % of
// the operation phase at 340 houses (docs/multinode.md).
#include <cstddef>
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
  // The lines as save() writes them after the header (for an in-memory copy).
  std::string text() const;
  // A record of up to this many bytes, header included, is written in place.
  static constexpr size_t kInPlaceBytes = 4096;

 private:
  void add(const std::string& key, const char* kind, const std::string& value);
  std::map<std::string, std::string> lines_;  // key -> "kind\tvalue"
};

class CheckpointReader {
 public:
  // Throws gei::InputError naming the file and line when it is missing or malformed, and
  // the file when its header is missing or its record torn or altered.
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
