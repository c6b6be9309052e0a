// PSS/E RAW (+ DYR) → network case (psse.hpp). Units: the RAW format gives powers in MW/MVAr
// and impedances in per unit of the system base SBASE (transformers by their CW, CZ, CM codes),
// like the Case; the DYR gives machine data on each machine's base MBASE, converted here.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "nadir/core/text_input.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/psse.hpp"
#include "psse_text.hpp"

namespace nadir::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using cd = std::complex<double>;
using psse::num;

std::string list(const std::vector<std::string>& items, std::size_t max_shown = 12) {
  std::string s;
  for (std::size_t i = 0; i < items.size() && i < max_shown; ++i) s += (i ? ", " : "") + items[i];
  if (items.size() > max_shown) s += ", ... (" + std::to_string(items.size()) + " in all)";
  return s;
}

bool ends_with_ci(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i])
      return false;
  return true;
}

std::string read_text(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(std::string("cannot read ") + what + " '" + path + "': " + std::strerror(errno));
  return core::read_text_input(in, path);
}

class Converter {
 public:
  Converter(const PsseRaw& raw, const PsseDyr* dyr, const DynamicData* sidecar)
      : raw_(raw), dyr_(dyr), sidecar_(sidecar) {}

  Case run() {
    header();
    buses();
    loads();
    shunts();
    generators();
    branches();
    transformers();
    dynamics();
    reactive_limits();
    finish();
    return std::move(c_);
  }

