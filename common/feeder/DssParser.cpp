#include "common/feeder/DssParser.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "common/core/Error.h"

namespace gei::feeder {
namespace {

struct RawProp {
  std::string key;  // lower case
  std::string value;
  SourceLocation where;
};

struct RawElement {
  std::string cls;   // lower case class
  std::string name;  // lower case
  std::vector<RawProp> props;
  SourceLocation where;
};

[[noreturn]] void fail(const SourceLocation& w, const std::string& msg) {
  throw InputError(locate(w.file, w.line, msg));
}

const std::set<std::string>& knownClasses() {
  static const std::set<std::string> k = {"vsource", "linecode", "line", "load",
                                          "capacitor", "transformer", "regcontrol"};
  return k;
}

std::string stripComment(const std::string& s) {
  int depth = 0;
  char quote = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    else if (c == '[' || c == '(' || c == '{') ++depth;
    else if (c == ']' || c == ')' || c == '}') --depth;
    else if (depth == 0 && c == '!') return s.substr(0, i);
    else if (depth == 0 && c == '/' && i + 1 < s.size() && s[i + 1] == '/') return s.substr(0, i);
  }
  return s;
}

// Splits a command line into words; brackets and quotes group, '=' is its own word.
std::vector<std::string> tokenize(const std::string& s, const SourceLocation& w) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  char quote = 0;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (char c : s) {
    if (quote) {
      cur += c;
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
      cur += c;
    } else if (c == '[' || c == '(' || c == '{') {
      ++depth;
      cur += c;
    } else if (c == ']' || c == ')' || c == '}') {
      --depth;
      cur += c;
    } else if (depth == 0 && (c == ' ' || c == '\t' || c == ',' || c == '\r')) {
      flush();
    } else if (depth == 0 && c == '=') {
      flush();
      out.push_back("=");
    } else {
      cur += c;
    }
  }
  if (quote || depth != 0) fail(w, "unbalanced quote or bracket");
  flush();
  return out;
}

struct Pair {
  std::string key;  // empty for a positional word
  std::string value;
};

std::vector<Pair> pairsOf(const std::vector<std::string>& tok, size_t from, const SourceLocation& w) {
  std::vector<Pair> out;
  for (size_t i = from; i < tok.size(); ++i) {
    if (tok[i] == "=") fail(w, "'=' without a property name");
    if (i + 1 < tok.size() && tok[i + 1] == "=") {
      if (i + 2 >= tok.size()) fail(w, "property '" + tok[i] + "' has no value");
      out.push_back({toLower(tok[i]), tok[i + 2]});
      i += 2;
    } else {
      out.push_back({"", tok[i]});
    }
  }
  return out;
}

