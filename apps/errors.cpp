#include "errors.hpp"

#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "nadir/core/error.hpp"

namespace nadir::app {

int run_guarded(const std::function<int()>& run) {
  try {
    return run();
  } catch (const CLI::Error& e) {
    std::cerr << "nadir: usage error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const core::InputError& e) {  // every library's bad input (nadir/core/error.hpp)
    const bool usage = e.kind() == core::InputError::Kind::kUsage;
    std::cerr << (usage ? "nadir: usage error: " : "nadir: error: ") << e.what() << "\n";
    return usage ? kExitUsage : kExitBadInput;
  } catch (const core::Interrupted& e) {  // a stop flag ended work that has no partial answer
    std::cerr << "nadir: " << e.what() << "\n";
    return kExitInterrupted;
  } catch (const std::exception& e) {
    std::cerr << "nadir: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace nadir::app
