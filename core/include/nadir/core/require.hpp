#pragma once
// Checks of option values, in one form. Every Options::validate() states each rule once as
//   require(ok, "field", value_text, "rule", "hint");
// which throws the library's InputError with the message "field = value: rule (hint)" (no
// parentheses when the hint is empty) unless ok. `field` names the option as the message shows it
// (e.g. "option horizon", "CertificateOptions.zbar_grid"); `value` is the offending value as text
// (nadir/core/format.hpp, or the precision the message has always used); `rule` is the rule the
// value breaks.
#include <string>
#include <string_view>

#include "nadir/core/error.hpp"

namespace nadir::core {

/// The message require() throws: "field = value: rule (hint)".
std::string requirement_message(std::string_view field, std::string_view value, std::string_view rule,
                                std::string_view hint = {});

/// Throws E(requirement_message(...)) unless ok; E is the library's InputError (or OptionError).
template <class E = InputError>
void require(bool ok, std::string_view field, std::string_view value, std::string_view rule,
             std::string_view hint = {}) {
  if (!ok) throw E(requirement_message(field, value, rule, hint));
}

}  // namespace nadir::core
