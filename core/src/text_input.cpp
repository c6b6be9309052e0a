#include "nadir/core/text_input.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

#include "nadir/core/error.hpp"

namespace nadir::core {

std::string read_text_input(std::istream& in, std::string_view path, std::size_t max_bytes) {
  constexpr std::size_t kChunk = std::size_t{1} << 20;
  std::string text;
  std::vector<char> buf(kChunk);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(kChunk));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    if (const void* nul = std::memchr(buf.data(), '\0', got)) {
      const std::size_t at = text.size() + static_cast<std::size_t>(static_cast<const char*>(nul) - buf.data());
      text.append(buf.data(), static_cast<std::size_t>(static_cast<const char*>(nul) - buf.data()));
      const long line = 1 + static_cast<long>(std::count(text.begin(), text.end(), '\n'));
      throw InputError(std::string(path) + ":" + std::to_string(line) + ": byte " + std::to_string(at + 1) +
                       " is a NUL (0x00): not a text file (a binary file, a device such as /dev/zero, or "
                       "UTF-16 text: save it as UTF-8)");
    }
    if (text.size() + got > max_bytes)
      throw InputError(std::string(path) + ": more than " + std::to_string(max_bytes >> 20) +
                       " MiB, the limit for this input (an endless stream such as /dev/urandom or a pipe?)");
    text.append(buf.data(), got);
  }
  return text;
}

}  // namespace nadir::core
