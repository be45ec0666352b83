#pragma once

// What Linux says of memory in /proc: the fields of /proc/meminfo and of a
// process's /proc/self/status.
#include <cstddef>
#include <optional>
#include <string_view>

namespace fluxel {

// The value of a "Key:  123 kB" line of `file` (/proc/meminfo,
// /proc/self/status), in bytes; nullopt when the file or the key is absent.
// `key` includes the colon: "VmRSS:".
std::optional<std::size_t> procField(const char* file, std::string_view key);

// A field of this process's /proc/self/status (VmSize:, VmRSS:, VmHWM:,
// VmData:), in bytes; 0 when it is absent.
std::size_t processStatusBytes(std::string_view key);

// Lowers the calling thread's scheduling priority (nice 10 on Linux, where
// it is per thread; threads it starts inherit it): for work in the
// background, such as reading a pyramid's detail, which should not slow
// the views the user drags. Does nothing where it cannot.
void lowerThreadPriority();

}  // namespace fluxel