 private:
  std::string at(int line) const { return raw_.path + ":" + std::to_string(line); }
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(at(line) + ": " + what);
  }
  void count(const std::string& record, int read, int used, const std::string& note) {
    if (read > 0) c_.imported.push_back(ImportCount{raw_.path, record, read, used, note});
  }
  /// Index into c_.buses of an existing, not isolated bus; InputError naming the record if not.
  int bus_index(int id, int line, const std::string& record) const {
    const auto it = index_.find(id);
    if (it == index_.end())
      fail(line, record + ": bus " + std::to_string(id) + " is not in the bus data");
    return it->second;
  }
  bool isolated(int id) const { return isolated_.count(id) > 0; }
  double baskv(int id) const { return baskv_.at(id); }

  void header() {
    c_.source = raw_.path;
    c_.name = raw_.path.substr(raw_.path.find_last_of('/') == std::string::npos
                                   ? 0
                                   : raw_.path.find_last_of('/') + 1);
    if (const auto dot = c_.name.rfind('.'); dot != std::string::npos && dot > 0)
      c_.name = c_.name.substr(0, dot);
    c_.description = "imported from PSS/E RAW file " + raw_.path + " (version " +
                     std::to_string(raw_.version) + ")" +
                     (raw_.title.empty() ? "" : ": " + raw_.title);
    c_.kind = CaseKind::kNetwork;
    c_.base_mva = raw_.sbase;
    c_.f_nominal = raw_.frequency;
    c_.f_s = raw_.frequency;  // physical scaling: ω_s = 2π·BASFRQ (docs/method.md §2)
    c_.recommended_dt = kNaN;
    if (!raw_.frequency_given)
      c_.warnings.push_back(raw_.path + ":1: no base frequency BASFRQ in the case identification; "
                            "PSS/E's default 60 Hz is used");
  }

  void buses() {
    std::map<int, int> first_line;
    int dropped = 0;
    std::vector<std::string> dropped_ids;
    for (const auto& b : raw_.buses) {
      if (const auto it = first_line.find(b.id); it != first_line.end())
        fail(b.line, "bus " + std::to_string(b.id) + " appears twice (first at line " +
                         std::to_string(it->second) + "); bus numbers must be unique");
      first_line[b.id] = b.line;
      baskv_[b.id] = b.baskv;
      max_id_ = std::max(max_id_, b.id);
      if (b.ide == 4) {
        isolated_.insert(b.id);
        ++dropped;
        dropped_ids.push_back(std::to_string(b.id));
        continue;
      }
      Bus x;
      x.origin = at(b.line);
      x.id = b.id;
      x.type = static_cast<BusType>(b.ide);
      x.Vm = b.vm;
      x.Va = b.va;
      x.D_L = kNaN;
      index_[b.id] = static_cast<int>(c_.buses.size());
      c_.buses.push_back(x);
    }
    for (const int id : isolated_) index_[id] = -1;
    if (dropped)
      c_.warnings.push_back(raw_.path + ": dropped " + std::to_string(dropped) +
                            " isolated bus(es) (type 4): " + list(dropped_ids));
    count("bus", static_cast<int>(raw_.buses.size()), static_cast<int>(c_.buses.size()),
          dropped ? std::to_string(dropped) + " isolated (type 4) left out" : "");
  }

  void loads() {
    int used = 0, off = 0, at_isolated = 0;
    std::vector<std::string> zip;
    double zip_mw = 0.0;
    for (const auto& l : raw_.loads) {
      const int k = bus_index(l.bus, l.line, "load");
      if (l.status == 0) {
        ++off;
        continue;
      }
      if (k < 0) {
        ++at_isolated;
        continue;
      }
      // Constant-current and constant-admittance parts, taken at the stored voltage VM: the
      // stored operating point is kept, their voltage dependence is lost (|V| is constant in
      // the model). PSS/E signs: IQ > 0 and YQ < 0 are inductive.
      Bus& b = c_.buses[static_cast<std::size_t>(k)];
      const double v = b.Vm;
      b.Pd += l.pl + l.ip * v + l.yp * v * v;
      b.Qd += l.ql + l.iq * v - l.yq * v * v;
      if (l.ip != 0.0 || l.iq != 0.0 || l.yp != 0.0 || l.yq != 0.0) {
        zip.push_back(std::to_string(l.bus));
        zip_mw += l.ip * v + l.yp * v * v;
      }
      ++used;
    }
    std::string note;
    if (off) note += std::to_string(off) + " out of service";
    if (at_isolated) note += (note.empty() ? "" : "; ") + std::to_string(at_isolated) + " at isolated buses";
    if (!zip.empty())
      note += (note.empty() ? "" : "; ") + std::to_string(zip.size()) +
              " with constant-current or constant-admittance parts, taken at the stored VM";
    count("load", static_cast<int>(raw_.loads.size()), used, note);
    if (!zip.empty())
      c_.warnings.push_back(raw_.path + ": loads at buses " + list(zip) +
                            " have constant-current (IP, IQ) or constant-admittance (YP, YQ) "
                            "parts; nadir takes them as constant power at the stored voltage VM (" +
                            num(zip_mw) + " MW in all): their voltage dependence is lost");
    if (at_isolated)
      c_.warnings.push_back(raw_.path + ": " + std::to_string(at_isolated) +
                            " in-service load(s) at isolated buses left out");
  }

  void shunts() {
    int used = 0, off = 0;
    for (const auto& s : raw_.fixed_shunts) {
      const int k = bus_index(s.bus, s.line, "fixed shunt");
      if (s.status == 0 || k < 0) {
        ++off;
        continue;
      }
      c_.buses[static_cast<std::size_t>(k)].Gs += s.gl;
      c_.buses[static_cast<std::size_t>(k)].Bs += s.bl;
      ++used;
    }
    count("fixed shunt", static_cast<int>(raw_.fixed_shunts.size()), used,
          off ? std::to_string(off) + " out of service or at isolated buses" : "");
    used = 0;
    off = 0;
    std::vector<std::string> controlled;
    for (const auto& s : raw_.switched_shunts) {
      const int k = bus_index(s.bus, s.line, "switched shunt");
      if (s.stat == 0 || k < 0) {
        ++off;
        continue;
      }
      c_.buses[static_cast<std::size_t>(k)].Bs += s.binit;
      if (s.modsw != 0) controlled.push_back(std::to_string(s.bus));
      ++used;
    }
    count("switched shunt", static_cast<int>(raw_.switched_shunts.size()), used,
          "fixed at their present susceptance BINIT; voltage control not modelled" +
              (off ? "; " + std::to_string(off) + " out of service" : std::string()));
    if (used)
      c_.warnings.push_back(
          raw_.path + ": " + std::to_string(used) +
          " switched shunt(s) modelled as fixed shunts at their present susceptance BINIT" +
          (controlled.empty() ? std::string()
                              : "; their voltage control (MODSW != 0, at buses " +
                                    list(controlled) + ") is not modelled"));
  }

  void generators() {
    int off = 0, at_load_bus = 0;
    std::vector<std::string> load_bus_ids, mbase_defaulted;
    for (std::size_t k = 0; k < raw_.generators.size(); ++k) {
      const auto& g = raw_.generators[k];
      const int b = bus_index(g.bus, g.line, "generator");
      const psse::MachineKey key{g.bus, psse::normalized(g.id)};
      if (const auto it = machine_.find(key); it != machine_.end())
        fail(g.line, "generator '" + key.second + "' at bus " + std::to_string(g.bus) +
                         " appears twice (first at line " +
                         std::to_string(raw_.generators[it->second].line) +
                         "); machine identifiers must be unique at a bus");
      machine_[key] = k;
      if (g.stat == 0) {
        ++off;
        continue;
      }
      if (b < 0)
        fail(g.line, "in-service generator at isolated bus " + std::to_string(g.bus) +
                         " (type 4); take it out of service (STAT = 0) or change the bus type");
      if (c_.buses[static_cast<std::size_t>(b)].type == BusType::kPQ) {
        ++at_load_bus;
        load_bus_ids.push_back(std::to_string(g.bus));
        continue;
      }
      if (!(g.mbase > 0.0))
        fail(g.line, "generator '" + key.second + "' at bus " + std::to_string(g.bus) +
                         ": MBASE = " + num(g.mbase) + " MVA is not positive");
      if (!g.mbase_given) mbase_defaulted.push_back(std::to_string(g.bus));
      in_service_.push_back(k);
    }
    if (at_load_bus)
      c_.warnings.push_back(raw_.path + ": in-service generator(s) at type-1 (load) buses " +
                            list(load_bus_ids) +
                            " left out: a PSS/E generator bus is type 2 or 3 (make the bus type "
                            "2 to keep the machine)");
    if (!mbase_defaulted.empty())
      c_.warnings.push_back(raw_.path + ": generators at buses " + list(mbase_defaulted) +
                            " have no MBASE; the system base " + num(raw_.sbase) +
                            " MVA is used as their machine base");
    gen_off_ = off;
    gen_at_load_bus_ = at_load_bus;
  }

  void branches() {
    int used = 0, off = 0;
    for (const auto& br : raw_.branches) {
      const std::string what = "branch " + std::to_string(br.i) + " -> " + std::to_string(br.j) +
                               " circuit '" + psse::normalized(br.ckt) + "'";
      const int i = bus_index(br.i, br.line, what), j = bus_index(br.j, br.line, what);
      if (br.st == 0) {
        ++off;
        continue;
      }
      if (i < 0 || j < 0)
        fail(br.line, "in-service " + what + " connects isolated bus " +
                          std::to_string(i < 0 ? br.i : br.j) + " (type 4)");
      if (br.i == br.j) fail(br.line, what + " connects bus " + std::to_string(br.i) + " to itself");
      if (br.x == 0.0)
        fail(br.line, what + ": zero reactance X = 0 (PSS/E treats it as a zero-impedance bus "
                             "tie); nadir needs X != 0: merge the two buses or give the tie a "
                             "small reactance");
      Line l;
      l.origin = at(br.line);
      l.from = br.i;
      l.to = br.j;
      l.r = br.r;
      l.x = br.x;
      l.b = br.b;
      c_.lines.push_back(l);
      // Line shunts at the ends are admittances to ground at the bus voltage: bus shunts.
      Bus& bi = c_.buses[static_cast<std::size_t>(i)];
      Bus& bj = c_.buses[static_cast<std::size_t>(j)];
      bi.Gs += br.gi * raw_.sbase;
      bi.Bs += br.bi * raw_.sbase;
      bj.Gs += br.gj * raw_.sbase;
      bj.Bs += br.bj * raw_.sbase;
      ++used;
    }
    count("branch", static_cast<int>(raw_.branches.size()), used,
          off ? std::to_string(off) + " out of service" : "");
  }

  // --- transformers -------------------------------------------------------------------------

  /// The turns ratio of winding k in per unit of its bus base voltage (CW code). PSS/E's
  /// default WINDVk is 1 (CW = 1, 3) or the bus base voltage (CW = 2).
  double ratio(const PsseRaw::Transformer& t, int k, int bus, const std::string& what) const {
    const auto& w = t.w[k];
    const std::string wk = "WINDV" + std::to_string(k + 1);
    if (w.windv_given && !(w.windv > 0.0))
      fail(t.line, what + ": " + wk + " = " + num(w.windv) + " is not positive");
    if (t.cw == 1) return w.windv_given ? w.windv : 1.0;
    if (t.cw == 2) return w.windv_given ? w.windv / need_kv(baskv(bus), t, bus, what) : 1.0;
    const double v = w.windv_given ? w.windv : 1.0;  // CW = 3: pu of NOMVk (0: the bus base)
    return w.nomv > 0.0 ? v * w.nomv / need_kv(baskv(bus), t, bus, what) : v;
  }
  double need_kv(double kv, const PsseRaw::Transformer& t, int bus, const std::string& what) const {
    if (!(kv > 0.0))
      fail(t.line, what + ": converting its winding data (CW = " + std::to_string(t.cw) +
                       ") needs the base voltage of bus " + std::to_string(bus) +
                       ", which is BASKV = " + num(kv) + " kV");
    return kv;
  }

  /// A winding pair's impedance in per unit of the system base (CZ code).
  cd pair_impedance(const PsseRaw::Transformer& t, double r, double x, double sbase_pair,
                    const char* pair, const std::string& what) const {
    const double sb = sbase_pair > 0.0 ? sbase_pair : raw_.sbase;
    if (t.cz == 1) return {r, x};
    if (t.cz == 2) return {r * raw_.sbase / sb, x * raw_.sbase / sb};
    // CZ = 3: R is the load loss in W at rated current, X the impedance magnitude, on sb.
    const double rp = r / 1e6 / sb;
    if (x < rp)
      fail(t.line, what + ": CZ = 3 gives |Z" + pair + "| = " + num(x) + " pu below its " +
                       "resistance " + num(rp) + " pu (load loss " + num(r) + " W on " + num(sb) +
                       " MVA)");
    return {rp * raw_.sbase / sb, std::sqrt(x * x - rp * rp) * raw_.sbase / sb};
  }

  /// Magnetizing admittance at the winding-1 bus, MW and MVAr at 1 pu voltage (CM code).
  void magnetizing(const PsseRaw::Transformer& t, int bus_k, const std::string& what) {
    double g = t.mag1, b = t.mag2;
    if (t.cm == 2 && (t.mag1 != 0.0 || t.mag2 != 0.0)) {
      // MAG1: no-load loss in W; MAG2: exciting current in pu on SBASE1-2 at NOMV1.
      const double sb = t.sbase12 > 0.0 ? t.sbase12 : raw_.sbase;
      const double gp = t.mag1 / 1e6 / sb;
      if (t.mag2 < gp)
        fail(t.line, what + ": CM = 2 gives an exciting admittance " + num(t.mag2) +
                         " pu below its conductance " + num(gp) + " pu");
      const double bp = -std::sqrt(t.mag2 * t.mag2 - gp * gp);
      double v2 = 1.0;
      if (t.w[0].nomv > 0.0) {
        const double kv = need_kv(baskv(t.i), t, t.i, what);
        v2 = (kv / t.w[0].nomv) * (kv / t.w[0].nomv);
      }
      g = gp * sb / raw_.sbase * v2;
      b = bp * sb / raw_.sbase * v2;
    }
    Bus& x = c_.buses[static_cast<std::size_t>(bus_k)];
    x.Gs += g * raw_.sbase;
    x.Bs += b * raw_.sbase;
  }

  void impedance_table_check(const PsseRaw::Transformer& t, int k, const std::string& what) const {
    const int tab = t.w[k].tab;
    if (tab == 0) return;
    for (const auto& table : raw_.impedance_tables)
      if (table.number == tab) {
        if (std::all_of(table.factors.begin(), table.factors.end(), [](double f) { return f == 1.0; }))
          return;  // every factor 1: no correction
        fail(t.line, what + ": winding " + std::to_string(k + 1) + " uses impedance correction "
                         "table " + std::to_string(tab) + " (line " + std::to_string(table.line) +
                         "), whose factors are not all 1; nadir does not apply impedance "
                         "correction: multiply the impedance by the factor at the present ratio "
                         "and set TAB" + std::to_string(k + 1) + " = 0");
      }
    fail(t.line, what + ": winding " + std::to_string(k + 1) + " refers to impedance correction "
                     "table " + std::to_string(tab) + ", which is not in the file");
  }

  void add_line(int from, int to, cd z, double tap, double shift, int line,
                const std::string& what) {
    if (z.imag() == 0.0)
      fail(line, what + ": zero reactance; nadir needs X != 0");
    Line l;
    l.origin = at(line);
    l.from = from;
    l.to = to;
    l.r = z.real();
    l.x = z.imag();
    l.tap = tap;
    l.shift = shift;
    c_.lines.push_back(l);
  }

  void transformers() {
    int used2 = 0, read2 = 0, off2 = 0, used3 = 0, read3 = 0, off3 = 0;
    for (const auto& t : raw_.transformers) {
      const bool three = t.k != 0;
      std::string what = std::string(three ? "three" : "two") + "-winding transformer " +
                         std::to_string(t.i) + " -> " + std::to_string(t.j) +
                         (three ? " -> " + std::to_string(t.k) : "") + " circuit '" +
                         psse::normalized(t.ckt) + "'";
      (three ? read3 : read2)++;
      const int bi = bus_index(t.i, t.line, what), bj = bus_index(t.j, t.line, what);
      const int bk = three ? bus_index(t.k, t.line, what) : 0;
      if (t.stat == 0) {
        (three ? off3 : off2)++;
        continue;
      }
      const int ends[3] = {t.i, t.j, t.k};
      const int idx[3] = {bi, bj, bk};
      // STAT 2, 3, 4 take winding 2, 3, 1 out of service (three-winding only).
      const int out = t.stat == 2 ? 1 : t.stat == 3 ? 2 : t.stat == 4 ? 0 : -1;
      for (int w = 0; w < (three ? 3 : 2); ++w)
        if (w != out && idx[w] < 0)
          fail(t.line, "in-service " + what + " connects isolated bus " +
                           std::to_string(ends[w]) + " (type 4)");
      if (t.i == t.j || (three && (t.i == t.k || t.j == t.k)))
        fail(t.line, what + " connects a bus to itself");
      for (int w = 0; w < (three ? 3 : 2); ++w)
        if (w != out) impedance_table_check(t, w, what);
      if (out != 0) magnetizing(t, bi, what);
      if (!three) {
        // bus I —[t1∠ANG1 : 1]— Z —[1 : t2]— bus J equals MATPOWER's branch with tap t1/t2
        // at I and impedance Z·t2² (docs/case-format.md derives it).
        const double t1 = ratio(t, 0, t.i, what), t2 = ratio(t, 1, t.j, what);
        const cd z = pair_impedance(t, t.r12, t.x12, t.sbase12, "1-2", what) * (t2 * t2);
        add_line(t.i, t.j, z, t1 / t2, t.w[0].ang, t.line, what);
        ++used2;
        continue;
      }
      // Three windings: a star point bus, one branch per in-service winding with its ratio at
      // the winding's bus and the star impedance Z1 = (Z12 + Z31 - Z23)/2 (and cyclically).
      const cd z12 = pair_impedance(t, t.r12, t.x12, t.sbase12, "1-2", what);
      const cd z23 = pair_impedance(t, t.r23, t.x23, t.sbase23, "2-3", what);
      const cd z31 = pair_impedance(t, t.r31, t.x31, t.sbase31, "3-1", what);
      const cd zs[3] = {(z12 + z31 - z23) / 2.0, (z12 + z23 - z31) / 2.0, (z23 + z31 - z12) / 2.0};
      if (max_id_ >= std::numeric_limits<int>::max() - 1)
        fail(t.line, what + ": no bus number is left for its star point");
      const int star = ++max_id_;
      Bus s;
      s.origin = at(t.line) + " (star point of the " + what + ")";
      s.id = star;
      s.type = BusType::kPQ;
      s.Vm = t.vmstar;
      s.Va = t.anstar;
      s.D_L = kNaN;
      index_[star] = static_cast<int>(c_.buses.size());
      c_.buses.push_back(s);
      baskv_[star] = 0.0;
      stars_.push_back(std::to_string(star));
      for (int w = 0; w < 3; ++w) {
        if (w == out) continue;
        add_line(ends[w], star, zs[w], ratio(t, w, ends[w], what), t.w[w].ang, t.line,
                 what + " winding " + std::to_string(w + 1));
      }
      ++used3;
    }
    count("two-winding transformer", read2, used2, off2 ? std::to_string(off2) + " out of service" : "");
    count("three-winding transformer", read3, used3,
          "each a star-point bus and a branch per winding" +
              (off3 ? "; " + std::to_string(off3) + " out of service" : std::string()));
    if (!stars_.empty())
      c_.warnings.push_back(raw_.path + ": " + std::to_string(stars_.size()) +
                            " three-winding transformer(s) modelled by star-point buses " +
                            list(stars_) + " (numbered after the largest bus number)");
  }

  // --- machines -------------------------------------------------------------------------

  void dynamics() {
    psse::DyrMapping map;
    if (dyr_) {
      map = psse::map_dyr(*dyr_, raw_.path, [&](const psse::MachineKey& key) {
        psse::MachineRef ref;
        const auto it = machine_.find(key);
        if (it == machine_.end()) return ref;
        const auto& g = raw_.generators[it->second];
        ref.exists = true;
        ref.in_service = std::find(in_service_.begin(), in_service_.end(), it->second) != in_service_.end();
        ref.pm0 = g.mbase > 0.0 ? g.pg / g.mbase : 0.0;
        return ref;
      });
      for (auto& w : map.warnings) c_.warnings.push_back(std::move(w));
    }
    std::vector<std::string> renewables;
    std::set<int> synchronous_buses;
    const double S = raw_.sbase;
    for (const std::size_t k : in_service_) {
      const auto& g = raw_.generators[k];
      const psse::MachineKey key{g.bus, psse::normalized(g.id)};
      const auto mach = map.machines.find(key);
      const int b = index_.at(g.bus);
      if (g.wmod != 0 && mach == map.machines.end() &&
          c_.buses[static_cast<std::size_t>(b)].type != BusType::kRef) {
        // A renewable machine without a synchronous-machine model: a constant-power injection
        // (no inertia, no governor), at its stored output.
        c_.buses[static_cast<std::size_t>(b)].Pd -= g.pg;
        c_.buses[static_cast<std::size_t>(b)].Qd -= g.qg;
        renewables.push_back(std::to_string(g.bus) + " '" + key.second + "'");
        continue;
      }
      Generator x;
      x.origin = at(g.line);
      x.bus = g.bus;
      x.Pg = g.pg;
      x.Qg = g.qg;
      x.Vg = g.vs;
      x.mbase = g.mbase;
      x.H = x.D_G = x.T = x.R = kNaN;
      const double to_sys = g.mbase / S;  // pu on MBASE → pu on SBASE (power-like quantities)
      if (mach != map.machines.end()) {
        x.H = mach->second.H * to_sys;
        x.D_G = mach->second.D * to_sys;
      }
      if (const auto gov = map.governors.find(key); gov != map.governors.end()) {
        x.R = gov->second.R / to_sys;
        x.T = gov->second.T;
        if (!std::isnan(x.D_G)) x.D_G += gov->second.D * to_sys;
      }
      synchronous_buses.insert(g.bus);
      qt_.push_back(g.qt);
      qb_.push_back(g.qb);
      c_.generators.push_back(x);
    }
    // Buses whose machines all became injections no longer hold a voltage set point.
    std::vector<std::string> now_pq;
    for (auto& b : c_.buses)
      if (b.type == BusType::kPV && !synchronous_buses.count(b.id)) {
        bool had_renewable = false;
        for (const std::size_t k : in_service_)
          had_renewable = had_renewable || raw_.generators[k].bus == b.id;
        if (had_renewable) {
          b.type = BusType::kPQ;
          now_pq.push_back(std::to_string(b.id));
        }
      }
    if (!renewables.empty())
      c_.warnings.push_back(raw_.path + ": " + std::to_string(renewables.size()) +
                            " renewable machine(s) (WMOD != 0) without a machine model" +
                            (dyr_ ? " in " + dyr_->path : std::string()) + ", at buses " +
                            list(renewables) + ", are constant-power injections at their stored "
                            "PG, QG (no inertia, no governor)" +
                            (now_pq.empty() ? std::string() : "; buses " + list(now_pq) + " become PQ buses"));
    std::string note;
    if (gen_off_) note += std::to_string(gen_off_) + " out of service";
    if (gen_at_load_bus_) note += (note.empty() ? "" : "; ") + std::to_string(gen_at_load_bus_) + " at type-1 buses left out";
    if (!renewables.empty())
      note += (note.empty() ? "" : "; ") + std::to_string(renewables.size()) + " renewable as injections";
    count("generator", static_cast<int>(raw_.generators.size()),
          static_cast<int>(c_.generators.size() + renewables.size()), note);
    dyr_counts_ = std::move(map.counts);
  }

  /// nadir's power flow has no reactive limits. A PV bus whose every machine sits at a limit
  /// (QG = QT or QB) with VM off its set point VS was at its limit in the stored solution: it
  /// becomes a PQ bus with the stored QG, so the power flow reproduces the stored point.
  void reactive_limits() {
    std::map<int, std::vector<std::size_t>> at_bus;
    for (std::size_t k = 0; k < c_.generators.size(); ++k) at_bus[c_.generators[k].bus].push_back(k);
    std::vector<std::string> limited;
    for (auto& b : c_.buses) {
      if (b.type != BusType::kPV || !at_bus.count(b.id)) continue;
      const auto& ks = at_bus[b.id];
      // Printed precision of the RAW values: QG to 1e-3 MVAr, VM to 1e-5 pu.
      const bool all_at_limit = std::all_of(ks.begin(), ks.end(), [&](std::size_t k) {
        const double q = c_.generators[k].Qg;
        return std::abs(q - qt_[k]) <= 5e-4 + 1e-9 * std::abs(q) ||
               std::abs(q - qb_[k]) <= 5e-4 + 1e-9 * std::abs(q);
      });
      if (all_at_limit && std::abs(b.Vm - c_.generators[ks.front()].Vg) > 5e-6) {
        b.type = BusType::kPQ;
        limited.push_back(std::to_string(b.id));
      }
    }
    if (!limited.empty())
      c_.warnings.push_back(raw_.path + ": at buses " + list(limited) +
                            " every machine is at a reactive limit in the stored solution (QG = "
                            "QT or QB, VM != VS); nadir's power flow has no reactive limits, so "
                            "these buses are PQ buses with the stored QG");
  }

  void finish() {
    for (const auto& o : raw_.others) {
      std::string note = "ignored";
      if (o.record == "impedance correction table") note = "read; applied only if referenced (all factors 1)";
      else if (o.out_of_service) note = "out of service, left out";
      count(o.record, o.count, 0, note);
    }
    // The RAW file's records in file order, then the DYR file's models.
    static const char* const order[] = {
        "bus", "load", "fixed shunt", "generator", "branch", "two-winding transformer",
        "three-winding transformer", "area", "two-terminal DC line", "VSC DC line",
        "impedance correction table", "multi-terminal DC line", "multi-section line grouping",
        "zone", "inter-area transfer", "owner", "FACTS device", "switched shunt", "GNE device",
        "induction machine"};
    auto rank = [&](const ImportCount& x) {
      for (std::size_t k = 0; k < std::size(order); ++k)
        if (x.record == order[k]) return k;
      return std::size(order);
    };
    std::stable_sort(c_.imported.begin(), c_.imported.end(),
                     [&](const ImportCount& a, const ImportCount& b) { return rank(a) < rank(b); });
    for (auto& ic : dyr_counts_) c_.imported.push_back(std::move(ic));
    DynamicData d;
    if (sidecar_) d = *sidecar_;
    else if (dyr_) d.source = dyr_->path;
    apply_dynamic_data(c_, d, true);
  }

  const PsseRaw& raw_;
  const PsseDyr* dyr_;
  const DynamicData* sidecar_;
  Case c_;
  std::map<int, int> index_;  // bus id → index into c_.buses; -1 for an isolated bus
  std::set<int> isolated_;
  std::map<int, double> baskv_;
  int max_id_ = 0;
  std::map<psse::MachineKey, std::size_t> machine_;  // → index into raw_.generators
  std::vector<std::size_t> in_service_;               // raw_.generators indices kept
  std::vector<double> qt_, qb_;                       // per c_.generators entry
  std::vector<std::string> stars_;
  std::vector<ImportCount> dyr_counts_;
  int gen_off_ = 0, gen_at_load_bus_ = 0;
};

}  // namespace

