#include <cstdlib>
#include <sstream>
#include <string>

#include "cli/Commands.h"

namespace fluxel::cli {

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
