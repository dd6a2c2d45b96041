// One layer of the 3D view: what it draws (its VTK props, added to the view's renderer once),
// which of the scene's contents it reads, and what the analyst may set on it. VtkView (the Qt-VTK
// bridge) owns the layers, hands every content update to all of them, and asks them for their
// bounds, their pickable props, their level of detail and their warm-up props; the layers dock
// lists them with their controls. Adding a layer is one new file in ui/layers/ and one line in
// ui/layers/registry.cc. VTK types stay forward-declared here: their headers are in the .cc files.
//
//   class PlanLayer : public SceneLayer {
//    public:
//     PlanLayer() : SceneLayer("plan", "Landing trajectory") {}
//     void Attach(vtkRenderer* renderer) override;          // add the actors
//     bool has_content() const override;
//     void SetVisible(bool visible) override;
//   };
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/geometry.h"
#include "engine/field/site_selector.h"
#include "engine/session/vehicle_options.h"

class vtkProp;
class vtkRenderer;

namespace perch {
struct FieldSnapshot;
struct SceneSnapshot;
}

namespace perch::ui {

struct PlanPreview;

// A setting of a layer, shown in the layers dock: a choice (choices not empty; the value is the
// index) or a number in [min, max].
struct LayerControl {
  std::string key;    // "point_size_px"
  std::string label;  // "Point size"
  std::vector<std::string> choices;
  double min = 0, max = 1, step = 0.1, value = 0;
  int decimals = 2;
  std::string suffix;   // " px"
  std::string tooltip;

  static LayerControl Choice(std::string key, std::string label, std::vector<std::string> choices, int value) {
    LayerControl c;
    c.key = std::move(key);
    c.label = std::move(label);
    c.choices = std::move(choices);
    c.value = value;
    return c;
  }
  // A number in [min, max] by `step`, shown with `decimals` and `suffix`.
  static LayerControl Number(std::string key, std::string label, double min, double max, double step, double value,
                             int decimals, std::string suffix = "", std::string tooltip = "") {
    LayerControl c;
    c.key = std::move(key);
    c.label = std::move(label);
    c.min = min;
    c.max = max;
    c.step = step;
    c.value = value;
    c.decimals = decimals;
    c.suffix = std::move(suffix);
    c.tooltip = std::move(tooltip);
    return c;
  }
};

class SceneLayer {
 public:
  // `id`: stable, for settings and tests ("cloud"); `name`: what the layers dock shows.
  SceneLayer(std::string id, std::string name, bool wanted_by_default = true)
      : id_(std::move(id)), name_(std::move(name)), wanted_(wanted_by_default) {}
  virtual ~SceneLayer() = default;
  SceneLayer(const SceneLayer&) = delete;
  SceneLayer& operator=(const SceneLayer&) = delete;

  const std::string& id() const { return id_; }
  const std::string& name() const { return name_; }
  // Whether the analyst wants it shown (the layers dock's check box).
  bool wanted() const { return wanted_; }
  void set_wanted(bool wanted) { wanted_ = wanted; }

  // Adds the layer's props to the view's renderer (once, at start-up), hidden.
  virtual void Attach(vtkRenderer* renderer) = 0;
  // Whether there is anything to draw; the view shows a layer that is wanted and has content.
  virtual bool has_content() const = 0;
  virtual void SetVisible(bool visible) = 0;
  // How many things it draws (points, cells, candidates), for the dock and the tests.
  virtual int count() const { return 0; }

  // The scene's contents, as the window hands them to the view; each layer reads what it draws.
  virtual void OnScene(const std::shared_ptr<const SceneSnapshot>& scene) {}
  virtual void OnClearScene() {}
  virtual void OnField(const std::shared_ptr<const FieldSnapshot>& field) {}
  virtual void OnSite(const std::optional<LandingSite>& site) {}
  virtual void OnInterestPoint(const std::optional<Eigen::Vector3d>& point_m) {}
  virtual void OnCamera(const Pose& world_from_camera, double focal_px, int width, int height) {}
  virtual void OnFlightPath(const std::vector<std::array<double, 3>>& camera_centres_m) {}
  // The run's vehicle (its size: the site's footprint).
  virtual void OnVehicle(const VehicleOptions& vehicle) {}
  // The landing plan shown (null: none), and where it fails the export's checks (world, m).
  virtual void OnPlan(const std::shared_ptr<const PlanPreview>& plan) {}
  virtual void OnViolations(const std::vector<Eigen::Vector3d>& points_m) {}

  // What FitAll frames (false: nothing, or not part of the scene's extent, as the grid).
  virtual bool Bounds(double bounds[6]) const { return false; }
  // After a fit to `bounds` (the grid sizes its axes to the content).
  virtual void OnFit(const double bounds[6]) {}
  // Pickable props in the order the view tries them: a lower rank first (an exact hit on a
  // surface before points within the picker's tolerance); none by default.
  virtual int pick_rank() const { return 0; }
  virtual void AddPickProps(std::vector<vtkProp*>* props) const {}

  // VTK sizes points, lines and text in framebuffer pixels: at 200 % they must double.
  virtual void ScaleForPixelRatio(double ratio) {}
  // Level of detail (the cloud's): drawn coarse while anything changes; RefineStep makes one
  // step towards full detail once the view is still and says whether more remain.
  virtual void ShowCoarse() {}
  virtual bool RefineStep() { return false; }
  virtual bool at_full_detail() const { return true; }
  // Props of the kinds it draws, shown in the first frame only, so that their shaders compile at
  // start-up instead of when a replay first delivers the layer (in software OpenGL a stall of
  // 100s of ms).
  virtual void AddWarmUpProps(std::vector<vtkProp*>* props) {}
  virtual void EndWarmUp() {}

  virtual std::vector<LayerControl> controls() const { return {}; }
  virtual void SetControl(const std::string& key, double value) {}

 private:
  std::string id_, name_;
  bool wanted_;
};

// The view's layers, in drawing and listing order (ui/layers/registry.cc).
std::vector<std::unique_ptr<SceneLayer>> MakeSceneLayers();

}  // namespace perch::ui