Case psse_to_case(const PsseRaw& raw, const PsseDyr* dyr, const DynamicData* sidecar) {
  return Converter(raw, dyr, sidecar).run();
}

bool is_psse_raw_path(std::string_view path) { return ends_with_ci(path, ".raw"); }
bool is_psse_dyr_path(std::string_view path) { return ends_with_ci(path, ".dyr"); }

Case import_psse(const std::string& raw_path, const std::string& dyn_path) {
  const PsseRaw raw = parse_psse_raw(read_text(raw_path, "PSS/E RAW file"), raw_path);
  if (dyn_path.empty()) return psse_to_case(raw, nullptr, nullptr);
  if (is_psse_dyr_path(dyn_path)) {
    const PsseDyr dyr = parse_psse_dyr(read_text(dyn_path, "PSS/E DYR file"), dyn_path);
    return psse_to_case(raw, &dyr, nullptr);
  }
  if (ends_with_ci(dyn_path, ".json")) {
    const DynamicData d = read_sidecar(dyn_path);
    return psse_to_case(raw, nullptr, &d);
  }
  throw InputError("--dyn '" + dyn_path + "': a PSS/E RAW case takes a DYR file (FILE.dyr) or a "
                   "nadir sidecar (FILE.json)");
}

}  // namespace nadir::sim