std::string unwrap(std::string v) {
  auto trim = [](std::string& s) {
    size_t a = s.find_first_not_of(" \t");
    size_t b = s.find_last_not_of(" \t");
    s = a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  trim(v);
  if (v.size() >= 2) {
    char f = v.front(), b = v.back();
    if ((f == '[' && b == ']') || (f == '(' && b == ')') || (f == '{' && b == '}') ||
        (f == '"' && b == '"') || (f == '\'' && b == '\'')) {
      v = v.substr(1, v.size() - 2);
      trim(v);
    }
  }
  return v;
}

std::vector<std::string> splitWords(const std::string& v) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : v) {
    if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::string describe(const SourceLocation& w) { return locate(w.file, w.line, ""); }

double number(const RawProp& p) { return evalDssNumber(p.value, describe(p.where) + "property '" + p.key + "'"); }

int integer(const RawProp& p) {
  double d = number(p);
  if (std::abs(d - std::round(d)) > 1e-9) fail(p.where, "property '" + p.key + "' expects an integer, got '" + p.value + "'");
  return static_cast<int>(std::lround(d));
}

bool boolean(const RawProp& p) {
  std::string v = toLower(unwrap(p.value));
  if (v == "yes" || v == "y" || v == "true" || v == "t") return true;
  if (v == "no" || v == "n" || v == "false" || v == "f") return false;
  fail(p.where, "property '" + p.key + "' expects yes or no, got '" + p.value + "'");
}

Connection connection(const RawProp& p, const std::string& v0) {
  std::string v = toLower(unwrap(v0));
  if (v == "wye" || v == "y" || v == "ln") return Connection::Wye;
  if (v == "delta" || v == "d" || v == "ll") return Connection::Delta;
  fail(p.where, "property '" + p.key + "' expects wye or delta, got '" + v0 + "'");
}

LengthUnit lengthUnit(const RawProp& p) {
  std::string v = toLower(unwrap(p.value));
  if (v == "none") return LengthUnit::None;
  if (v == "ft") return LengthUnit::Ft;
  if (v == "kft") return LengthUnit::Kft;
  if (v == "mi") return LengthUnit::Mi;
  if (v == "km") return LengthUnit::Km;
  if (v == "m") return LengthUnit::M;
  fail(p.where, "property 'units' expects none, ft, kft, mi, km or m, got '" + p.value + "'");
}

std::vector<std::string> array(const RawProp& p) { return splitWords(unwrap(p.value)); }

std::vector<double> numbers(const RawProp& p) {
  std::vector<double> out;
  for (const auto& w : array(p)) out.push_back(evalDssNumber(w, describe(p.where) + "property '" + p.key + "'"));
  return out;
}

// Lower-triangular (or full) matrix "a | b c | d e f".
PhaseMatrix matrix(const RawProp& p, int n) {
  std::string body = unwrap(p.value);
  std::vector<std::vector<double>> rows;
  std::stringstream ss(body);
  std::string row;
  while (std::getline(ss, row, '|')) {
    std::vector<double> r;
    for (const auto& w : splitWords(row)) r.push_back(evalDssNumber(w, describe(p.where) + "property '" + p.key + "'"));
    rows.push_back(r);
  }
  if (static_cast<int>(rows.size()) != n)
    fail(p.where, "property '" + p.key + "' expects " + std::to_string(n) + " rows for " + std::to_string(n) +
                      " phases, got " + std::to_string(rows.size()));
  PhaseMatrix m(n);
  for (int i = 0; i < n; ++i) {
    const auto& r = rows[static_cast<size_t>(i)];
    if (static_cast<int>(r.size()) == i + 1) {
      for (int j = 0; j <= i; ++j) m(i, j) = m(j, i) = r[static_cast<size_t>(j)];
    } else if (static_cast<int>(r.size()) == n) {
      for (int j = 0; j < n; ++j) m(i, j) = r[static_cast<size_t>(j)];
    } else {
      fail(p.where, "property '" + p.key + "' row " + std::to_string(i + 1) + " has " + std::to_string(r.size()) +
                        " values (expected " + std::to_string(i + 1) + " or " + std::to_string(n) + ")");
    }
  }
  return m;
}

struct BusSpec {
  std::string bus;
  std::vector<int> nodes;  // as written, 0 = ground
};

BusSpec busSpec(const RawProp& p, const std::string& v0) {
  std::string v = unwrap(v0);
  BusSpec s;
  size_t dot = v.find('.');
  s.bus = toLower(v.substr(0, dot));
  if (s.bus.empty()) fail(p.where, "property '" + p.key + "' has an empty bus name");
  while (dot != std::string::npos) {
    size_t next = v.find('.', dot + 1);
    std::string n = v.substr(dot + 1, next == std::string::npos ? std::string::npos : next - dot - 1);
    if (n.size() != 1 || n[0] < '0' || n[0] > '3')
      fail(p.where, "bus '" + v + "': node '" + n + "' is not 0, 1, 2 or 3");
    s.nodes.push_back(n[0] - '0');
    dot = next;
  }
  return s;
}

// Nodes for `nphases` conductors: explicit nodes (trailing grounds dropped) or 1..n.
std::vector<int> conductors(const BusSpec& s, int nphases, const SourceLocation& w, const std::string& what) {
  std::vector<int> nodes = s.nodes;
  while (static_cast<int>(nodes.size()) > nphases && !nodes.empty() && nodes.back() == 0) nodes.pop_back();
  if (nodes.empty()) {
    for (int k = 1; k <= nphases; ++k) nodes.push_back(k);
  }
  if (static_cast<int>(nodes.size()) != nphases)
    fail(w, what + ": bus '" + s.bus + "' lists " + std::to_string(nodes.size()) + " nodes for " +
                std::to_string(nphases) + " phases");
  for (int n : nodes)
    if (n == 0) fail(w, what + ": bus '" + s.bus + "' connects a phase conductor to ground (node 0)");
  return nodes;
}

void symmetric(PhaseMatrix& m, int n, double self, double mutual) {
  m = PhaseMatrix(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m(i, j) = (i == j) ? self : mutual;
}

class Parser {
 public:
  void run(const std::string& text, const std::string& file, const std::filesystem::path& dir) {
    std::stringstream ss(text);
    std::string raw;
    int line_no = 0;
    while (std::getline(ss, raw)) {
      ++line_no;
      SourceLocation w{file, line_no};
      std::string s = stripComment(raw);
      auto tok = tokenize(s, w);
      if (tok.empty()) continue;
      command(tok, w, dir);
    }
  }

  void runFile(const std::filesystem::path& path, const SourceLocation* from) {
    std::ifstream in(path);
    if (!in) {
      std::string msg = "cannot open OpenDSS file '" + path.string() + "'";
      if (from) fail(*from, msg);
      throw InputError(msg);
    }
    if (++depth_ > 20) throw InputError("Redirect nesting deeper than 20 at '" + path.string() + "'");
    std::stringstream buf;
    buf << in.rdbuf();
    run(buf.str(), path.string(), path.parent_path());
    --depth_;
  }

  FeederModel finish();

 private:
  void command(const std::vector<std::string>& tok, const SourceLocation& w, const std::filesystem::path& dir) {
    std::string cmd = toLower(tok[0]);
    if (cmd == "clear") {
      *this = Parser{};
      return;
    }
    if (cmd == "~" || cmd == "more") {
      if (active_ < 0) fail(w, "'~' continues no element");
      addProps(elements_[static_cast<size_t>(active_)], pairsOf(tok, 1, w), w);
      return;
    }
    if (cmd == "new" || cmd == "edit") {
      auto pairs = pairsOf(tok, 1, w);
      if (pairs.empty()) fail(w, "'" + tok[0] + "' needs an element name");
      std::string full = pairs[0].key.empty() ? pairs[0].value
                         : (pairs[0].key == "object" ? pairs[0].value : std::string());
      if (full.empty()) fail(w, "'" + tok[0] + "': expected Class.name, got '" + pairs[0].key + "'");
      pairs.erase(pairs.begin());
      int idx = element(full, cmd == "new", w);
      active_ = idx;
      addProps(elements_[static_cast<size_t>(idx)], pairs, w);
      return;
    }
    if (cmd == "redirect" || cmd == "compile") {
      if (tok.size() != 2) fail(w, "'" + tok[0] + "' expects one file name");
      std::filesystem::path p = unwrap(tok[1]);
      if (p.is_relative()) p = dir / p;
      runFile(p, &w);
      return;
    }
    if (cmd == "buscoords") {
      if (tok.size() != 2) fail(w, "'Buscoords' expects one file name");
      std::filesystem::path p = unwrap(tok[1]);
      if (p.is_relative()) p = dir / p;
      readCoords(p, w);
      return;
    }
    if (cmd == "set") {
      for (const auto& pr : pairsOf(tok, 1, w)) {
        RawProp p{pr.key, pr.value, w};
        if (pr.key == "voltagebases") {
          voltage_bases_ = numbers(p);
        } else if (pr.key == "defaultbasefrequency") {
          base_freq_ = number(p);
        } else {
          fail(w, "unknown Set option '" + (pr.key.empty() ? pr.value : pr.key) + "'");
        }
      }
      return;
    }
    if (cmd == "calcvoltagebases" || cmd == "calcv") {
      if (tok.size() != 1) fail(w, "'" + tok[0] + "' takes no arguments");
      return;  // bases are always computed at the end
    }
    // Implicit edit: Class.name.property=value ...
    auto pairs = pairsOf(tok, 0, w);
    if (!pairs[0].key.empty()) {
      std::string k = pairs[0].key;
      size_t d1 = k.find('.');
      size_t d2 = d1 == std::string::npos ? d1 : k.find('.', d1 + 1);
      if (d2 != std::string::npos && knownClasses().count(k.substr(0, d1))) {
        int idx = element(k.substr(0, d2), false, w);
        active_ = idx;
        pairs[0].key = k.substr(d2 + 1);
        addProps(elements_[static_cast<size_t>(idx)], pairs, w);
        return;
      }
    }
    fail(w, "unknown command '" + tok[0] + "'");
  }

  int element(const std::string& full0, bool create, const SourceLocation& w) {
    std::string full = toLower(unwrap(full0));
    size_t dot = full.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == full.size())
      fail(w, "expected Class.name, got '" + full0 + "'");
    std::string cls = full.substr(0, dot), name = full.substr(dot + 1);
    if (cls == "circuit") {
      if (!create) fail(w, "'Edit Circuit' is not supported; edit Vsource.source");
      circuit_name_ = name;
      cls = "vsource";
      name = "source";
    }
    if (!knownClasses().count(cls)) fail(w, "unknown element class '" + full0.substr(0, dot) + "'");
    std::string key = cls + "." + name;
    auto it = index_.find(key);
    if (create) {
      if (it != index_.end() && cls != "vsource") fail(w, "element '" + key + "' is defined twice");
      if (it != index_.end()) {
        elements_[static_cast<size_t>(it->second)].props.clear();
        return it->second;
      }
      elements_.push_back({cls, name, {}, w});
      index_[key] = static_cast<int>(elements_.size() - 1);
      return static_cast<int>(elements_.size() - 1);
    }
    if (it == index_.end()) fail(w, "no element '" + key + "' to edit");
    return it->second;
  }

  void addProps(RawElement& e, const std::vector<Pair>& pairs, const SourceLocation& w) {
    for (const auto& p : pairs) {
      if (p.key.empty()) fail(w, "positional value '" + p.value + "' for " + e.cls + "." + e.name + " (use name=value)");
      if (p.key == "like") {
        std::string key = e.cls + "." + toLower(unwrap(p.value));
        auto it = index_.find(key);
        if (it == index_.end()) fail(w, "like='" + p.value + "': no element " + key);
        auto copy = elements_[static_cast<size_t>(it->second)].props;  // copy before appending to e
        e.props.insert(e.props.end(), copy.begin(), copy.end());
        continue;
      }
      e.props.push_back({p.key, p.value, w});
    }
  }

  void readCoords(const std::filesystem::path& p, const SourceLocation& w) {
    std::ifstream in(p);
    if (!in) fail(w, "cannot open bus coordinate file '" + p.string() + "'");
    std::string raw;
    int n = 0;
    while (std::getline(in, raw)) {
      ++n;
      SourceLocation at{p.string(), n};
      auto words = splitWords(stripComment(raw));
      if (words.empty()) continue;
      if (words.size() != 3) fail(at, "expected 'bus x y', got '" + raw + "'");
      coords_.push_back({toLower(words[0]), evalDssNumber(words[1], describe(at) + "x"),
                         evalDssNumber(words[2], describe(at) + "y"), at});
    }
  }

  struct Coord {
    std::string bus;
    double x, y;
    SourceLocation where;
  };

  std::vector<RawElement> elements_;
  std::map<std::string, int> index_;
  int active_ = -1;
  int depth_ = 0;
  std::string circuit_name_;
  std::vector<double> voltage_bases_;
  double base_freq_ = 60.0;
  std::vector<Coord> coords_;
};

// ---- interpretation -------------------------------------------------------

struct Builder {
  FeederModel m;
  std::map<std::string, std::set<int>> bus_nodes;  // from wires
  std::vector<std::string> bus_order;
  std::map<std::string, SourceLocation> bus_first;

  void touch(const std::string& bus, const std::vector<int>& nodes, const SourceLocation& w) {
    if (!bus_nodes.count(bus)) {
      bus_order.push_back(bus);
      bus_first[bus] = w;
    }
    auto& s = bus_nodes[bus];
    for (int n : nodes)
      if (n > 0) s.insert(n);
  }

  void requireBus(const std::string& what, const std::string& bus, const std::vector<int>& nodes,
                  const SourceLocation& w) {
    auto it = bus_nodes.find(bus);
    if (it == bus_nodes.end()) fail(w, what + ": bus '" + bus + "' does not exist (no line, transformer or source reaches it)");
    for (int n : nodes)
      if (n > 0 && !it->second.count(n))
        fail(w, what + ": bus '" + bus + "' has no phase " + std::to_string(n));
  }

  [[noreturn]] static void unknown(const RawElement& e, const RawProp& p) {
    fail(p.where, "unknown property '" + p.key + "' for " + e.cls + "." + e.name);
  }

  void source(const RawElement& e) {
    Source& s = m.source;
    s.where = e.where;
    BusSpec bs{"sourcebus", {}};
    for (const auto& p : e.props) {
      if (p.key == "bus1") bs = busSpec(p, p.value);
      else if (p.key == "basekv") s.kv_base_ll = number(p);
      else if (p.key == "pu") s.pu = number(p);
      else if (p.key == "angle") s.angle_deg = number(p);
      else if (p.key == "r1") s.r1 = number(p);
      else if (p.key == "x1") s.x1 = number(p);
      else if (p.key == "r0") s.r0 = number(p);
      else if (p.key == "x0") s.x0 = number(p);
      else if (p.key == "phases") {
        if (integer(p) != 3) fail(p.where, "only a 3-phase source is supported");
      } else if (p.key == "basefreq" || p.key == "frequency") {
        (void)number(p);
      } else unknown(e, p);
    }
    s.bus = bs.bus;
    touch(s.bus, conductors(bs, 3, e.where, "source"), e.where);
  }

  void linecode(const RawElement& e) {
    LineCode c;
    c.name = e.name;
    c.where = e.where;
    double r1 = 0.058, x1 = 0.1206, r0 = 0.1784, x0 = 0.4047, c1 = 3.4, c0 = 1.6;  // OpenDSS defaults
    bool sym = true;
    for (const auto& p : e.props) {
      if (p.key == "nphases") c.nphases = integer(p);
      else if (p.key == "units") c.units = lengthUnit(p);
      else if (p.key == "rmatrix") { c.r_ohm_per_unit = matrix(p, c.nphases); sym = false; }
      else if (p.key == "xmatrix") { c.x_ohm_per_unit = matrix(p, c.nphases); sym = false; }
      else if (p.key == "cmatrix") { c.c_nf_per_unit = matrix(p, c.nphases); sym = false; }
      else if (p.key == "r1") r1 = number(p);
      else if (p.key == "x1") x1 = number(p);
      else if (p.key == "r0") r0 = number(p);
      else if (p.key == "x0") x0 = number(p);
      else if (p.key == "c1") c1 = number(p);
      else if (p.key == "c0") c0 = number(p);
      else if (p.key == "normamps") c.norm_amps = number(p);
      else if (p.key == "emergamps" || p.key == "basefreq") (void)number(p);
      else unknown(e, p);
    }
    if (c.nphases < 1 || c.nphases > 3) fail(e.where, "linecode." + e.name + ": nphases must be 1, 2 or 3");
    int n = c.nphases;
    if (sym) {
      symmetric(c.r_ohm_per_unit, n, (2 * r1 + r0) / 3, (r0 - r1) / 3);
      symmetric(c.x_ohm_per_unit, n, (2 * x1 + x0) / 3, (x0 - x1) / 3);
      symmetric(c.c_nf_per_unit, n, (2 * c1 + c0) / 3, (c0 - c1) / 3);
    }
    if (c.r_ohm_per_unit.n != n) c.r_ohm_per_unit = PhaseMatrix(n);
    if (c.x_ohm_per_unit.n != n) c.x_ohm_per_unit = PhaseMatrix(n);
    if (c.c_nf_per_unit.n != n) c.c_nf_per_unit = PhaseMatrix(n);
    m.linecodes.push_back(c);
  }

  const LineCode* findCode(const std::string& name) const {
    for (const auto& c : m.linecodes)
      if (c.name == name) return &c;
    return nullptr;
  }

  void line(const RawElement& e) {
    Line l;
    l.name = e.name;
    l.where = e.where;
    int n = 3;
    BusSpec b1{"", {}}, b2{"", {}};
    SourceLocation b1w = e.where, b2w = e.where;
    LengthUnit code_units = LengthUnit::None;
    // Symmetrical-component state (OpenDSS defaults), used unless matrices or a code are given.
    double r1 = 0.058, x1 = 0.1206, r0 = 0.1784, x0 = 0.4047, c1 = 3.4, c0 = 1.6;
    bool sym = true;
    for (const auto& p : e.props) {
      if (p.key == "bus1") { b1 = busSpec(p, p.value); b1w = p.where; }
      else if (p.key == "bus2") { b2 = busSpec(p, p.value); b2w = p.where; }
      else if (p.key == "phases") n = integer(p);
      else if (p.key == "linecode") {
        const LineCode* c = findCode(toLower(unwrap(p.value)));
        if (!c) fail(p.where, "line." + e.name + ": unknown line code '" + p.value + "'");
        l.linecode = c->name;
        n = c->nphases;
        l.r_per_unit = c->r_ohm_per_unit;
        l.x_per_unit = c->x_ohm_per_unit;
        l.c_nf_per_unit = c->c_nf_per_unit;
        code_units = c->units;
        l.norm_amps = c->norm_amps;
        sym = false;
      } else if (p.key == "length") l.length = number(p);
      else if (p.key == "units") l.units = lengthUnit(p);
      else if (p.key == "switch") {
        l.is_switch = boolean(p);
        if (l.is_switch) {  // OpenDSS: a switch is a short, nearly ideal line
          r1 = 1; x1 = 1; r0 = 1; x0 = 1; c1 = 1.1; c0 = 1;
          l.length = 0.001;
          l.units = LengthUnit::None;
          l.linecode.clear();
          code_units = LengthUnit::None;
          sym = true;
        }
      } else if (p.key == "enabled") l.enabled = boolean(p);
      else if (p.key == "r1" || p.key == "x1" || p.key == "r0" || p.key == "x0" || p.key == "c1" || p.key == "c0") {
        double v = number(p);
        if (p.key == "r1") r1 = v;
        if (p.key == "x1") x1 = v;
        if (p.key == "r0") r0 = v;
        if (p.key == "x0") x0 = v;
        if (p.key == "c1") c1 = v;
        if (p.key == "c0") c0 = v;
        l.linecode.clear();
        code_units = LengthUnit::None;
        sym = true;
      } else if (p.key == "rmatrix") { l.r_per_unit = matrix(p, n); sym = false; l.linecode.clear(); }
      else if (p.key == "xmatrix") { l.x_per_unit = matrix(p, n); sym = false; l.linecode.clear(); }
      else if (p.key == "cmatrix") { l.c_nf_per_unit = matrix(p, n); sym = false; l.linecode.clear(); }
      else if (p.key == "normamps") l.norm_amps = number(p);
      else if (p.key == "emergamps" || p.key == "basefreq") (void)number(p);
      else unknown(e, p);
    }
    if (n < 1 || n > 3) fail(e.where, "line." + e.name + ": phases must be 1, 2 or 3");
    if (b1.bus.empty() || b2.bus.empty()) fail(e.where, "line." + e.name + " needs bus1 and bus2");
    if (sym) {
      symmetric(l.r_per_unit, n, (2 * r1 + r0) / 3, (r0 - r1) / 3);
      symmetric(l.x_per_unit, n, (2 * x1 + x0) / 3, (x0 - x1) / 3);
      symmetric(l.c_nf_per_unit, n, (2 * c1 + c0) / 3, (c0 - c1) / 3);
    }
    if (l.r_per_unit.n != n || l.x_per_unit.n != n || l.c_nf_per_unit.n != n)
      fail(e.where, "line." + e.name + ": impedance matrices do not have " + std::to_string(n) + " phases");
    l.bus1 = b1.bus;
    l.bus2 = b2.bus;
    l.phases1 = conductors(b1, n, b1w, "line." + e.name);
    l.phases2 = conductors(b2, n, b2w, "line." + e.name);
    // Length conversion: only when both the code and the line name a unit.
    double factor = l.length;
    if (code_units != LengthUnit::None && l.units != LengthUnit::None)
      factor = l.length * metersPer(l.units) / metersPer(code_units);
    if (l.linecode.empty() && l.units == LengthUnit::None) factor = l.length;
    const double w = 2 * std::numbers::pi * m.base_freq_hz;
    l.z_ohm = PhaseMatrix(n);
    l.y_shunt_s = PhaseMatrix(n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        l.z_ohm(i, j) = Complex(l.r_per_unit(i, j).real(), l.x_per_unit(i, j).real()) * factor;
        l.y_shunt_s(i, j) = Complex(0.0, w * l.c_nf_per_unit(i, j).real() * 1e-9 * factor);
      }
    // Keep units meaningful for export: a line without its own unit uses the code's.
    if (l.units == LengthUnit::None && !l.linecode.empty()) l.units = code_units;
    touch(l.bus1, l.phases1, b1w);
    touch(l.bus2, l.phases2, b2w);
    m.lines.push_back(l);
  }

  void transformer(const RawElement& e) {
    Transformer t;
    t.name = e.name;
    t.where = e.where;
    t.windings.resize(2);
    std::vector<BusSpec> specs(2);
    std::vector<SourceLocation> spec_at(2, e.where);
    int wdg = 0;
    for (auto& w : t.windings) w.kva = 1000, w.kv = 12.47, w.r_percent = 0.2;
    for (const auto& p : e.props) {
      auto perWinding = [&](auto&& set) {
        auto words = array(p);
        if (words.size() != 2) fail(p.where, "property '" + p.key + "' expects 2 values (two windings)");
        for (size_t k = 0; k < 2; ++k) set(k, words[k]);
      };
      auto num = [&](const std::string& v) { return evalDssNumber(v, describe(p.where) + "property '" + p.key + "'"); };
      if (p.key == "phases") t.phases = integer(p);
      else if (p.key == "windings") {
        if (integer(p) != 2) fail(p.where, "transformer." + e.name + ": only two windings are supported");
      } else if (p.key == "wdg") {
        wdg = integer(p) - 1;
        if (wdg < 0 || wdg > 1) fail(p.where, "transformer." + e.name + ": wdg must be 1 or 2");
      } else if (p.key == "bus") { specs[static_cast<size_t>(wdg)] = busSpec(p, p.value); spec_at[static_cast<size_t>(wdg)] = p.where; }
      else if (p.key == "conn") t.windings[static_cast<size_t>(wdg)].conn = connection(p, p.value);
      else if (p.key == "kv") t.windings[static_cast<size_t>(wdg)].kv = number(p);
      else if (p.key == "kva") t.windings[static_cast<size_t>(wdg)].kva = number(p);
      else if (p.key == "tap") t.windings[static_cast<size_t>(wdg)].tap_pu = number(p);
      else if (p.key == "%r") t.windings[static_cast<size_t>(wdg)].r_percent = number(p);
      else if (p.key == "buses") perWinding([&](size_t k, const std::string& v) { specs[k] = busSpec(p, v); spec_at[k] = p.where; });
      else if (p.key == "conns") perWinding([&](size_t k, const std::string& v) { t.windings[k].conn = connection(p, v); });
      else if (p.key == "kvs") perWinding([&](size_t k, const std::string& v) { t.windings[k].kv = num(v); });
      else if (p.key == "kvas") perWinding([&](size_t k, const std::string& v) { t.windings[k].kva = num(v); });
      else if (p.key == "taps") perWinding([&](size_t k, const std::string& v) { t.windings[k].tap_pu = num(v); });
      else if (p.key == "%rs") perWinding([&](size_t k, const std::string& v) { t.windings[k].r_percent = num(v); });
      else if (p.key == "xhl") t.xhl_percent = number(p);
      else if (p.key == "%loadloss") {
        double v = number(p);
        t.windings[0].r_percent = t.windings[1].r_percent = v / 2;
      } else if (p.key == "ppm") t.ppm = number(p);
      else if (p.key == "bank") t.bank = toLower(unwrap(p.value));
      else if (p.key == "enabled") t.enabled = boolean(p);
      else unknown(e, p);
    }
    if (t.phases != 1 && t.phases != 3) fail(e.where, "transformer." + e.name + ": phases must be 1 or 3");
    for (size_t k = 0; k < 2; ++k) {
      if (specs[k].bus.empty()) fail(e.where, "transformer." + e.name + ": winding " + std::to_string(k + 1) + " has no bus");
      auto& w = t.windings[k];
      w.bus = specs[k].bus;
      int nn = (t.phases == 1 && w.conn == Connection::Delta) ? 2 : t.phases;
      std::vector<int> nodes = specs[k].nodes;
      if (t.phases == 1 && w.conn == Connection::Delta && nodes.size() == 1) nodes.push_back(nodes[0] % 3 + 1);
      BusSpec s{w.bus, nodes};
      w.nodes = conductors(s, nn, spec_at[k], "transformer." + e.name);
      touch(w.bus, w.nodes, spec_at[k]);
    }
    m.transformers.push_back(t);
  }

  void load(const RawElement& e) {
    Load l;
    l.name = e.name;
    l.where = e.where;
    BusSpec b{"", {}};
    SourceLocation bw = e.where;
    double pf = 0.0;
    bool have_kvar = false, have_pf = false;
    l.kv = 12.47;
    l.kw = 10;
    for (const auto& p : e.props) {
      if (p.key == "bus1") { b = busSpec(p, p.value); bw = p.where; }
      else if (p.key == "phases") l.nphases = integer(p);
      else if (p.key == "conn") l.conn = connection(p, p.value);
      else if (p.key == "model") {
        l.model = integer(p);
        if (l.model != 1 && l.model != 2 && l.model != 5)
          fail(p.where, "load." + e.name + ": model " + p.value + " is not supported (1, 2 or 5)");
      } else if (p.key == "kv") l.kv = number(p);
      else if (p.key == "kw") l.kw = number(p);
      else if (p.key == "kvar") { l.kvar = number(p); have_kvar = true; have_pf = false; }
      else if (p.key == "pf") { pf = number(p); have_pf = true; have_kvar = false; }
      else if (p.key == "enabled") l.enabled = boolean(p);
      else unknown(e, p);
    }
    if (b.bus.empty()) fail(e.where, "load." + e.name + " needs bus1");
    if (have_pf) {
      if (pf == 0 || std::abs(pf) > 1) fail(e.where, "load." + e.name + ": pf must be in (-1, 1]");
      l.kvar = l.kw * std::tan(std::acos(std::abs(pf))) * (pf < 0 ? -1 : 1);
    } else if (!have_kvar) {
      l.kvar = l.kw * std::tan(std::acos(0.88));  // OpenDSS default pf
    }
    l.bus = b.bus;
    if (l.nphases < 1 || l.nphases > 3) fail(e.where, "load." + e.name + ": phases must be 1, 2 or 3");
    if (l.conn == Connection::Delta && l.nphases == 1) {
      auto nodes = b.nodes;
      if (nodes.size() == 1) nodes.push_back(nodes[0] % 3 + 1);
      l.nodes = conductors(BusSpec{b.bus, nodes}, 2, bw, "load." + e.name);
    } else if (l.conn == Connection::Delta && l.nphases == 2) {
      fail(e.where, "load." + e.name + ": 2-phase delta loads are not supported");
    } else {
      l.nodes = conductors(b, l.nphases, bw, "load." + e.name);
    }
    requireBus("load." + e.name, l.bus, l.nodes, bw);
    m.loads.push_back(l);
  }

  void capacitor(const RawElement& e) {
    Capacitor c;
    c.name = e.name;
    c.where = e.where;
    BusSpec b{"", {}};
    SourceLocation bw = e.where;
    c.kv = 12.47;
    c.kvar = 1200;
    for (const auto& p : e.props) {
      if (p.key == "bus1") { b = busSpec(p, p.value); bw = p.where; }
      else if (p.key == "bus2") {
        auto b2 = busSpec(p, p.value);
        bool ground = true;
        for (int n : b2.nodes) ground = ground && n == 0;
        if (!ground || b2.nodes.empty()) fail(p.where, "capacitor." + e.name + ": only grounded capacitors (bus2=<bus>.0) are supported");
      } else if (p.key == "phases") c.nphases = integer(p);
      else if (p.key == "kvar") c.kvar = number(p);
      else if (p.key == "kv") c.kv = number(p);
      else if (p.key == "conn") c.conn = connection(p, p.value);
      else if (p.key == "enabled") c.enabled = boolean(p);
      else unknown(e, p);
    }
    if (b.bus.empty()) fail(e.where, "capacitor." + e.name + " needs bus1");
    if (c.conn == Connection::Delta) fail(e.where, "capacitor." + e.name + ": delta capacitors are not supported");
    c.bus = b.bus;
    c.nodes = conductors(b, c.nphases, bw, "capacitor." + e.name);
    requireBus("capacitor." + e.name, c.bus, c.nodes, bw);
    m.capacitors.push_back(c);
  }

  void regcontrol(const RawElement& e) {
    RegControl r;
    r.name = e.name;
    r.where = e.where;
    SourceLocation tw = e.where;
    for (const auto& p : e.props) {
      if (p.key == "transformer") { r.transformer = toLower(unwrap(p.value)); tw = p.where; }
      else if (p.key == "winding") r.winding = integer(p);
      else if (p.key == "vreg") r.vreg = number(p);
      else if (p.key == "band") r.band = number(p);
      else if (p.key == "ptratio") r.ptratio = number(p);
      else if (p.key == "ctprim") r.ctprim = number(p);
      else if (p.key == "r") r.r = number(p);
      else if (p.key == "x") r.x = number(p);
      else if (p.key == "delay") r.delay_s = number(p);
      else if (p.key == "maxtapchange") r.max_tap_change = integer(p);
      else unknown(e, p);
    }
    if (m.transformerIndex(r.transformer) < 0)
      fail(tw, "regcontrol." + e.name + ": unknown transformer '" + r.transformer + "'");
    m.regcontrols.push_back(r);
  }
};

FeederModel Parser::finish() {
  Builder b;
  b.m.name = circuit_name_;
  b.m.base_freq_hz = base_freq_;
  b.m.voltage_bases_kv = voltage_bases_;
  bool have_source = false;
  for (const auto& e : elements_)
    if (e.cls == "vsource") { b.source(e); have_source = true; }
  if (!have_source) throw InputError("OpenDSS input defines no circuit (New Circuit.<name>)");
  for (const auto& e : elements_) if (e.cls == "linecode") b.linecode(e);
  for (const auto& e : elements_) if (e.cls == "line") b.line(e);
  for (const auto& e : elements_) if (e.cls == "transformer") b.transformer(e);
  b.m.reindex();
  for (const auto& e : elements_) if (e.cls == "load") b.load(e);
  for (const auto& e : elements_) if (e.cls == "capacitor") b.capacitor(e);
  for (const auto& e : elements_) if (e.cls == "regcontrol") b.regcontrol(e);
  for (const auto& name : b.bus_order) {
    Bus bus;
    bus.name = name;
    bus.phases.assign(b.bus_nodes[name].begin(), b.bus_nodes[name].end());
    b.m.buses.push_back(bus);
  }
  b.m.reindex();
  for (const auto& c : coords_) {
    int i = b.m.busIndex(c.bus);
    if (i < 0) fail(c.where, "coordinates for bus '" + c.bus + "', which the circuit does not have");
    auto& bus = b.m.buses[static_cast<size_t>(i)];
    bus.has_coords = true;
    bus.x = c.x;
    bus.y = c.y;
  }
  // Voltage bases: walk out from the source through lines (same kV) and
  // transformers (kV ratio), then snap to the nearest declared base.
  FeederModel& m = b.m;
  std::vector<double> kv(m.buses.size(), 0.0);
  std::vector<std::vector<std::pair<int, double>>> adj(m.buses.size());
  for (const auto& l : m.lines) {
    int i = m.busIndex(l.bus1), j = m.busIndex(l.bus2);
    adj[static_cast<size_t>(i)].push_back({j, 1.0});
    adj[static_cast<size_t>(j)].push_back({i, 1.0});
  }
  for (const auto& t : m.transformers) {
    int i = m.busIndex(t.windings[0].bus), j = m.busIndex(t.windings[1].bus);
    double r = t.windings[1].kv / t.windings[0].kv;
    adj[static_cast<size_t>(i)].push_back({j, r});
    adj[static_cast<size_t>(j)].push_back({i, 1.0 / r});
  }
  std::vector<int> stack{m.busIndex(m.source.bus)};
  kv[static_cast<size_t>(stack[0])] = m.source.kv_base_ll;
  while (!stack.empty()) {
    int i = stack.back();
    stack.pop_back();
    for (auto [j, r] : adj[static_cast<size_t>(i)])
      if (kv[static_cast<size_t>(j)] == 0.0) {
        kv[static_cast<size_t>(j)] = kv[static_cast<size_t>(i)] * r;
        stack.push_back(j);
      }
  }
  for (size_t i = 0; i < m.buses.size(); ++i) {
    double best = kv[i];
    double err = 1e300;
    for (double vb : m.voltage_bases_kv)
      if (kv[i] > 0 && std::abs(vb / kv[i] - 1) < err) { err = std::abs(vb / kv[i] - 1); best = vb; }
    if (err > 0.25) best = kv[i];
    m.buses[i].kv_base_ll = best;
  }
  return std::move(b.m);
}

}  // namespace

