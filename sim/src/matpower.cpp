// MATPOWER case importer (matpower.hpp).
#include "nadir/sim/matpower.hpp"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "nadir/core/text_input.hpp"
#include "nadir/sim/case_io.hpp"
#include "nadir/sim/error.hpp"

namespace nadir::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class Tok { kIdent, kNumber, kString, kPunct, kNewline, kEnd };

struct Token {
  Tok kind;
  std::string text;
  int line;
  bool glued = false;  ///< a ',' with a digit right before and after it: "90,5"
};

/// Splits the file into tokens; `%` starts a comment to the end of the line (outside strings).
/// MATLAB's transpose quote never occurs in case files, so a quote always opens a string.
class Lexer {
 public:
  Lexer(std::string_view text, const std::string& path) : s_(text), path_(path) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    while (i_ < s_.size()) {
      const char ch = s_[i_];
      if (ch == '%') {
        while (i_ < s_.size() && s_[i_] != '\n') ++i_;
      } else if (ch == '\n') {
        out.push_back({Tok::kNewline, "\n", line_});
        ++line_;
        ++i_;
      } else if (ch == '.' && s_.substr(i_, 3) == "...") {
        // line continuation: skip to the next line without a newline token
        while (i_ < s_.size() && s_[i_] != '\n') ++i_;
        if (i_ < s_.size()) {
          ++line_;
          ++i_;
        }
      } else if (std::isspace(static_cast<unsigned char>(ch))) {
        ++i_;
      } else if (std::isalpha(static_cast<unsigned char>(ch)) || ch == '_') {
        const std::size_t b = i_;
        while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' ||
                                  (s_[i_] == '.' && i_ + 1 < s_.size() &&
                                   (std::isalpha(static_cast<unsigned char>(s_[i_ + 1])) || s_[i_ + 1] == '_'))))
          ++i_;
        out.push_back({Tok::kIdent, std::string(s_.substr(b, i_ - b)), line_});
      } else if (std::isdigit(static_cast<unsigned char>(ch)) || ch == '.' ||
                 ((ch == '-' || ch == '+') && i_ + 1 < s_.size() &&
                  (std::isdigit(static_cast<unsigned char>(s_[i_ + 1])) || s_[i_ + 1] == '.' ||
                   std::isalpha(static_cast<unsigned char>(s_[i_ + 1]))) &&
                  sign_starts_number())) {
        // A number, or a sign glued to the token after it: take the whole word, judge later.
        const std::size_t b = i_;
        ++i_;
        while (i_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[i_])) &&
               std::strchr(",;[]{}()%=", s_[i_]) == nullptr)
          ++i_;
        out.push_back({Tok::kNumber, std::string(s_.substr(b, i_ - b)), line_});
      } else if (ch == '\'' || ch == '"') {
        const std::size_t b = ++i_;
        while (i_ < s_.size() && s_[i_] != ch && s_[i_] != '\n') ++i_;
        if (i_ >= s_.size() || s_[i_] != ch)
          throw InputError(path_ + ":" + std::to_string(line_) + ": syntax error: string opened with " +
                           std::string(1, ch) + " is not closed on this line");
        out.push_back({Tok::kString, std::string(s_.substr(b, i_ - b)), line_});
        ++i_;
      } else if (ch != '\0' && std::strchr(",;[]{}()=", ch)) {  // strchr finds the terminator for '\0'
        const bool glued = ch == ',' && i_ > 0 && i_ + 1 < s_.size() &&
                           std::isdigit(static_cast<unsigned char>(s_[i_ - 1])) &&
                           std::isdigit(static_cast<unsigned char>(s_[i_ + 1]));
        out.push_back({Tok::kPunct, std::string(1, ch), line_, glued});
        ++i_;
      } else {
        const unsigned char u = static_cast<unsigned char>(ch);
        char shown[8];  // a control or non-ASCII byte is shown as \xNN, not written raw into the message
        if (u >= 0x20 && u < 0x7F) std::snprintf(shown, sizeof shown, "%c", ch);
        else std::snprintf(shown, sizeof shown, "\\x%02X", u);
        throw InputError(path_ + ":" + std::to_string(line_) + ": syntax error: unexpected character '" +
                         shown + "'");
      }
    }
    out.push_back({Tok::kEnd, "", line_});
    return out;
  }

 private:
  // In "[1 -2]" the minus starts the second entry; "a - 2" never occurs in case files.
  bool sign_starts_number() const {
    if (i_ == 0) return true;
    const char prev = s_[i_ - 1];
    return std::isspace(static_cast<unsigned char>(prev)) || std::strchr("[;,=(", prev) != nullptr;
  }

  std::string_view s_;
  const std::string& path_;
  std::size_t i_ = 0;
  int line_ = 1;
};

