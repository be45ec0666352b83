// The session's meshes: mesh files read on the loader thread, shapes,
// meshes removed, renamed and shown per view, their settings, and moves
// from the mouse as one undo step. The rest of the model is in Session.cpp
// and SessionData.cpp.
#include <algorithm>
#include <filesystem>
#include <iterator>
#include <new>

#include <QUndoCommand>

#include "app/Session.h"
#include "app/StateCommand.h"
#include "core/Error.h"
#include "core/WorldFrame.h"
#include "render/MeshScene.h"

namespace fluxel::app {

namespace {

// Meshes added, removed, renamed or shown in a view: the meshes and each
// view's list of them.
using MeshesCommand = StateCommand<Session::MeshesState, &Session::applyMeshes>;

// A mesh's settings all at once: a move with the mouse, press to release.
class MeshSettingsCommand : public QUndoCommand {
 public:
  MeshSettingsCommand(Session& session, std::size_t mesh, MeshSettings before, MeshSettings after,
                      const QString& text)
      : session_(session), mesh_(mesh), before_(before), after_(after) {
    setText(text);
  }
  void redo() override { session_.applyMeshSettings(mesh_, after_); }
  void undo() override { session_.applyMeshSettings(mesh_, before_); }

 private:
  Session& session_;
  std::size_t mesh_;
  MeshSettings before_, after_;
};

bool sameSettings(const MeshSettings& a, const MeshSettings& b) {
  for (const Setting<MeshSettings>& s : meshSettingsSchema()) {
    if (formatSetting(s.get(a)) != formatSetting(s.get(b)))
      return false;
  }
  return true;
}

}  // namespace

Session::MeshesState Session::meshesState() const {
  MeshesState state{scene_.project.meshes, scene_.meshes, {}, mesh_};
  for (const ProjectView& v : scene_.project.views)
    state.views.push_back(v.meshes);
  return state;
}

void Session::applyMeshes(const MeshesState& state) {
  scene_.project.meshes = state.project;
  scene_.meshes = state.loaded;
  auto& views = scene_.project.views;
  for (std::size_t v = 0; v < views.size() && v < state.views.size(); ++v)
    views[v].meshes = state.views[v];
  mesh_ = state.selected;
  if (mesh_ && *mesh_ >= scene_.project.meshes.size())
    mesh_.reset();
  meshMove_.reset();
  emit structureChanged();
  emit selectionChanged();
  emit settingsChanged();
}

Session::MeshesState Session::withoutMesh(MeshesState state, std::size_t index) {
  if (index >= state.project.size())
    return state;
  state.project.erase(state.project.begin() + static_cast<std::ptrdiff_t>(index));
  if (index < state.loaded.size())
    state.loaded.erase(state.loaded.begin() + static_cast<std::ptrdiff_t>(index));
  for (std::vector<std::size_t>& list : state.views) {
    std::vector<std::size_t> kept;
    for (std::size_t m : list) {
      if (m != index)
        kept.push_back(m > index ? m - 1 : m);
    }
    list = std::move(kept);
  }
  if (state.selected && *state.selected == index)
    state.selected.reset();
  else if (state.selected && *state.selected > index)
    --*state.selected;
  return state;
}

void Session::openMeshesInBackground(const std::vector<std::string>& paths) {
  if (paths.empty())
    return;
  auto result = std::make_shared<PreparedMeshes>();
  const bool started = startLoading(
      [paths, result](const std::function<bool(double)>& progress) {
        const double n = static_cast<double>(paths.size());
        for (std::size_t i = 0; i < paths.size(); ++i) {
          PreparedMeshes one;
          try {
            one = prepareMeshFile(paths[i], [&progress, i, n](double f) {
              return progress((static_cast<double>(i) + f) / n);
            });
          } catch (const std::bad_alloc&) {
            throw Error(ErrorCode::TooLarge, paths[i], "not enough memory to read the mesh");
          }
          for (std::size_t m = 0; m < one.meshes.size(); ++m) {
            result->meshes.push_back(std::move(one.meshes[m]));
            result->loaded.push_back(std::move(one.loaded[m]));
          }
          for (std::string& note : one.notes)
            result->notes.push_back(std::filesystem::path(paths[i]).filename().string() + ": " +
                                    note);
        }
      },
      [this, paths, result] {
        QStringList names, notes;
        for (const ProjectMesh& m : result->meshes)
          names << QString::fromStdString(m.name);
        for (const std::string& n : result->notes)
          notes << QString::fromStdString(n);
        const QString file =
            QString::fromStdString(std::filesystem::path(paths[0]).filename().string());
        addMeshes(std::move(*result),
                  paths.size() == 1 ? tr("open %1").arg(file)
                                    : tr("open %n meshes", "", static_cast<int>(names.size())));
        emit meshesOpened(names, notes);
      });
  if (!started)
    throw Error(ErrorCode::InvalidArgument, "still loading the previous data");
}

void Session::addMeshes(PreparedMeshes prepared, const QString& text) {
  const MeshesState before = meshesState();
  std::vector<std::size_t> views;
  if (activeView_ < scene_.project.views.size())
    views = {activeView_};
  // The scene gets them now; the step's redo puts the same state again.
  const std::size_t first = addPreparedMeshes(scene_, std::move(prepared), views);
  MeshesState after = meshesState();
  if (first < scene_.project.meshes.size())
    after.selected = first;  // the new mesh is the one the panel shows
  undo_.push(new MeshesCommand(*this, before, std::move(after), text));
}

void Session::addShape(ShapeKind kind) {
  const auto& views = scene_.project.views;
  if (activeView_ >= views.size())
    throw Error(ErrorCode::InvalidArgument,
                "open a volume first: a shape is placed in the middle of the data");
  const auto& shown = views[activeView_].datasets;
  const bool any = std::any_of(shown.begin(), shown.end(), [this](std::size_t d) {
    return scene_.datasets.at(d).data.has_value();
  });
  const WorldBox box = viewDataBox(scene_, activeView_);
  if (!any) {
    throw Error(ErrorCode::InvalidArgument,
                "View " + std::to_string(activeView_ + 1) + " shows no data to place a shape in");
  }
  const glm::dvec3 sides = box.max - box.min;
  const float side = static_cast<float>(std::min({sides.x, sides.y, sides.z}) / 4.0);
  PreparedMeshes shape =
      prepareShape(kind, glm::vec3(std::max(side, 1e-3f)), viewDataCentre(scene_, activeView_));
  // "box", "box 2", …: each shape has a name of its own.
  const std::string base = shape.meshes.front().name;
  std::string name = base;
  for (int n = 2;; ++n) {
    const auto& meshes = scene_.project.meshes;
    if (std::none_of(meshes.begin(), meshes.end(),
                     [&](const ProjectMesh& m) { return m.name == name; }))
      break;
    name = base + " " + std::to_string(n);
  }
  shape.meshes.front().name = name;
  // Shapes in colours of their own, in turn, apart from the meshes' first.
  static const glm::vec3 colors[] = {
      {0.35f, 0.8f, 0.95f}, {0.95f, 0.45f, 0.6f}, {0.55f, 0.9f, 0.4f}, {0.75f, 0.6f, 1.0f}};
  const auto shapes = static_cast<std::size_t>(
      std::count_if(scene_.project.meshes.begin(), scene_.project.meshes.end(),
                    [](const ProjectMesh& m) { return m.source.shape.has_value(); }));
  shape.meshes.front().settings.color = colors[shapes % std::size(colors)];
  addMeshes(std::move(shape), tr("add %1").arg(QString::fromStdString(name)));
}

void Session::removeMesh(std::size_t mesh) {
  if (mesh >= scene_.project.meshes.size())
    return;
  // Its regions go with it, in the same undo step.
  undo_.beginMacro(tr("remove mesh"));
  RegionsState regions = regionsState();
  if (dropMeshRegions(regions, mesh))
    pushRegions(std::move(regions), tr("remove mesh regions"));
  undo_.push(
      new MeshesCommand(*this, meshesState(), withoutMesh(meshesState(), mesh), tr("remove mesh")));
  undo_.endMacro();
}

void Session::renameMesh(std::size_t mesh, const std::string& name) {
  MeshesState after = meshesState();
  if (name.empty() || mesh >= after.project.size() || after.project[mesh].name == name)
    return;
  after.project[mesh].name = name;
  undo_.push(new MeshesCommand(*this, meshesState(), std::move(after), tr("rename mesh")));
}

bool Session::meshShown(std::size_t view, std::size_t mesh) const {
  const auto& views = scene_.project.views;
  if (view >= views.size())
    return false;
  const auto& list = views[view].meshes;
  return std::find(list.begin(), list.end(), mesh) != list.end();
}

void Session::setMeshShown(std::size_t view, std::size_t mesh, bool shown) {
  if (view >= scene_.project.views.size() || mesh >= scene_.project.meshes.size() ||
      shown == meshShown(view, mesh))
    return;
  MeshesState after = meshesState();
  auto& list = after.views.at(view);
  if (shown) {
    list.push_back(mesh);
    std::sort(list.begin(), list.end());
  } else {
    list.erase(std::find(list.begin(), list.end(), mesh));
  }
  undo_.push(new MeshesCommand(*this, meshesState(), std::move(after),
                               shown ? tr("show mesh") : tr("hide mesh")));
}

void Session::selectMesh(std::size_t mesh) {
  if (mesh >= scene_.project.meshes.size() || mesh_ == mesh)
    return;
  mesh_ = mesh;
  region_.reset();
  emit selectionChanged();
}

void Session::applyMeshSetting(std::size_t mesh, const std::string& key,
                               const SettingValue& value) {
  findSetting(meshSettingsSchema(), key)->set(scene_.project.meshes.at(mesh).settings, value);
  emit settingsChanged();
}

void Session::applyMeshSettings(std::size_t mesh, const MeshSettings& settings) {
  scene_.project.meshes.at(mesh).settings = settings;
  emit settingsChanged();
}

void Session::relocateMesh(std::size_t mesh, const std::string& path) {
  ProjectMesh& pm = scene_.project.meshes.at(mesh);
  const MeshSource before = pm.source;
  pm.source.path = std::filesystem::absolute(path).lexically_normal().string();
  loadMesh(scene_, mesh);
  if (!scene_.meshes[mesh].mesh) {
    const std::string problem = scene_.meshes[mesh].problem;
    pm.source = before;
    loadMesh(scene_, mesh);
    throw Error(ErrorCode::NotFound, problem);
  }
  relocated_ = true;
  emit structureChanged();
  emit settingsChanged();
}

void Session::moveMesh(std::size_t mesh, const MeshSettings& settings) {
  if (mesh >= scene_.project.meshes.size())
    return;
  if (meshMove_ && meshMove_->first != mesh)
    finishMeshMove();
  if (!meshMove_) {
    meshMove_.emplace(mesh, scene_.project.meshes[mesh].settings);
    heldFraming_.assign(scene_.project.views.size(), std::nullopt);
    for (std::size_t v = 0; v < scene_.project.views.size(); ++v) {
      try {
        heldFraming_[v] = framedBox(request(v, 64, 64));
      } catch (const Error&) {
        // A view that cannot draw now frames afresh when it can.
      }
    }
  }
  scene_.project.meshes[mesh].settings = settings;
  // Masks made from the mesh follow when it is released (scene/Regions.h).
  scene_.regions->setHeld(true);
  emit meshMoved(mesh);
  emit settingsChanged();
}

void Session::finishMeshMove() {
  if (!meshMove_)
    return;
  const auto [mesh, before] = *meshMove_;
  meshMove_.reset();
  heldFraming_.clear();
  scene_.regions->setHeld(false);
  emit settingsChanged();  // the masks are made for where it was released
  if (mesh >= scene_.project.meshes.size())
    return;
  const MeshSettings after = scene_.project.meshes[mesh].settings;
  if (sameSettings(before, after))
    return;
  undo_.push(new MeshSettingsCommand(*this, mesh, before, after, tr("move mesh")));
}

glm::vec3 Session::meshCentre(std::size_t view, std::size_t mesh) const {
  const ProjectMesh& pm = scene_.project.meshes.at(mesh);
  const SceneMesh& loaded = scene_.meshes.at(mesh);
  const glm::mat4 toWorld = meshToWorld(pm.settings, loaded.bounds, viewDataCentre(scene_, view));
  return glm::vec3(toWorld * glm::vec4(loaded.bounds.centre(), 1.0f));
}

}  // namespace fluxel::app
