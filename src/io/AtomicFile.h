#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace fluxel {

// Writes `target` so that it is either the previous file or the complete
// new one, never a mix: `write` fills a temporary file beside the target,
// which is flushed to disk and renamed over it only once `write` returns.
// When `write` throws, the temporary file is removed, the target is
// untouched and the exception propagates. A process killed midway leaves
// at most a "<name>.tmp-<pid>" file next to an intact target.
void writeFileAtomically(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path& temp)>& write);

// Text content, written as above; errors name the target.
void writeTextFileAtomically(const std::filesystem::path& target, std::string_view text);

// The whole of a small text file (a project, a preset), refusing one larger
// than `maxBytes`; `what` names the kind of file in errors ("project file").
std::string readTextFile(const std::filesystem::path& file, std::size_t maxBytes,
                         const std::string& what);

}  // namespace fluxel
