#pragma once
// A small strict XML 1.0 well-formedness checker and tree for the SVG tests (no library needed):
// one root element, matching tags, quoted and unique attributes, only the five predefined entities
// and numeric character references, no '<' or bare '&' in text or attributes, comments, an
// optional XML declaration. parse_xml throws std::runtime_error with the byte offset on any defect.
#include <cctype>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace nadir::testing {

struct XmlNode {
  std::string name;
  std::map<std::string, std::string> attrs;  ///< entity-decoded values
  std::vector<std::unique_ptr<XmlNode>> children;
  std::string text;  ///< decoded character data directly inside this element (concatenated)

  std::string attr(const std::string& key) const {
    auto it = attrs.find(key);
    return it == attrs.end() ? std::string() : it->second;
  }
  bool has_class(std::string_view cls) const {
    const std::string c = attr("class");
    std::size_t i = 0;
    while (i < c.size()) {
      const std::size_t j = c.find(' ', i);
      const std::string_view word = std::string_view(c).substr(i, (j == std::string::npos ? c.size() : j) - i);
      if (word == cls) return true;
      if (j == std::string::npos) break;
      i = j + 1;
    }
    return false;
  }
  /// Every descendant (depth first, document order) satisfying pred.
  template <class Pred>
  void collect(Pred pred, std::vector<const XmlNode*>& out) const {
    for (const auto& c : children) {
      if (pred(*c)) out.push_back(c.get());
      c->collect(pred, out);
    }
  }
  std::vector<const XmlNode*> by_class(std::string_view cls) const {
    std::vector<const XmlNode*> out;
    collect([&](const XmlNode& n) { return n.has_class(cls); }, out);
    return out;
  }
  std::vector<const XmlNode*> by_name(std::string_view nm) const {
    std::vector<const XmlNode*> out;
    collect([&](const XmlNode& n) { return n.name == nm; }, out);
    return out;
  }
  /// All text inside, children included.
  std::string all_text() const {
    std::string s = text;
    for (const auto& c : children) s += c->all_text();
    return s;
  }
};

class XmlParser {
 public:
  explicit XmlParser(std::string_view s) : s_(s) {}

