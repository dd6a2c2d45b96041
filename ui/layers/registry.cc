// The 3D view's layers, in drawing and listing order. A new layer: its file in this folder
// (a SceneLayer and its Make...Layer function) and its name in this list.
#include "ui/scene_layer.h"

#define PERCH_SCENE_LAYERS(X) \
  X(Cloud) X(Voxel) X(Field) X(Candidates) X(Site) X(Interest) X(Camera) X(Path) X(Trajectory) X(Footprints) \
  X(TerminalBox) X(Neighbourhoods) X(Violations) X(Grid)

namespace perch::ui {

#define PERCH_DECLARE_LAYER(Name) std::unique_ptr<SceneLayer> Make##Name##Layer();
PERCH_SCENE_LAYERS(PERCH_DECLARE_LAYER)
#undef PERCH_DECLARE_LAYER

std::vector<std::unique_ptr<SceneLayer>> MakeSceneLayers() {
  std::vector<std::unique_ptr<SceneLayer>> layers;
#define PERCH_MAKE_LAYER(Name) layers.push_back(Make##Name##Layer());
  PERCH_SCENE_LAYERS(PERCH_MAKE_LAYER)
#undef PERCH_MAKE_LAYER
  return layers;
}

}  // namespace perch::ui
