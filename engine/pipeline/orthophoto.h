// An orthophoto of a surveyed run (a photo set whose photos were bundle-adjusted): each ground
// pixel, at the height the scene model reconstructed there (the mission's ground level where it
// saw nothing), takes the grey level of the photo that sees it nearest its centre. The analyst's
// map to read the landing maps and the field against (RenderFieldOverOrthophoto).
//
//   std::optional<Orthophoto> ortho = MakeOrthophoto(front, scene, top, ground_level_m);
#pragma once

#include <optional>
#include <vector>

#include "engine/field/confidence_field.h"
#include "engine/field/field_export.h"
#include "engine/field/scene_model.h"
#include "engine/stereo/stereo_frontend.h"

namespace perch {

// Over the field's top cells (empty: none), at the photos' ground sampling distance (the
// median camera height over the focal length), at most kMaxOrthophotoSide pixels a side.
std::optional<Orthophoto> MakeOrthophoto(const StereoFrontEnd& front, const SceneModel& scene,
                                         const std::vector<TopCell>& top, double ground_level_m);

inline constexpr int kMaxOrthophotoSide = 4000;

}  // namespace perch
