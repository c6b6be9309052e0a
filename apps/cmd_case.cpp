// `nadir case` — placeholder until the model lands (issue 2).
#include <iostream>

#include "commands.hpp"

namespace nadir::app {
Runner add_case_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("case", "Summarise a power-system case and its Lur'e model");
  (void)cmd;
  return [] {
    std::cerr << "nadir case: not built yet\n";
    return kExitInternal;
  };
}
}  // namespace nadir::app
