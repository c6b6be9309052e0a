// core::read_text_input: every text reader's bounded slurp (nadir/core/text_input.hpp).
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "nadir/core/error.hpp"
#include "nadir/core/text_input.hpp"

namespace {

using nadir::core::InputError;
using nadir::core::read_text_input;

std::string message_of(const std::string& text, std::size_t max_bytes) {
  std::istringstream in(text);
  try {
    read_text_input(in, "f.txt", max_bytes);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TextInput, ReadsAWholeTextAcrossChunksUnchanged) {
  std::string text;
  for (int i = 0; i < 300000; ++i) text += "line " + std::to_string(i) + "\n";  // ~3.4 MB: 4 chunks
  std::istringstream in(text);
  EXPECT_EQ(read_text_input(in, "f.txt"), text);
  std::istringstream empty("");
  EXPECT_EQ(read_text_input(empty, "f.txt"), "");
}

// The first NUL is named by line and byte (1-based), also when it is past the first chunk.
TEST(TextInput, ANulByteIsRefusedWithItsLineAndByte) {
  EXPECT_EQ(message_of(std::string("ab\ncd\0e", 7), 1 << 20).rfind("f.txt:2: byte 6 is a NUL (0x00): not a text file", 0),
            0u);
  std::string far(3u << 20, 'x');
  far[(2u << 20) + 5] = '\0';
  EXPECT_NE(message_of(far, 16u << 20).find("byte " + std::to_string((2u << 20) + 6) + " is a NUL"),
            std::string::npos);
}

// Beyond the limit the read stops (an endless stream is refused after at most one more chunk).
TEST(TextInput, MoreThanTheLimitIsRefused) {
  const std::string text(3u << 20, 'y');
  EXPECT_EQ(message_of(text, 2u << 20), "f.txt: more than 2 MiB, the limit for this input (an endless stream such as "
                                        "/dev/urandom or a pipe?)");
  EXPECT_EQ(message_of(text, 3u << 20), "");  // exactly at the limit is fine
}

}  // namespace
