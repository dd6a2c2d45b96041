// Setpoint files: the trajectory sampled as CSV setpoints, and its polynomial segments as YAML
// in the layout ETH's mav_trajectory_generation writes (segments: [{N, D, time (ns),
// coefficients: D rows in increasing powers of seconds from the segment's start}]), D = 4 (x, y,
// z, yaw). Both in the vehicle's frame (VehicleFrame), time from the trajectory's start.
//
//   std::string csv = SetpointCsv(path, frame, 20.0, provenance);
//   std::string yaml = PolynomialYaml(path, frame, provenance);
//   StatusOr<FlightPath> back = ReadPolynomialYaml(yaml, "plan.yaml");
#pragma once

#include <string>

#include "engine/core/status.h"
#include "engine/vehicle/export_provenance.h"
#include "engine/vehicle/flight_path.h"
#include "engine/vehicle/vehicle_frame.h"

namespace perch {

// Header comment lines (# ...), then `t,x,y,z,yaw,vx,vy,vz,ax,ay,az`, one row every 1/rate_hz s
// and the end; SI units, yaw in rad.
std::string SetpointCsv(const FlightPath& path, const VehicleFrame& frame, double rate_hz,
                        const ExportProvenance& provenance);

// The segments with their coefficients carried into the vehicle's frame exactly (InVehicleFrame),
// and a `perch` map with the provenance.
std::string PolynomialYaml(const FlightPath& path, const VehicleFrame& frame, const ExportProvenance& provenance);
// Segments one after another from t = 0; errors name the source and the segment.
StatusOr<FlightPath> ReadPolynomialYaml(const std::string& text, const std::string& source);

// The path with its flat outputs in the vehicle's frame (what the YAML holds).
FlightPath InVehicleFrame(const FlightPath& path, const VehicleFrame& frame);

}  // namespace perch
