#pragma once
// The machine's physical memory, for the checks that refuse an allocation beyond it before making
// it (engine's require_memory, the scenario CSV reader's size limit).
#include <cstddef>

namespace nadir::core {

/// Physical memory in bytes (sysconf), or 0 when the system does not say.
std::size_t physical_memory_bytes();

}  // namespace nadir::core
