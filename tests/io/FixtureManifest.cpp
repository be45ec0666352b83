#include "io/FixtureManifest.h"

#include <gtest/gtest.h>

#include <fstream>

#include "support/TestSupport.h"

namespace fluxel::test {

FixtureManifest FixtureManifest::load(const std::string& name, const std::string& script) {
  FixtureManifest m;
  m.dir = pythonFixture(name, script);
  std::ifstream in(m.dir / "manifest.json");
  if (!in) {
    ADD_FAILURE() << "no fixtures in " << m.dir;
    return m;
  }
  m.cases = nlohmann::json::parse(in);
  return m;
}

const nlohmann::json& FixtureManifest::find(const std::string& name) const {
  for (const auto& c : cases) {
    if (c["name"] == name)
      return c;
  }
  static const nlohmann::json none;
  ADD_FAILURE() << "no fixture named " << name;
  return none;
}

}  // namespace fluxel::test
