#include "errors.hpp"

#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/stl/error.hpp"

namespace nadir::app {

int run_guarded(const std::function<int()>& run) {
  try {
    return run();
  } catch (const CLI::Error& e) {
    std::cerr << "nadir: usage error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const sim::InputError& e) {
    std::cerr << "nadir: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const stl::InputError& e) {
    std::cerr << "nadir: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const engine::OptionError& e) {
    std::cerr << "nadir: usage error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const engine::InputError& e) {
    std::cerr << "nadir: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "nadir: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace nadir::app