double evalDssNumber(const std::string& value, const std::string& where) {
  std::string v = value;
  bool paren = false;
  {
    std::string t = v;
    size_t a = t.find_first_not_of(" \t");
    if (a != std::string::npos && (t[a] == '(' || t[a] == '[' || t[a] == '{' || t[a] == '"' || t[a] == '\'')) paren = true;
  }
  v = unwrap(v);
  auto words = splitWords(v);
  auto parse = [&](const std::string& w, double& out) {
    try {
      size_t used = 0;
      out = std::stod(w, &used);
      return used == w.size();
    } catch (...) {
      return false;
    }
  };
  if (words.size() == 1) {
    double d;
    if (parse(words[0], d)) return d;
    throw InputError(where + " expects a number, got '" + value + "'");
  }
  if (!paren || words.empty()) throw InputError(where + " expects a number, got '" + value + "'");
  std::vector<double> st;
  for (const auto& w : words) {
    double d;
    if (parse(w, d)) { st.push_back(d); continue; }
    std::string op = toLower(w);
    if (op == "sqrt" || op == "sqr" || op == "inv") {
      if (st.empty()) throw InputError(where + ": RPN '" + value + "' has too few operands for '" + w + "'");
      double& x = st.back();
      x = op == "sqrt" ? std::sqrt(x) : op == "sqr" ? x * x : 1.0 / x;
      continue;
    }
    if (op != "+" && op != "-" && op != "*" && op != "/" && op != "^")
      throw InputError(where + ": RPN '" + value + "' has unknown word '" + w + "'");
    if (st.size() < 2) throw InputError(where + ": RPN '" + value + "' has too few operands for '" + w + "'");
    double b = st.back();
    st.pop_back();
    double& a = st.back();
    if (op == "+") a += b;
    else if (op == "-") a -= b;
    else if (op == "*") a *= b;
    else if (op == "/") a /= b;
    else a = std::pow(a, b);
  }
  if (st.size() != 1) throw InputError(where + ": RPN '" + value + "' leaves " + std::to_string(st.size()) + " values");
  return st[0];
}

FeederModel loadDss(const std::filesystem::path& file) {
  Parser p;
  p.runFile(file, nullptr);
  return p.finish();
}

FeederModel parseDss(const std::string& text, const std::string& file_name, const std::filesystem::path& dir) {
  Parser p;
  p.run(text, file_name, dir);
  return p.finish();
}

}  // namespace gei::feeder