bool parse_number(const std::string& text, double& v) {
  std::string t = text;
  if (!t.empty() && t[0] == '+') t = t.substr(1);
  if (t == "Inf" || t == "inf") { v = std::numeric_limits<double>::infinity(); return true; }
  if (t == "-Inf" || t == "-inf") { v = -std::numeric_limits<double>::infinity(); return true; }
  if (t == "NaN" || t == "nan") { v = kNaN; return true; }
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (b != e && *b == '.') {
    // from_chars accepts ".5"; keep it explicit for readability
  }
  const auto [p, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && p == e;
}

class Parser {
 public:
  Parser(std::vector<Token> toks, const std::string& path) : t_(std::move(toks)), path_(path) {}

  MatpowerFile run() {
    MatpowerFile f;
    f.path = path_;
    skip_newlines();
    if (peek().kind == Tok::kIdent && peek().text == "function") {
      // "function mpc = caseN": skip the header line
      while (peek().kind != Tok::kNewline && peek().kind != Tok::kEnd) ++k_;
    }
    while (true) {
      skip_separators();
      if (peek().kind == Tok::kEnd) break;
      const Token& name = next();
      if (name.kind != Tok::kIdent) fail(name, "expected an assignment 'mpc.FIELD = …'");
      const Token& eq = next();
      if (!(eq.kind == Tok::kPunct && eq.text == "="))
        fail(eq, "expected '=' after '" + name.text + "'");
      const std::string& field = name.text;
      const Token& v = peek();
      if (v.kind == Tok::kPunct && v.text == "[") {
        MatpowerMatrix m = matrix(field);
        if (field == "mpc.bus") f.bus = std::move(m);
        else if (field == "mpc.gen") f.gen = std::move(m);
        else if (field == "mpc.branch") f.branch = std::move(m);
      } else if (v.kind == Tok::kPunct && v.text == "{") {
        cell(field);
      } else if (v.kind == Tok::kString) {
        ++k_;
        if (field == "mpc.version") f.version = v.text;
      } else if (v.kind == Tok::kNumber) {
        ++k_;
        double x = 0.0;
        if (!parse_number(v.text, x))
          fail(v, field + " = '" + v.text + "' is not a number");
        if (field == "mpc.baseMVA") {
          f.base_mva = x;
          f.base_mva_line = v.line;
        } else if (field == "mpc.version") {
          f.version = v.text;
        }
      } else {
        fail(v, "expected a number, a string, a matrix [..] or a cell array {..} after '" + field + " ='");
      }
      const Token& end = peek();
      if (!(end.kind == Tok::kNewline || end.kind == Tok::kEnd || (end.kind == Tok::kPunct && (end.text == ";" || end.text == ","))))
        fail(end, "expected ';' or the end of the line after the value of '" + field + "'");
    }
    return f;
  }

 private:
  [[noreturn]] void fail(const Token& t, const std::string& what) const {
    const std::string near = t.kind == Tok::kEnd ? "end of file"
                             : t.kind == Tok::kNewline ? "end of line"
                                                      : "'" + t.text + "'";
    throw InputError(path_ + ":" + std::to_string(t.line) + ": syntax error at " + near + ": " + what);
  }
  const Token& peek() const { return t_[k_]; }
  const Token& next() { return t_[k_ < t_.size() - 1 ? k_++ : k_]; }
  void skip_newlines() {
    while (peek().kind == Tok::kNewline) ++k_;
  }
  void skip_separators() {
    while (peek().kind == Tok::kNewline || (peek().kind == Tok::kPunct && (peek().text == ";" || peek().text == ",")))
      ++k_;
  }

  MatpowerMatrix matrix(const std::string& field) {
    MatpowerMatrix m;
    const Token& open = next();
    m.line = open.line;
    std::vector<double> row;
    int row_line = 0;
    std::string decimal_comma;            // "90,5" seen in the current row
    std::size_t commas = 0;               // ',' separators in the current row
    std::vector<std::string> row_commas;  // per row: its first "90,5", or ""
    std::vector<bool> row_mixed;          // per row: some columns apart by blanks, some by ','
    auto end_row = [&]() {
      if (!row.empty()) {
        row_mixed.push_back(commas > 0 && commas + 1 < row.size());
        m.rows.push_back(std::move(row));
        m.row_lines.push_back(row_line);
        row_commas.push_back(decimal_comma);
        row.clear();
      }
      decimal_comma.clear();
      commas = 0;
    };
    while (true) {
      const Token& t = next();
      if (t.kind == Tok::kEnd)
        throw InputError(path_ + ":" + std::to_string(open.line) + ": syntax error: the matrix of " +
                         field + " opened here is never closed (missing '];')");
      if (t.kind == Tok::kPunct && t.text == "]") {
        end_row();
        check_width(m, field, row_commas, row_mixed);
        return m;
      }
      if (t.kind == Tok::kNewline || (t.kind == Tok::kPunct && t.text == ";")) {
        end_row();
        continue;
      }
      if (t.kind == Tok::kPunct && t.text == ",") {
        ++commas;
        if (t.glued && decimal_comma.empty() && !row.empty() && peek().kind == Tok::kNumber)
          decimal_comma = number_text(row.back()) + "," + peek().text;
        continue;
      }
      if (t.kind == Tok::kNumber || t.kind == Tok::kIdent || t.kind == Tok::kString) {
        double x = 0.0;
        if (t.kind == Tok::kString || !parse_number(t.text, x)) {
          const std::string col = std::to_string(row.size() + 1);
          const std::string r = std::to_string(m.rows.size() + 1);
          throw InputError(path_ + ":" + std::to_string(t.line) + ": " + field + " row " + r +
                           ", column " + col + ": '" + t.text + "' is not a number; expected a numeric entry");
        }
        if (row.empty()) row_line = t.line;
        row.push_back(x);
        continue;
      }
      fail(t, "unexpected token inside the matrix of " + field);
    }
  }

  static std::string number_text(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    return buf;
  }

  // Every row of a MATLAB matrix has the same number of columns (MATLAB itself refuses anything
  // else). A row with one more column than the others is most often a decimal comma, "90,5", read
  // as two entries: every later column would be shifted, so the error names it.
  void check_width(const MatpowerMatrix& m, const std::string& field,
                   const std::vector<std::string>& row_commas, const std::vector<bool>& row_mixed) const {
    if (m.rows.empty()) return;
    std::map<std::size_t, std::size_t> count;  // width -> rows
    for (const auto& r : m.rows) ++count[r.size()];
    if (count.size() == 1) {
      check_uniform_width(m, field, row_commas, row_mixed);
      return;
    }
    std::size_t usual = 0, most = 0;
    for (const auto& [w, n] : count)
      if (n > most) {
        usual = w;
        most = n;
      }
    for (std::size_t r = 0; r < m.rows.size(); ++r) {
      if (m.rows[r].size() == usual) continue;
      std::string msg = path_ + ":" + std::to_string(m.row_lines[r]) + ": " + field + " row " +
                        std::to_string(r + 1) + " has " + std::to_string(m.rows[r].size()) +
                        " columns but " + std::to_string(most) + " of its " +
                        std::to_string(m.rows.size()) + " rows have " + std::to_string(usual) +
                        "; every row of a matrix needs the same number of columns";
      if (!row_commas[r].empty())
        msg += ". '" + row_commas[r] + "' looks like a decimal comma: MATPOWER files use '.' "
               "for decimals and ',' or spaces between columns";
      static const std::map<std::string, const char*> kColumns = {
          {"mpc.bus", "bus_i type Pd Qd Gs Bs area Vm Va baseKV zone Vmax Vmin"},
          {"mpc.gen", "bus Pg Qg Qmax Qmin Vg mBase status Pmax Pmin …"},
          {"mpc.branch", "fbus tbus r x b rateA rateB rateC ratio angle status angmin angmax"}};
      if (const auto it = kColumns.find(field); it != kColumns.end())
        msg += std::string(" (columns: ") + it->second + ")";
      throw InputError(msg);
    }
  }

  // Rows of one width can still be shifted: a decimal comma in the same column of every row
  // ("1,05" for Vm) widens them all alike. Refused, with the comma named as for a ragged row, when
  // both signs are there: the width is none of MATPOWER's (the base columns, then those a power
  // flow or an OPF appends), and a row separates its columns by blanks but has a number glued to
  // a comma ("1,2,3" written with commas throughout is a valid row).
  void check_uniform_width(const MatpowerMatrix& m, const std::string& field,
                           const std::vector<std::string>& row_commas, const std::vector<bool>& row_mixed) const {
    static const std::map<std::string, std::vector<std::size_t>> kWidths = {
        {"mpc.bus", {13, 17}}, {"mpc.gen", {10, 21, 25}}, {"mpc.branch", {11, 13, 17, 21}}};
    const auto it = kWidths.find(field);
    if (it == kWidths.end()) return;
    const std::size_t width = m.rows.front().size();
    for (std::size_t w : it->second)
      if (w == width) return;
    for (std::size_t r = 0; r < m.rows.size(); ++r) {
      if (row_commas[r].empty() || !row_mixed[r]) continue;
      std::string widths;
      for (std::size_t w : it->second) widths += (widths.empty() ? "" : ", ") + std::to_string(w);
      throw InputError(path_ + ":" + std::to_string(m.row_lines[r]) + ": " + field + " has " + std::to_string(width) +
                       " columns in every row, not one of MATPOWER's widths (" + widths + "), and '" +
                       row_commas[r] + "' in row " + std::to_string(r + 1) +
                       " looks like a decimal comma: MATPOWER files use '.' for decimals and ',' or "
                       "spaces between columns, so every later column would be shifted");
    }
  }

  void cell(const std::string& field) {
    const Token& open = next();
    int depth = 1;
    while (depth > 0) {
      const Token& t = next();
      if (t.kind == Tok::kEnd)
        throw InputError(path_ + ":" + std::to_string(open.line) + ": syntax error: the cell array of " +
                         field + " opened here is never closed (missing '};')");
      if (t.kind == Tok::kPunct && t.text == "{") ++depth;
      if (t.kind == Tok::kPunct && t.text == "}") --depth;
    }
  }

  std::vector<Token> t_;
  std::string path_;
  std::size_t k_ = 0;
};

std::string loc(const MatpowerFile& f, const MatpowerMatrix& m, std::size_t r) {
  return f.path + ":" + std::to_string(m.row_lines[r]);
}

void need_columns(const MatpowerFile& f, const MatpowerMatrix& m, const char* name, std::size_t cols,
                  const char* header) {
  for (std::size_t r = 0; r < m.rows.size(); ++r)
    if (m.rows[r].size() < cols)
      throw InputError(loc(f, m, r) + ": " + name + " row " + std::to_string(r + 1) + " has " +
                       std::to_string(m.rows[r].size()) + " columns; expected at least " +
                       std::to_string(cols) + " (" + header + ")");
}

int as_int(const MatpowerFile& f, const MatpowerMatrix& m, std::size_t r, std::size_t col,
           const char* table, const char* what) {
  const double v = m.rows[r][col];
  if (!std::isfinite(v) || std::floor(v) != v || std::abs(v) > 2e9) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    throw InputError(loc(f, m, r) + ": " + table + " row " + std::to_string(r + 1) + ", column " +
                     std::to_string(col + 1) + " (" + what + ") = " + buf + " is not an integer");
  }
  return static_cast<int>(v);
}

