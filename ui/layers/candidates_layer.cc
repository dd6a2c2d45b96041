// The field's candidate sites: the best kRankedShown just above the field's surface, the best
// kTopRanked of them larger (all of them, thousands on a roof, would cover the field they come
// from). White, and magenta for the best ten.
#include <unordered_map>

#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include "engine/pipeline/pipeline_observer.h"
#include "ui/layers/vtk_support.h"
#include "ui/scene_layer.h"

namespace perch::ui {
namespace {

constexpr std::size_t kTopRanked = 10, kRankedShown = 100;
constexpr float kMarkLiftM = 0.03f;  // over the field's quads

class CandidatesLayer : public SceneLayer {
 public:
  CandidatesLayer() : SceneLayer("candidates", "Candidate sites (the 100 best)") {}

  void Attach(vtkRenderer* renderer) override {
    ranked_->GetProperty()->SetColor(1.0, 1.0, 1.0);
    ranked_->GetProperty()->LightingOff();
    ranked_->PickableOff();
    best_->GetProperty()->SetColor(1.0, 0.35, 0.85);
    best_->PickableOff();
    ScaleForPixelRatio(1.0);
    for (vtkActor* a : {ranked_.Get(), best_.Get()}) {
      a->VisibilityOff();
      renderer->AddActor(a);
    }
    warm_up_ = vtkSmartPointer<vtkActor>::New();  // points of one colour, no scalars: their own shader
    SetMapperInput(warm_up_, PointsPolyData({Eigen::Vector3f::Zero()}));
    warm_up_->GetProperty()->LightingOff();
    warm_up_->PickableOff();
  }
  bool has_content() const override { return candidates_ > 0; }
  void SetVisible(bool visible) override {
    ranked_->SetVisibility(visible);
    best_->SetVisibility(visible);
  }
  int count() const override { return candidates_; }
  void OnField(const std::shared_ptr<const FieldSnapshot>& field) override {
    if (!field) return;
    std::unordered_map<long long, float> surface_z;  // cell -> the surface height under it
    const bool has_surface = field->surface_z_m.size() == field->top.size();
    for (std::size_t i = 0; has_surface && i < field->top.size(); ++i) {
      surface_z[CellKey(field->top[i].ix, field->top[i].iy)] = field->surface_z_m[i];
    }
    std::vector<Eigen::Vector3f> ranked, best;
    for (std::size_t i = 0; i < std::min(field->candidates.size(), kRankedShown); ++i) {
      const LandingCandidate& c = field->candidates[i];
      Eigen::Vector3f p = c.position_m.cast<float>();
      if (auto it = surface_z.find(CellKey(c.ix, c.iy)); it != surface_z.end()) p.z() = it->second;
      p.z() += kMarkLiftM + static_cast<float>(kFieldLiftM);
      (i < kTopRanked ? best : ranked).push_back(p);
    }
    SetMapperInput(ranked_, PointsPolyData(ranked));
    SetMapperInput(best_, PointsPolyData(best));
    candidates_ = static_cast<int>(field->candidates.size());
  }
  void ScaleForPixelRatio(double ratio) override {
    ranked_->GetProperty()->SetPointSize(static_cast<float>(4 * ratio));
    best_->GetProperty()->SetPointSize(static_cast<float>(9 * ratio));
  }
  void AddWarmUpProps(std::vector<vtkProp*>* props) override { props->push_back(warm_up_); }

 private:
  vtkNew<vtkActor> ranked_, best_;
  vtkSmartPointer<vtkActor> warm_up_;
  int candidates_ = 0;
};

}  // namespace

std::unique_ptr<SceneLayer> MakeCandidatesLayer() { return std::make_unique<CandidatesLayer>(); }

}  // namespace perch::ui
