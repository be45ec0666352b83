#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace fluxel::test {

// The cases a fixture script listed in its manifest.json: the files it wrote
// and what a reader must find in each.
struct FixtureManifest {
  std::filesystem::path dir;
  nlohmann::json cases = nlohmann::json::array();

  // Runs (once, shared) the Python script and reads its manifest; failures
  // are reported through gtest.
  static FixtureManifest load(const std::string& name, const std::string& script);
  // The case named `name`, or null (with a test failure) when there is none.
  const nlohmann::json& find(const std::string& name) const;
};

}  // namespace fluxel::test
