#include "app/ViewerDefaults.h"

#include <cmath>

#include <QIODevice>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonParseError>
#include <QVariantList>

#include "core/Error.h"

namespace fluxel::app {

namespace {

using json = nlohmann::ordered_json;

// QSettings sees a JSON document as groups: {"view": {"mode": "depth"}} is
// the key "view/mode".
void flatten(const QJsonObject& object, const QString& prefix, QSettings::SettingsMap& map) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (it->isObject())
      flatten(it->toObject(), prefix + it.key() + "/", map);
    else
      map.insert(prefix + it.key(), it->toVariant());
  }
}

constexpr qint64 kMaxBytes = qint64{4} << 20;  // a settings file, not data

bool readJson(QIODevice& device, QSettings::SettingsMap& map) {
  if (device.size() > kMaxBytes)
    return false;
  const QByteArray text = device.readAll();
  if (text.trimmed().isEmpty())
    return true;
  QJsonParseError error;
  const QJsonDocument doc = QJsonDocument::fromJson(text, &error);
  if (error.error != QJsonParseError::NoError || !doc.isObject())
    return false;
  flatten(doc.object(), {}, map);
  return true;
}

void insertAt(QJsonObject& object, QStringList path, const QVariant& value) {
  const QString head = path.takeFirst();
  if (path.isEmpty()) {
    object.insert(head, QJsonValue::fromVariant(value));
    return;
  }
  QJsonObject child = object.value(head).toObject();
  insertAt(child, path, value);
  object.insert(head, child);
}

bool writeJson(QIODevice& device, const QSettings::SettingsMap& map) {
  QJsonObject root;
  for (auto it = map.begin(); it != map.end(); ++it)
    insertAt(root, it.key().split('/'), it.value());
  return device.write(QJsonDocument(root).toJson(QJsonDocument::Indented)) >= 0;
}

// As nlohmann::json parses a file: non-negative whole numbers unsigned.
json whole(long long n) {
  if (n >= 0)
    return static_cast<unsigned long long>(n);
  return n;
}

json toJson(const QVariant& v) {
  switch (v.typeId()) {
    case QMetaType::Bool:
      return v.toBool();
    case QMetaType::Int:
    case QMetaType::LongLong:
    case QMetaType::UInt:
    case QMetaType::ULongLong:
      return whole(v.toLongLong());
    case QMetaType::Double:
    case QMetaType::Float: {
      // JSON has numbers, not integers and doubles: a whole number may come
      // back from QJsonValue as a double, and an index list needs integers.
      const double d = v.toDouble();
      if (d == std::trunc(d) && std::abs(d) < 9.0e15)
        return whole(static_cast<long long>(d));
      return d;
    }
    case QMetaType::QVariantList: {
      json array = json::array();
      for (const QVariant& item : v.toList())
        array.push_back(toJson(item));
      return array;
    }
    default:
      return v.toString().toStdString();
  }
}

QVariant toVariant(const json& j) {
  if (j.is_boolean())
    return j.get<bool>();
  if (j.is_number_integer())
    return QVariant::fromValue(j.get<qlonglong>());
  if (j.is_number())
    return j.get<double>();
  if (j.is_array()) {
    QVariantList list;
    for (const json& item : j)
      list.push_back(toVariant(item));
    return list;
  }
  return QString::fromStdString(j.is_string() ? j.get<std::string>() : j.dump());
}

}  // namespace

QSettings::Format jsonSettingsFormat() {
  static const QSettings::Format format = QSettings::registerFormat("json", readJson, writeJson);
  return format;
}

UserDefaults readViewerDefaults(const std::filesystem::path& dir) {
  const std::filesystem::path file = userDefaultsFile(dir);
  QSettings settings(QString::fromStdString(file.string()), jsonSettingsFormat());
  if (settings.status() == QSettings::FormatError)
    throw Error(ErrorCode::Corrupt, file, "not a JSON object of settings");
  if (settings.status() == QSettings::AccessError)
    throw Error(ErrorCode::Unreadable, file, "cannot be read");
  json doc = json::object();
  for (const QString& key : settings.allKeys()) {
    json* at = &doc;
    const QStringList path = key.split('/');
    for (qsizetype i = 0; i + 1 < path.size(); ++i)
      at = &(*at)[path[i].toStdString()];
    (*at)[path.back().toStdString()] = toJson(settings.value(key));
  }
  return userDefaultsFromJson(doc, file);
}

void writeViewerDefaults(const UserDefaults& defaults, const std::filesystem::path& dir) {
  const std::filesystem::path file = userDefaultsFile(dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  QSettings settings(QString::fromStdString(file.string()), jsonSettingsFormat());
  settings.clear();
  const json doc = userDefaultsToJson(defaults);
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    if (it->is_object()) {
      settings.beginGroup(QString::fromStdString(it.key()));
      for (auto kv = it->begin(); kv != it->end(); ++kv)
        settings.setValue(QString::fromStdString(kv.key()), toVariant(*kv));
      settings.endGroup();
    } else {
      settings.setValue(QString::fromStdString(it.key()), toVariant(*it));
    }
  }
  settings.sync();
  if (settings.status() != QSettings::NoError)
    throw Error(ErrorCode::WriteFailed, file, "cannot be written");
}

}  // namespace fluxel::app