  std::unique_ptr<XmlNode> parse() {
    if (s_.substr(0, 3) == "\xEF\xBB\xBF") i_ = 3;
    if (s_.substr(i_, 5) == "<?xml") {
      const auto e = s_.find("?>", i_);
      if (e == std::string_view::npos) fail("unterminated XML declaration");
      i_ = e + 2;
    }
    misc();
    if (i_ >= s_.size() || s_[i_] != '<') fail("expected the root element");
    auto root = element();
    misc();
    if (i_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  std::string_view s_;
  std::size_t i_ = 0;

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("XML error at byte " + std::to_string(i_) + ": " + what);
  }
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  void misc() {
    for (;;) {
      ws();
      if (s_.substr(i_, 4) == "<!--") comment();
      else break;
    }
  }
  void comment() {
    const auto e = s_.find("-->", i_ + 4);
    if (e == std::string_view::npos) fail("unterminated comment");
    if (s_.substr(i_ + 4, e - i_ - 4).find("--") != std::string_view::npos) fail("'--' inside a comment");
    i_ = e + 3;
  }
  static bool name_start(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':' || (static_cast<unsigned char>(c) >= 0x80);
  }
  static bool name_char(char c) {
    return name_start(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
  }
  std::string name() {
    if (i_ >= s_.size() || !name_start(s_[i_])) fail("expected a name");
    const std::size_t b = i_;
    while (i_ < s_.size() && name_char(s_[i_])) ++i_;
    return std::string(s_.substr(b, i_ - b));
  }
  static void append_utf8(std::string& out, unsigned long cp) {
    if (cp < 0x80) out += static_cast<char>(cp);
    else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }
  void reference(std::string& out) {
    const auto e = s_.find(';', i_);
    if (e == std::string_view::npos || e - i_ > 12) fail("bad entity reference");
    const std::string_view ref = s_.substr(i_ + 1, e - i_ - 1);
    if (ref == "amp") out += '&';
    else if (ref == "lt") out += '<';
    else if (ref == "gt") out += '>';
    else if (ref == "quot") out += '"';
    else if (ref == "apos") out += '\'';
    else if (ref.size() > 1 && ref[0] == '#') {
      const bool hex = ref[1] == 'x';
      const std::string digits(ref.substr(hex ? 2 : 1));
      if (digits.empty()) fail("empty character reference");
      for (char c : digits)
        if (!(hex ? std::isxdigit(static_cast<unsigned char>(c)) : std::isdigit(static_cast<unsigned char>(c))))
          fail("bad character reference");
      const unsigned long cp = std::stoul(digits, nullptr, hex ? 16 : 10);
      if (cp == 0 || (cp < 0x20 && cp != 9 && cp != 10 && cp != 13) || cp > 0x10FFFF) fail("forbidden character reference");
      append_utf8(out, cp);
    } else {
      fail("undefined entity '&" + std::string(ref) + ";'");
    }
    i_ = e + 1;
  }
  void check_char(char c) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 && c != '\t' && c != '\n' && c != '\r') fail("control character in the document");
  }
  std::unique_ptr<XmlNode> element() {
    ++i_;  // '<'
    auto node = std::make_unique<XmlNode>();
    node->name = name();
    for (;;) {
      const std::size_t before = i_;
      ws();
      if (i_ >= s_.size()) fail("unterminated start tag");
      if (s_[i_] == '/') {
        if (s_.substr(i_, 2) != "/>") fail("expected '/>'");
        i_ += 2;
        return node;
      }
      if (s_[i_] == '>') {
        ++i_;
        break;
      }
      if (i_ == before) fail("attributes must be separated by white space");
      const std::string key = name();
      ws();
      if (i_ >= s_.size() || s_[i_] != '=') fail("expected '=' after attribute " + key);
      ++i_;
      ws();
      if (i_ >= s_.size() || (s_[i_] != '"' && s_[i_] != '\'')) fail("attribute value must be quoted");
      const char q = s_[i_++];
      std::string value;
      while (i_ < s_.size() && s_[i_] != q) {
        if (s_[i_] == '<') fail("'<' in an attribute value");
        if (s_[i_] == '&') {
          reference(value);
          continue;
        }
        check_char(s_[i_]);
        value += s_[i_++];
      }
      if (i_ >= s_.size()) fail("unterminated attribute value");
      ++i_;
      if (!node->attrs.emplace(key, value).second) fail("duplicate attribute " + key);
    }
    // Content.
    for (;;) {
      if (i_ >= s_.size()) fail("unclosed element <" + node->name + ">");
      const char c = s_[i_];
      if (c == '<') {
        if (s_.substr(i_, 2) == "</") {
          i_ += 2;
          const std::string end = name();
          if (end != node->name) fail("</" + end + "> closes <" + node->name + ">");
          ws();
          if (i_ >= s_.size() || s_[i_] != '>') fail("expected '>'");
          ++i_;
          return node;
        }
        if (s_.substr(i_, 4) == "<!--") {
          comment();
          continue;
        }
        if (s_.substr(i_, 9) == "<![CDATA[") {
          const auto e = s_.find("]]>", i_);
          if (e == std::string_view::npos) fail("unterminated CDATA");
          node->text += std::string(s_.substr(i_ + 9, e - i_ - 9));
          i_ = e + 3;
          continue;
        }
        if (s_.substr(i_, 2) == "<?" || s_.substr(i_, 2) == "<!") fail("unexpected markup");
        node->children.push_back(element());
        continue;
      }
      if (c == '&') {
        reference(node->text);
        continue;
      }
      if (s_.substr(i_, 3) == "]]>") fail("']]>' in text");
      check_char(c);
      node->text += c;
      ++i_;
    }
  }
};

inline std::unique_ptr<XmlNode> parse_xml(std::string_view text) { return XmlParser(text).parse(); }

}  // namespace nadir::testing
