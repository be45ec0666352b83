#pragma once

#include <filesystem>

#include <QSettings>

#include "io/UserConfig.h"

namespace fluxel::app {

// The viewer keeps the user's defaults in QSettings, in a JSON format
// registered with it, on the very file `fluxel defaults` reads and writes
// (userDefaultsFile()): one store for both front ends, written under
// QSettings' lock and atomic save.
QSettings::Format jsonSettingsFormat();

// Empty defaults when there is no file; Error naming the file when it is
// not JSON or holds an unknown setting.
UserDefaults readViewerDefaults(const std::filesystem::path& dir = userConfigDir());
void writeViewerDefaults(const UserDefaults& defaults,
                         const std::filesystem::path& dir = userConfigDir());

}  // namespace fluxel::app
