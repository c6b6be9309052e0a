#include "html_page.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "nadir/core/text_input.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/plot/requirements.hpp"
#include "nadir/plot/svg.hpp"
#include "nadir/core/format.hpp"
#include "nadir/version.hpp"

namespace nadir::report {

namespace {

std::array<unsigned char, 32> sha256_bytes(std::string_view bytes) {
  std::array<unsigned char, 32> out{};
  unsigned int len = 0;
  // EVP_Digest: one call, no context to leak; it fails only on allocation failure.
  if (EVP_Digest(bytes.data(), bytes.size(), out.data(), &len, EVP_sha256(), nullptr) != 1 || len != 32)
    throw std::runtime_error("SHA-256 failed (OpenSSL EVP_Digest)");
  return out;
}

std::string base64(const std::array<unsigned char, 32>& d) {
  std::array<unsigned char, 45> out{};  // 4·⌈32/3⌉ = 44 characters and a NUL
  const int n = EVP_EncodeBlock(out.data(), d.data(), static_cast<int>(d.size()));
  return std::string(reinterpret_cast<const char*>(out.data()), static_cast<std::size_t>(n));
}

std::string read_file(const std::string& path, const std::string& role) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw engine::InputError(role + " file '" + path + "' cannot be read for its digest");
  return core::read_text_input(in, path);
}

bool is_builtin_case(const std::string& name) { return name.find('.') == std::string::npos && name.find('/') == std::string::npos; }

}  // namespace

// The page is HTML5, which knows XML's five entities: the figures' escape is the page's.
std::string html_escape(std::string_view text) { return plot::xml_escape(text); }

std::string sha256_hex(std::string_view bytes) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  for (unsigned char b : sha256_bytes(bytes)) {
    out += kHex[b >> 4];
    out += kHex[b & 15];
  }
  return out;
}

std::string shell_command_line(int argc, const char* const* argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    bool plain = !a.empty();
    for (char c : a)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || std::string_view("-_./=:,@%+").find(c) != std::string_view::npos))
        plain = false;
    std::string q = a;
    if (!plain) {
      q = "'";
      for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
      q += "'";
    }
    out += (i ? " " : "") + q;
  }
  return out;
}

std::vector<InputDigest> input_digests(const engine::ProblemOptions& o) {
  std::vector<InputDigest> out;
  auto add = [&](const std::string& role, const std::string& path) {
    out.push_back({role, path, sha256_hex(read_file(path, role))});
  };
  if (!is_builtin_case(o.case_name)) add("case", o.case_name);
  if (!o.sidecar.empty()) add("sidecar", o.sidecar);
  const auto presets = stl::preset_names();
  if (std::find(presets.begin(), presets.end(), o.spec) == presets.end()) add("spec", o.spec);
  if (o.scenario_kind == engine::ScenarioKind::kFile) add("scenarios", o.scenarios_file);
  return out;
}

