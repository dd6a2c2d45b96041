// The confidence field's training data from one landing map (Sect. II-C: the observations are
// downsampled in image space before they enter the GP).
#pragma once

#include <cmath>
#include <vector>

#include "engine/field/confidence_field.h"
#include "engine/landing/landing_map.h"

namespace perch {

// Every stride-th pixel of the map in both directions that has a label, at its world point, with
// l = its confidence where the map says safe and 0 elsewhere (below the rooftop, unsafe, too
// small: the vehicle cannot land there). Pixels whose footprint left the image are skipped: the
// frame saw too little around them to say either way, and a later frame will. Appends to *out.
void SampleLandingMap(const LandingMap& map, int frame, int stride, std::vector<FieldObservation>* out);

}  // namespace perch
