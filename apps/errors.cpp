#include "errors.hpp"

#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "nadir/core/error.hpp"

namespace nadir::app {

namespace {
// Moves a byte offset back to the start of the UTF-8 character that holds it.
std::size_t char_start(std::string_view s, std::size_t i) {
  while (i > 0 && i < s.size() && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80) --i;
  return i;
}

std::string shown_line(std::string_view line) {
  if (line.size() <= kMaxMessageLine) return std::string(line);
  const std::size_t head = char_start(line, kMaxMessageLine * 2 / 3);
  const std::size_t tail = char_start(line, line.size() - kMaxMessageLine / 4);
  return std::string(line.substr(0, head)) + " … [" + std::to_string(tail - head) + " bytes omitted] … " +
         std::string(line.substr(tail));
}
}  // namespace

std::string shown_message(std::string_view what) {
  std::string out;
  std::size_t start = 0;
  while (true) {
    const std::size_t nl = what.find('\n', start);
    out += shown_line(what.substr(start, nl == std::string_view::npos ? std::string_view::npos : nl - start));
    if (nl == std::string_view::npos) return out;
    out += '\n';
    start = nl + 1;
  }
}

int run_guarded(const std::function<int()>& run) {
  try {
    return run();
  } catch (const CLI::Error& e) {
    std::cerr << "nadir: usage error: " << shown_message(e.what()) << "\n";
    return kExitUsage;
  } catch (const core::InputError& e) {  // every library's bad input (nadir/core/error.hpp)
    const bool usage = e.kind() == core::InputError::Kind::kUsage;
    std::cerr << (usage ? "nadir: usage error: " : "nadir: error: ") << shown_message(e.what()) << "\n";
    return usage ? kExitUsage : kExitBadInput;
  } catch (const core::Interrupted& e) {  // a stop flag ended work that has no partial answer
    std::cerr << "nadir: " << e.what() << "\n";
    return kExitInterrupted;
  } catch (const std::exception& e) {
    std::cerr << "nadir: internal error: " << shown_message(e.what()) << "\n";
    return kExitInternal;
  }
}

}  // namespace nadir::app