namespace html {

namespace {

// Sorts a table.sortable by the clicked (or Enter-pressed) header: numbers by data-value (NaN
// last), text otherwise; a second click reverses.
const char* const kScript = R"JS(
(function () {
  function key(td) {
    var v = td.getAttribute('data-value');
    return v === null ? td.textContent : parseFloat(v);
  }
  document.querySelectorAll('table.sortable').forEach(function (table) {
    var heads = table.querySelectorAll('thead th');
    heads.forEach(function (th) {
      th.tabIndex = 0;
      th.title = 'sort by this column';
      function sort() {
        var body = table.tBodies[0], col = th.cellIndex;
        var asc = th.getAttribute('aria-sort') !== 'ascending';
        var rows = Array.prototype.slice.call(body.rows);
        rows.sort(function (a, b) {
          var x = key(a.cells[col]), y = key(b.cells[col]), s = asc ? 1 : -1;
          if (typeof x === 'number' && typeof y === 'number') {
            if (isNaN(x)) return isNaN(y) ? 0 : 1;
            if (isNaN(y)) return -1;
            return s * (x - y);
          }
          return s * String(x).localeCompare(String(y));
        });
        heads.forEach(function (h) { h.removeAttribute('aria-sort'); });
        th.setAttribute('aria-sort', asc ? 'ascending' : 'descending');
        rows.forEach(function (r) { body.appendChild(r); });
      }
      th.addEventListener('click', sort);
      th.addEventListener('keydown', function (e) { if (e.key === 'Enter') sort(); });
    });
  });
})();
)JS";

const char* const kStyle = R"CSS(
:root { --ink: #1b1b1b; --muted: #555; --rule: #d0d0d0; --bg-soft: #f5f6f8; --accent: #1f5fa8; }
* { box-sizing: border-box; }
body { margin: 0; color: var(--ink); background: #fff; font: 15px/1.5 system-ui, -apple-system,
  "Segoe UI", "DejaVu Sans", Helvetica, Arial, sans-serif; }
main { max-width: 1020px; margin: 0 auto; padding: 1rem 1rem 3rem; }
h1 { font-size: 1.55rem; margin: 0.4rem 0 0.2rem; }
h2 { font-size: 1.2rem; margin: 2rem 0 0.6rem; border-bottom: 1px solid var(--rule); padding-bottom: 0.2rem; }
h3 { font-size: 1.02rem; margin: 1.2rem 0 0.4rem; }
p { margin: 0.5rem 0; }
.question { font-size: 1.08rem; background: var(--bg-soft); border-left: 4px solid var(--accent);
  padding: 0.6rem 0.9rem; }
.answer { font-size: 1.15rem; font-weight: 600; }
.note { color: var(--muted); font-size: 0.92rem; }
.warn { color: #8a4b00; }
.scroll { overflow-x: auto; -webkit-overflow-scrolling: touch; max-width: 100%; }
table { border-collapse: collapse; margin: 0.4rem 0 0.8rem; font-size: 0.93rem; }
caption { caption-side: top; text-align: left; color: var(--muted); padding-bottom: 0.2rem; }
th, td { border-bottom: 1px solid var(--rule); padding: 0.25rem 0.6rem; text-align: left; vertical-align: top; }
th { background: var(--bg-soft); font-weight: 600; white-space: nowrap; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.sortable th { cursor: pointer; }
table.sortable th[aria-sort=ascending]::after { content: " \25B2"; }
table.sortable th[aria-sort=descending]::after { content: " \25BC"; }
figure { margin: 1rem 0; }
figure svg { display: block; width: 100%; height: auto; max-width: 100%; }
figcaption { color: var(--muted); font-size: 0.9rem; margin-top: 0.3rem; }
pre { background: var(--bg-soft); padding: 0.6rem 0.8rem; overflow-x: auto; font-size: 0.85rem;
  white-space: pre-wrap; word-break: break-word; }
code { font-size: 0.9em; }
details { margin: 0.4rem 0; }
@media (max-width: 600px) {
  body { font-size: 14px; }
  main { padding: 0.5rem 0.6rem 2rem; }
  th, td { padding: 0.2rem 0.35rem; }
}
@media print {
  body { font-size: 10.5pt; }
  main { max-width: none; padding: 0; }
  .scroll { overflow: visible; }
  table { page-break-inside: auto; }
  tr, th, td { page-break-inside: avoid; break-inside: avoid; }
  thead { display: table-header-group; }
  figure { break-before: page; page-break-before: always; break-inside: avoid; page-break-inside: avoid; }
  figure svg { max-height: 24cm; }
  h2 { break-after: avoid; page-break-after: avoid; }
  details > * { display: block; }
  a { color: inherit; text-decoration: none; }
}
)CSS";

std::string value17(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "Infinity" : "-Infinity";
  return core::significant(x, 17);
}

std::string cell_attrs(const Cell& c) {
  std::string a;
  if (c.value) a += " data-value=\"" + value17(*c.value) + "\"";
  if (!c.pointer.empty()) a += " data-json=\"" + html_escape(c.pointer) + "\"";
  return a;
}

/// Prefixes every id of an SVG document and every reference to one (url(#…), href="#…").
std::string prefix_ids(const std::string& svg, const std::string& prefix) {
  std::string out;
  out.reserve(svg.size() + 64);
  for (std::size_t i = 0; i < svg.size();) {
    bool done = false;
    for (const char* pat : {" id=\"", "url(#", "href=\"#"}) {
      const std::string_view p(pat);
      if (svg.compare(i, p.size(), p) == 0) {
        out.append(p);
        out += prefix;
        i += p.size();
        done = true;
        break;
      }
    }
    if (!done) out += svg[i++];
  }
  return out;
}

}  // namespace

std::string number_text(double x, int digits) { return core::significant(x, digits); }

Page::Page(std::string title, const Json& record) : title_(std::move(title)), record_(record) {}

Cell Page::num(const std::string& pointer, int digits, const std::string& unit) const {
  const Json::json_pointer p(pointer);
  if (!record_.contains(p) || !record_.at(p).is_number()) {
    // Non-finite numbers are the strings "inf", "-inf", "nan" in the record (json_number).
    if (record_.contains(p) && record_.at(p).is_string()) {
      const std::string s = record_.at(p).get<std::string>();
      if (s == "inf" || s == "-inf" || s == "nan")
        return Cell{s, s == "nan" ? NAN : (s == "inf" ? INFINITY : -INFINITY), pointer, true};
    }
    return Cell{"—", std::nullopt, "", true};
  }
  const double x = record_.at(p).get<double>();
  return Cell{number_text(x, digits) + (unit.empty() ? "" : " " + unit), x, pointer, true};
}

bool Page::has(const std::string& pointer) const { return record_.contains(Json::json_pointer(pointer)); }

Cell Page::plain(double x, int digits, const std::string& unit) {
  return Cell{number_text(x, digits) + (unit.empty() ? "" : " " + unit), x, "", true};
}

std::string Page::inline_cell(const Cell& c) const {
  return "<span class=\"num\"" + cell_attrs(c) + ">" + html_escape(c.text) + "</span>";
}

void Page::open_section(const std::string& id, const std::string& heading) {
  body_ += "<section id=\"" + html_escape(id) + "\">\n<h2>" + html_escape(heading) + "</h2>\n";
}

void Page::close_section() { body_ += "</section>\n"; }

void Page::paragraph_html(const std::string& h, const std::string& cls) {
  body_ += (cls.empty() ? "<p>" : "<p class=\"" + cls + "\">") + h + "</p>\n";
}

void Page::table(const Table& t) {
  std::string& b = body_;
  b += "<div class=\"scroll\"><table";
  if (!t.id.empty()) b += " id=\"" + html_escape(t.id) + "\"";
  if (t.sortable) b += " class=\"sortable\"";
  b += ">\n";
  if (!t.caption.empty()) b += "<caption>" + html_escape(t.caption) + "</caption>\n";
  b += "<thead><tr>";
  for (const auto& h : t.header) b += "<th scope=\"col\">" + html_escape(h) + "</th>";
  b += "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    b += "<tr>";
    for (const auto& c : row)
      b += std::string(c.numeric ? "<td class=\"num\"" : "<td") + cell_attrs(c) + ">" + html_escape(c.text) + "</td>";
    b += "</tr>\n";
  }
  b += "</tbody></table></div>\n";
}

void Page::figure(const std::string& svg, const std::string& caption) {
  std::string doc = svg;
  if (doc.rfind("<?xml", 0) == 0) doc.erase(0, doc.find('\n') + 1);
  const std::string prefix = "fig" + std::to_string(++figures_) + "-";
  body_ += "<figure id=\"" + prefix + "figure\">\n" + prefix_ids(doc, prefix);
  if (!caption.empty()) body_ += "<figcaption>" + html_escape(caption) + "</figcaption>\n";
  body_ += "</figure>\n";
}

void Page::pre(const std::string& text, const std::string& cls) {
  body_ += (cls.empty() ? "<pre>" : "<pre class=\"" + cls + "\">") + html_escape(text) + "</pre>\n";
}

void Page::list(const std::vector<std::string>& items, const std::string& cls) {
  body_ += cls.empty() ? "<ul>\n" : "<ul class=\"" + cls + "\">\n";
  for (const auto& i : items) body_ += "<li>" + html_escape(i) + "</li>\n";
  body_ += "</ul>\n";
}

std::string Page::finish() const {
  const std::string script = kScript;
  const std::string csp = "default-src 'none'; style-src 'unsafe-inline'; img-src data:; script-src 'sha256-" +
                          base64(sha256_bytes(script)) + "'";
  std::string d;
  d += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  d += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  d += "<meta http-equiv=\"Content-Security-Policy\" content=\"" + csp + "\">\n";
  d += "<meta name=\"generator\" content=\"nadir " + html_escape(version_string()) + "\">\n";
  d += "<title>" + html_escape(title_) + "</title>\n<style>" + std::string(kStyle) + "</style>\n</head>\n";
  d += "<body>\n<main>\n<h1>" + html_escape(title_) + "</h1>\n" + body_ + "</main>\n";
  d += "<script>" + script + "</script>\n</body>\n</html>\n";
  return d;
}

void question(Page& page, const std::string& sentence) { page.paragraph(sentence, "question"); }

namespace {

void network_table(Page& page, const sim::Case& c) {
  Table g;
  g.id = "generators";
  g.caption = "Generators (machines on one bus aggregated in the model; per unit on the case base)";
  g.header = {"bus", "P_G (MW)", "H (s)", "damping D_G (p.u.)", "droop R (p.u.)", "governor T (s)"};
  g.sortable = true;
  for (const auto& gen : c.generators)
    g.rows.push_back({Page::plain(gen.bus, 6), Page::plain(gen.Pg, 6), Page::plain(gen.H, 6),
                      Page::plain(gen.D_G, 6), Page::plain(gen.R, 6), Page::plain(gen.T, 6)});
  page.table(g);
}

template <class C>
std::optional<double> nominal_frequency(const C& c) {
  // The case's nominal frequency (Hz) when the case type has one.
  if constexpr (requires { c.f_nominal; }) return c.f_nominal;
  return std::nullopt;
}

}  // namespace

void case_section(Page& page, const engine::Problem& pb, const std::string& rp) {
  const auto& md = pb.build.model;
  const auto& c = pb.kase;
  // A number of the record's problem object when the page has one (rp), else the value itself.
  auto val = [&](const std::string& field, double x, int digits, const std::string& unit = "") {
    return rp.empty() ? Page::plain(x, digits, unit) : page.num(rp + "/" + field, digits, unit);
  };
  page.open_section("case", "The case");
  Table t;
  t.id = "case-facts";
  t.header = {"", ""};
  t.rows.push_back({Page::text("case"), Page::text(c.name)});
  t.rows.push_back({Page::text("source"), Page::text(c.source)});
  if (!c.description.empty()) t.rows.push_back({Page::text("description"), Page::text(c.description)});
  t.rows.push_back({Page::text("generator buses m"), val("generators", md.m, 6)});
  t.rows.push_back({Page::text("other buses n"), Page::plain(md.n, 6)});
  t.rows.push_back({Page::text("lines"), Page::plain(md.lines, 6)});
  t.rows.push_back({Page::text("base"), val("base_mva", md.base_mva, 7, "MVA")});
  if (const auto f0 = nominal_frequency(c)) t.rows.push_back({Page::text("nominal frequency"), Page::plain(*f0, 6, "Hz")});
  t.rows.push_back({Page::text("per-unit scaling f_s (ω_s = 2π f_s)"), Page::plain(c.f_s, 6, "Hz")});
  page.table(t);
  if (c.kind == sim::CaseKind::kSmib)
    page.paragraph("Single machine, infinite bus: M = " + number_text(c.smib.M) + ", D = " + number_text(c.smib.D) +
                   ", p = " + number_text(c.smib.p) + " p.u., φ = " + number_text(c.smib.phi) + " p.u.");
  else
    network_table(page, c);
  if (rp.empty() || !page.has(rp + "/dt")) {
    page.paragraph("The step Δt varies with the study: see the tables above.", "note");
  } else {
    page.paragraph_html("Step Δt = " + page.n(rp + "/dt", 7, "s") + ", horizon " + page.n(rp + "/horizon", 7, "s") +
                        " (" + page.n(rp + "/steps", 9) + " steps). Forward Euler at this step: spectral radius " +
                        page.n(rp + "/euler_spectral_radius", 7) + ", stable below Δt = " +
                        page.n(rp + "/max_stable_dt", 6, "s") + ": " +
                        (pb.stability.stable ? "<strong>stable</strong>" : "<strong class=\"warn\">not stable</strong>") +
                        " (a stability verdict only: how closely Euler reproduces the slowest mode's decay is not "
                        "judged by this build).");
  }
  page.close_section();
}

void spec_section(Page& page, const engine::Problem& pb) {
  const auto& sp = pb.spec;
  page.open_section("spec", "The requirements: spec " + pb.spec_label);
  const auto env = plot::envelope_from_spec(sp, pb.dt, pb.horizon);
  Table r;
  r.id = "requirements";
  r.caption = "Named requirements as bands on a signal (read from the spec; windows clipped to the horizon)";
  r.header = {"requirement", "signal", "from (s)", "to (s)", "lower", "upper", "kind"};
  for (const auto& q : env.requirements)
    r.rows.push_back({Page::text(q.name), Page::text(q.signal), Page::plain(q.t_lo, 6), Page::plain(q.t_hi, 6),
                      Page::plain(q.lo, 7), Page::plain(q.hi, 7), Page::text(q.eventually ? "eventually-always" : "always")});
  page.table(r);
  if (!env.undrawn.empty()) {
    page.paragraph("Requirements that are not a band on one signal:");
    page.list(env.undrawn);
  }
  Table f;
  f.id = "subformulas";
  f.header = {"name", "formula"};
  for (const auto& nf : sp.named) f.rows.push_back({Page::text(nf.name), Page::text(stl::print_formula(sp, nf.root))});
  if (!f.rows.empty()) page.table(f);
  Table p;
  p.id = "parameters";
  p.header = {"parameter", "value", "unit", "set on the command line"};
  for (const auto& q : sp.params)
    p.rows.push_back({Page::text(q.name), Page::plain(q.value, 10), Page::text(std::string(stl::to_string(q.unit))),
                      Page::text(q.overridden ? "yes" : "")});
  if (!p.rows.empty()) page.table(p);
  page.raw("<details><summary>Spec text (" + html_escape(sp.source_name) + ")</summary>\n");
  page.pre(sp.source_text, "spec-text");
  page.raw("</details>\n");
  page.close_section();
}

void warnings_section(Page& page, const std::vector<std::string>& warnings) {
  page.open_section("warnings", "Warnings");
  if (warnings.empty()) page.paragraph("None.");
  else page.list(warnings, "warn");
  page.close_section();
}

void reproduce_section(Page& page, const Invocation& how) {
  page.open_section("reproduce", "Reproduce");
  page.paragraph("Command line:");
  page.pre(how.command_line, "command-line");
  page.paragraph_html("nadir " + html_escape(kVersion) + ", git commit <code>" + html_escape(kGitCommit) +
                      "</code>. Built-in cases and presets are part of that version.");
  if (!how.inputs.empty()) {
    Table t;
    t.id = "inputs";
    t.caption = "Input files (SHA-256 as sha256sum prints it)";
    t.header = {"input", "file", "SHA-256"};
    for (const auto& i : how.inputs) t.rows.push_back({Page::text(i.role), Page::text(i.path), Page::text(i.sha256)});
    page.table(t);
  }
  page.close_section();
}

}  // namespace html

}  // namespace nadir::report
