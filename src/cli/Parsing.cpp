#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <string>

#include "cli/Commands.h"
#include "io/MemoryBudget.h"
#include "render/gl/GlRenderer.h"

namespace fluxel::cli {

namespace {

// --NAME SIZE ("4G", "512M"), handed to `set` as it is parsed.
void addSizeOption(CLI::App& cmd, const std::string& name, void (*set)(std::size_t),
                   const std::string& help) {
  cmd.add_option_function<std::string>(
         "--" + name,
         [name, set](const std::string& text) {
           const auto bytes = parseByteSize(text);
           if (!bytes || *bytes == 0) {
             throw CLI::ValidationError("--" + name,
                                        "give a size such as 4G or 512M, not '" + text + "'");
           }
           set(*bytes);
         },
         help)
      ->type_name("SIZE");
}

}  // namespace

void addMemoryLimitOption(CLI::App& cmd) {
  addSizeOption(cmd, "memory-limit", &setDefaultMemoryLimit,
                "The most memory reading the data may take, e.g. 4G (default: what the "
                "computer, ulimit and the control group leave free); a file claiming more is "
                "refused");
}

void addGpuMemoryOption(CLI::App& cmd) {
  addSizeOption(cmd, "gpu-memory", &setDefaultGpuBudget,
                "GPU memory the GL renderer may keep volume textures in between frames, e.g. 2G "
                "(default 3G): those drawn longest ago go first; a picture needing more uploads "
                "its bricks as it draws them");
}

double medianOf(std::vector<double> values) {
  if (values.empty())
    return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::array<double, 3> parseTriple(const std::string& text, const std::string& what) {
  std::array<double, 3> values{};
  std::stringstream in(text);
  std::string item;
  std::size_t n = 0;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (n >= 3 || item.empty() || *end != '\0') {
      throw CLI::ValidationError(what,
                                 "expected three comma-separated numbers, got '" + text + "'");
    }
    values[n++] = v;
  }
  if (n != 3) {
    throw CLI::ValidationError(what, "expected three comma-separated numbers, got '" + text + "'");
  }
  return values;
}

}  // namespace fluxel::cli
