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

}  // namespace fluxel