// MATPOWER reads a status > 0 as in service and ≤ 0 as out of service; NaN is neither, and
// must not silently take a generator or branch out of the case.
void need_status(const MatpowerFile& f, const MatpowerMatrix& m, std::size_t r, std::size_t col,
                 const char* table) {
  const double v = m.rows[r][col];
  if (std::isfinite(v)) return;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  throw InputError(loc(f, m, r) + ": " + table + " row " + std::to_string(r + 1) + ", column " +
                   std::to_string(col + 1) + " (status) = " + buf +
                   " is not a status; expected 1 (in service) or 0 (out of service)");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read MATPOWER case '" + path + "': " + std::strerror(errno));
  return core::read_text_input(in, path);
}

}  // namespace

MatpowerFile parse_matpower(std::string_view text, const std::string& path) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte-order mark
  MatpowerFile f = Parser(Lexer(text, path).run(), path).run();
  if (f.version.empty())
    throw InputError(path + ": no mpc.version; expected a MATPOWER case file of format version 2 "
                            "(mpc.version = '2')");
  if (f.version != "2")
    throw InputError(path + ": MATPOWER format version '" + f.version +
                     "' is not supported; expected version 2 (convert with MATPOWER's loadcase/savecase)");
  if (f.base_mva_line == 0) throw InputError(path + ": no mpc.baseMVA; expected e.g. mpc.baseMVA = 100;");
  if (!(f.base_mva > 0.0))
    throw InputError(path + ":" + std::to_string(f.base_mva_line) + ": mpc.baseMVA must be > 0");
  if (f.bus.line == 0) throw InputError(path + ": no mpc.bus matrix");
  if (f.gen.line == 0) throw InputError(path + ": no mpc.gen matrix");
  if (f.branch.line == 0) throw InputError(path + ": no mpc.branch matrix");
  return f;
}

Case matpower_to_case(const MatpowerFile& f, const std::string& sidecar_path) {
  need_columns(f, f.bus, "mpc.bus", 9, "bus_i type Pd Qd Gs Bs area Vm Va");
  need_columns(f, f.gen, "mpc.gen", 8, "bus Pg Qg Qmax Qmin Vg mBase status");
  need_columns(f, f.branch, "mpc.branch", 11, "fbus tbus r x b rateA rateB rateC ratio angle status");

  Case c;
  c.source = f.path;
  c.name = f.path.substr(f.path.find_last_of('/') == std::string::npos ? 0 : f.path.find_last_of('/') + 1);
  if (const auto dot = c.name.rfind('.'); dot != std::string::npos) c.name = c.name.substr(0, dot);
  c.description = "imported from MATPOWER file " + f.path;
  c.kind = CaseKind::kNetwork;
  c.base_mva = f.base_mva;
  c.f_s = kNaN;             // "not given": filled from the sidecar or the defaults
  c.f_nominal = kNaN;       // a MATPOWER file does not state its nominal frequency
  c.recommended_dt = kNaN;

  std::map<int, int> bus_line;    // bus id → file line
  std::set<int> isolated;
  std::vector<int> dropped_isolated;
  for (std::size_t r = 0; r < f.bus.rows.size(); ++r) {
    const auto& row = f.bus.rows[r];
    Bus b;
    b.origin = loc(f, f.bus, r);
    b.id = as_int(f, f.bus, r, 0, "mpc.bus", "bus_i");
    const int type = as_int(f, f.bus, r, 1, "mpc.bus", "type");
    if (type < 1 || type > 4)
      throw InputError(b.origin + ": mpc.bus row " + std::to_string(r + 1) + ": bus type " +
                       std::to_string(type) + " is not 1 (PQ), 2 (PV), 3 (reference) or 4 (isolated)");
    if (bus_line.count(b.id))
      throw InputError(b.origin + ": bus " + std::to_string(b.id) + " appears twice (first at line " +
                       std::to_string(bus_line[b.id]) + "); bus numbers must be unique");
    bus_line[b.id] = f.bus.row_lines[r];
    if (type == 4) {
      isolated.insert(b.id);
      dropped_isolated.push_back(b.id);
      continue;
    }
    b.type = static_cast<BusType>(type);
    b.Pd = row[2];
    b.Qd = row[3];
    b.Gs = row[4];
    b.Bs = row[5];
    b.Vm = row[7];
    b.Va = row[8];
    b.D_L = kNaN;
    c.buses.push_back(std::move(b));
  }

  std::vector<int> dropped_gens;
  for (std::size_t r = 0; r < f.gen.rows.size(); ++r) {
    const auto& row = f.gen.rows[r];
    Generator g;
    g.origin = loc(f, f.gen, r);
    g.bus = as_int(f, f.gen, r, 0, "mpc.gen", "bus");
    need_status(f, f.gen, r, 7, "mpc.gen");
    if (!(row[7] > 0.0)) {
      dropped_gens.push_back(f.gen.row_lines[r]);
      continue;
    }
    if (!bus_line.count(g.bus))
      throw InputError(g.origin + ": mpc.gen row " + std::to_string(r + 1) + ": bus " +
                       std::to_string(g.bus) + " does not exist in mpc.bus");
    if (isolated.count(g.bus))
      throw InputError(g.origin + ": mpc.gen row " + std::to_string(r + 1) +
                       ": in-service generator at isolated bus " + std::to_string(g.bus) +
                       " (type 4); take it out of service or change the bus type");
    g.Pg = row[1];
    g.Qg = row[2];
    g.Vg = row[5];
    g.mbase = row[6];
    g.H = g.D_G = g.T = g.R = kNaN;
    c.generators.push_back(std::move(g));
  }

  std::vector<int> dropped_branches;
  for (std::size_t r = 0; r < f.branch.rows.size(); ++r) {
    const auto& row = f.branch.rows[r];
    Line l;
    l.origin = loc(f, f.branch, r);
    l.from = as_int(f, f.branch, r, 0, "mpc.branch", "fbus");
    l.to = as_int(f, f.branch, r, 1, "mpc.branch", "tbus");
    need_status(f, f.branch, r, 10, "mpc.branch");
    if (!(row[10] > 0.0)) {
      dropped_branches.push_back(f.branch.row_lines[r]);
      continue;
    }
    for (const int end : {l.from, l.to}) {
      if (!bus_line.count(end))
        throw InputError(l.origin + ": mpc.branch row " + std::to_string(r + 1) + " (" +
                         std::to_string(l.from) + " -> " + std::to_string(l.to) + "): bus " +
                         std::to_string(end) + " does not exist in mpc.bus");
      if (isolated.count(end))
        throw InputError(l.origin + ": mpc.branch row " + std::to_string(r + 1) +
                         ": in-service branch to isolated bus " + std::to_string(end) + " (type 4)");
    }
    l.r = row[2];
    l.x = row[3];
    if (l.x == 0.0)
      throw InputError(l.origin + ": mpc.branch row " + std::to_string(r + 1) + " (" +
                       std::to_string(l.from) + " -> " + std::to_string(l.to) +
                       "): zero reactance x = 0; expected x != 0 (the lossless model needs the "
                       "susceptance x/(r^2+x^2))");
    l.b = row[4];
    l.tap = row[8] == 0.0 ? 1.0 : row[8];  // MATPOWER: ratio 0 means a line, not a transformer
    l.shift = row[9];
    c.lines.push_back(std::move(l));
  }

  auto lines_list = [](const std::vector<int>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size() && i < 10; ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    if (v.size() > 10) s += ", …";
    return s;
  };
  if (!dropped_isolated.empty())
    c.warnings.push_back(f.path + ": dropped " + std::to_string(dropped_isolated.size()) +
                         " isolated bus(es) (type 4): " + lines_list(dropped_isolated));
  if (!dropped_gens.empty())
    c.warnings.push_back(f.path + ": dropped " + std::to_string(dropped_gens.size()) +
                         " out-of-service generator(s) (lines " + lines_list(dropped_gens) + ")");
  if (!dropped_branches.empty())
    c.warnings.push_back(f.path + ": dropped " + std::to_string(dropped_branches.size()) +
                         " out-of-service branch(es) (lines " + lines_list(dropped_branches) + ")");

  DynamicData d;
  if (!sidecar_path.empty()) d = read_sidecar(sidecar_path);
  apply_dynamic_data(c, d, true);
  return c;
}

Case import_matpower(const std::string& path, const std::string& sidecar_path) {
  return matpower_to_case(parse_matpower(read_text(path), path), sidecar_path);
}

}  // namespace nadir::sim
